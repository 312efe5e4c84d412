"""``#include`` for the preprocessor: finding, vetting and reading included files.

Input:  the ``#include`` directive's tokens, the including file, the ``-I`` / allowed folders
        and ``Limits``.
Output: ``IncludeHandler`` (a ``DirectiveHandler``) whose ``d_include`` runs the included file
        through ``run_file``; ``count_source`` keeps the source-size budget.
Invariants:
- ``#include`` looks in the including file's folder, then each ``-I`` folder; where the exact
  path does not exist, each path component is matched ignoring letter case (effects written
  on Windows), an exact name winning, and the file is then known by its name on disk. A name
  with folders that is still not found is looked up by its base name, with a warning (W0106).
- Path policy (fxc/limits.py): a candidate outside the allowed folders is never opened
  (E0117); a file on disk that does not look like HLSL is refused without quoting it (E0118);
  the source read, includes counted, is bounded (E0119).
- Nesting is bounded (E0104, naming the include cycle when there is one).
"""
from __future__ import annotations

import os
import re

from fxc import reads
from fxc.front.pp_directives import DirectiveHandler
from fxc.front.pp_lexer import ID, STR, Tok
from fxc.limits import limit_hint, looks_like_effect, path_allowed
from fxc.source import Origin

MAX_INCLUDE_DEPTH = 64


class IncludeHandler(DirectiveHandler):
    """``#include`` and the source-size budget (see the module docstring)."""

    def d_include(self, name: Tok, args: list[Tok]) -> None:
        if args and args[0].kind == ID:
            args = self.expand_list(args)  # #include MACRO (C99 6.10.2p4)
        fname: str | None = None
        if args and args[0].kind == STR:
            fname = args[0].text[1:-1]
        elif args and args[0].text == "<":
            parts: list[str] = []
            for t in args[1:]:
                if t.text == ">":
                    fname = "".join(parts)
                    break
                parts.append((" " if t.ws and parts else "") + t.text)
        if not fname:
            self.diags.error("E0108", '#include expects "file" or <file>', name.origin())
            return
        if "\0" in fname:
            # No file system can name it (open() would raise ValueError): a located error.
            self.diags.error("E0108", "#include file name contains a NUL byte",
                             args[0].origin())
            return
        fname = re.sub(r"[\\/]+", "/", fname)
        here = os.path.dirname(self.include_stack[-1])
        searched = [here] + self.include_dirs
        outside: list[str] = []
        found = self.find_include(fname, searched, outside)
        if found is None and os.path.basename(fname) != fname:
            # Effects written for another machine name includes by that machine's absolute or
            # SDK-relative path ("F:/SDK/MEDIA/HLSL/Quad.fxh", <include\Quad.fxh>); D3DX hosts
            # resolved those through an ID3DXInclude handler that looked files up by name.
            found = self.find_include(os.path.basename(fname), searched, outside)
            if found is not None:
                self.diags.warning("W0106", f"include file '{fname}' does not exist as written; "
                                   f"using '{found[0]}' found by its base name",
                                   args[0].origin())
        if found is None:
            if outside:
                self.diags.error(
                    "E0117", f"include file '{fname}' is outside the effect's folder and the "
                    f"include paths (allowed: {', '.join(repr(d or '.') for d in self.roots)}); "
                    "allow its folder with --allow-path DIR (or -I DIR), or use --allow-any-path",
                    args[0].origin())
            else:
                self.diags.error("E0103", f"cannot open include file '{fname}' (searched: "
                                 f"{', '.join(repr(d or '.') for d in searched)})",
                                 args[0].origin())
            return
        path, text = found
        if self.read_file is None and not looks_like_effect(text):
            # Never show what an arbitrary file holds (the first line of /etc/passwd would be
            # the caret line of a syntax error). Files a host's ``read_file`` serves are its
            # own, vouched for.
            self.diags.error("E0118", f"include file '{fname}' is not an effect source (its "
                             "contents are not shown)", args[0].origin())
            return
        if not self.count_source(len(text), args[0].origin()):
            return
        if path in self.once:
            return
        if len(self.include_stack) >= MAX_INCLUDE_DEPTH:
            msg = f"#include nested more than {MAX_INCLUDE_DEPTH} levels deep"
            notes: tuple[tuple[str, Origin], ...] = ()
            if path in self.include_stack:
                # The innermost repetition is the cycle itself (the stack repeats it ~64 times).
                k = len(self.include_stack) - 1 - self.include_stack[::-1].index(path)
                cycle = self.include_stack[k:]
                chain = " -> ".join(os.path.basename(p) for p in cycle + [path])
                msg += f"; include cycle: {chain}"
                # Point back at the #include where the user's files first enter the cycle.
                entry = next((i for i, p in enumerate(self.include_stack[1:]) if p in cycle),
                             None)
                if entry is not None and entry < len(self.include_sites):
                    notes = (("the cycle is entered here", self.include_sites[entry]),)
            self.diags.error("E0104", msg, args[0].origin(), notes=notes)
            return
        if self.prev is not None:
            self.newline()
        self.include_sites.append(args[0].origin())
        self.sm.included_from.setdefault(path, args[0].origin())
        try:
            self.run_file(text, path)
        finally:
            self.include_sites.pop()

    def count_source(self, size: int, where: Origin) -> bool:
        """Add ``size`` bytes to the source read; False (after E0119) past the limit."""
        self.source_bytes += size
        if self.source_bytes <= self.limits.source_size:
            return True
        self.diags.error("E0119", f"effect source is larger than {self.limits.source_size} "
                         f"bytes with its includes ({limit_hint('source_size', self.limits)})",
                         where)
        return False

    def find_include(self, fname: str, dirs: list[str], outside: list[str]
                     ) -> tuple[str, str] | None:
        """The first candidate that exists and that the path policy allows (fxc/limits.py);
        candidates the policy refuses are never opened, only listed in ``outside``."""
        cands = [fname] if os.path.isabs(fname) else [
            os.path.normpath(os.path.join(d, fname)) if d else os.path.normpath(fname)
            for d in dirs]

        def allowed(p: str) -> bool:
            if path_allowed(p, self.roots, self.limits):
                return True
            outside.append(p)
            return False
        for p in cands:
            if allowed(p):
                text = self.read(p)
                if text is not None:
                    return p, text
        if self.read_file is None:
            # FX files written on Windows often differ in case from the files on disk
            # ('Include\\Quad.fxh' for include/quad.fxh); the exact spelling was tried first.
            for p in cands:
                if p in outside:
                    continue
                q = _case_insensitive(p)
                if q is not None and allowed(q):
                    text = self.read(q)
                    if text is not None:
                        return q, text
        return None

    def read(self, path: str) -> str | None:
        try:
            if self.read_file is not None:
                return self.read_file(path)
            with open(path, "rb") as f:
                data = f.read()
            reads.note(path)
        except (OSError, KeyError, ValueError):  # ValueError: a NUL byte in the path
            return None
        try:
            return data.decode("utf-8-sig")
        except UnicodeDecodeError:
            return data.decode("latin-1")


def _case_insensitive(path: str) -> str | None:
    """The file ``path`` names when each component is matched ignoring letter case, or None.

    At every level an exact match is tried before the others (sorted, so the choice does not
    depend on the order the file system lists a folder in), and a folder that leads nowhere is
    backed out of: with both ``Include/`` and ``include/`` on disk, the one holding the file wins.
    ``path`` is normalised (no ``.``; ``..`` only at the start, where it names a real folder).
    """
    drive, rest = os.path.splitdrive(path)
    root = drive + os.sep if os.path.isabs(path) else drive
    parts = [c for c in rest.split(os.sep) if c]
    return _match_components(root, parts)


def _match_components(folder: str, parts: list[str]) -> str | None:
    if not parts:
        return folder if os.path.isfile(folder) else None
    head, rest = parts[0], parts[1:]
    exact = os.path.join(folder, head) if folder else head
    tried: list[str] = []
    if head in (os.curdir, os.pardir) or os.path.exists(exact):
        tried.append(exact)
    if head not in (os.curdir, os.pardir):
        try:
            names = sorted(os.listdir(folder or os.curdir))
        except OSError:
            names = []
        low = head.lower()
        tried += [os.path.join(folder, n) if folder else n
                  for n in names if n != head and n.lower() == low]
    for cand in tried:
        if rest and not os.path.isdir(cand):
            continue
        found = _match_components(cand, rest)
        if found is not None:
            return found
    return None


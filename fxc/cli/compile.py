"""``fxc compile``: effects (files or folders of them) to shader files, a manifest, a depfile.

Input:  parsed arguments (fxc/cli/__init__.py; fxc.exe spellings already rewritten by
        fxc/cli/fxcexe.py): inputs, ``-t``/``--all`` or ``-E ENTRY -T PROFILE [--lang T]``
        (``-T PROFILE`` alone: ``-E main``, fxc.exe's default),
        ``-T TARGET``, ``-o DIR|FILE``, ``--Fh``/``--Vn``, ``-MD``/``-MF``/``--depfile``,
        ``-j N``/``--isolate``, ``-q``, ``--cache-dir``/``--no-cache``.
Output: files (fxc/build/writer.py), the exit status: 0, or 1 when any input failed.

One input: ``-o DIR`` gets ``<tech>.<pass>.<vert|frag>.<ext>`` + ``manifest.json``; with
``-E`` the one product goes to ``-o FILE`` (a folder if ``-o`` names one or ends in ``/``;
fxc.exe's ``/Fo`` is always the file: an existing folder is an error, E0509).
Without ``-o`` the code is printed. Several inputs (or a folder): each effect goes to
``DIR/<its path below the folder named, without .fx>/``; a progress bar on a terminal, a
summary table at the end (stderr), every failure with its location. A batch's depfile: one
with a rule per effect (``-MF``/``--depfile FILE``), or with ``-MD`` alone one per effect,
``DIR/<effect>/manifest.d`` with that effect's rule.

Invariants:
- The output paths depend on the inputs and options alone: a folder's effects in sorted order,
  each at ``DIR/<its path below the folder, without .fx>/``; no two inputs share one (E0508).
- Every error below is raised before any effect is compiled or any output written (the
  per-input E0001 before that input's compile, in its job: fxc/build/job.py);
  ``check_output_dir`` leaves nothing behind and never touches an output folder that exists
  (its mtime stays: it can be a Meson target's output); what access(2) cannot tell of one (a
  folder of /proc) fails at its write instead, E0507 for that input.

Errors found before any work (exit 1): input that is plainly not an effect (E0001, per input),
an output folder that cannot be created or written, or an output path that is empty (E0507),
two inputs that would write the same output folder (E0508), ``-j`` below 1 (E0511), a target
that does not exist (E0707), ``-E`` without a profile (E0505), options that need one product
on a compile with several (E0509; ``-o x.spv``, a file name, for a compile that writes a
folder, too), a one-file output named for another language than the one written (E0512:
``/Fo ps.spv`` without ``--lang spirv``).
"""
from __future__ import annotations

import errno
import itertools
import os
import sys

from fxc.cli.quick import OPTIONS
from fxc.diagnostics import CODES, Diagnostics, FxcError

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing (a cache hit)
if TYPE_CHECKING:
    from typing import Any

CODES.update({
    "E0507": "output folder cannot be created or written",
    "E0508": "two inputs would write the same output folder",
    "E0509": "an option needs a compile with one output file",
    "E0511": "-j N needs N >= 1",
    "E0512": "the output file's name is of another language than the one written",
})


# Names a glslangValidator or fxc.exe user gives a single output file: as the folder of a
# whole effect's outputs they are a mistake (a folder 'x.spv/' holding .spv files).
SHADER_FILE_EXTS = frozenset((".spv", ".glsl", ".vert", ".frag", ".hlsl", ".h", ".bin",
                              ".cso", ".fxo", ".o", ".metal", ".msl", ".wgsl"))
# The language a single output file's name says, as glslangValidator, naga and spirv-cross
# users name them (x.frag.spv is SPIR-V): the one written is --lang's (glsl330 by default),
# whatever the name, so `/Fo ps.spv` without --lang spirv wrote GLSL text into ps.spv and
# exited 0. A name of no language (.bin, .cso, none) takes whatever is written.
_GLSL = ("glsl330", "glsl450", "essl300")
LANGUAGE_OF_NAME = {".spv": ("spirv",), ".wgsl": ("wgsl",), ".metal": ("msl",),
                    ".msl": ("msl",), ".glsl": _GLSL, ".vert": _GLSL, ".frag": _GLSL}


def _fail(code: str, message: str) -> FxcError:
    d = Diagnostics()
    d.error(code, message)
    return FxcError(d)


def no_effect_in(inputs: list[str]) -> Diagnostics:
    """E0001 for inputs in which ``expand_inputs`` found no effect (a folder with no .fx
    below it), rendered as every diagnostic is (``--diagnostics-format``); compile and check
    both say it."""
    d = Diagnostics()
    d.error("E0001", f"no .fx effect in {', '.join(inputs)}")
    return d


def check_output_dir(out: str) -> None:
    """Raise E0507 unless folder ``out`` exists or can be created, and files can be made in it.
    A folder that is there is asked (``_writable``), never changed; else a probe file is made
    and removed in the nearest existing ancestor, which making the folder changes anyway."""
    path = os.path.abspath(out)
    if os.path.exists(path) and not os.path.isdir(path):
        raise _fail("E0507", f"output folder '{out}' is a file, not a folder")
    probe = path
    while not os.path.lexists(probe):
        probe = os.path.dirname(probe)
    if not os.path.isdir(probe):
        raise _fail("E0507", f"cannot create output folder '{out}': '{probe}' is a file, "
                             "not a folder")
    try:
        if probe == path:
            _writable(path)
        else:
            _probe(probe)
    except OSError as e:
        what = "write to output folder" if probe == path else "create output folder"
        raise _fail("E0507", f"cannot {what} '{out}': {e.strerror or e} (in '{probe}')") \
            from None


def _writable(folder: str) -> None:
    """OSError unless files can be made in ``folder`` as far as access(2) tells (write and
    search, the effective ids, ACLs included; EROFS for a read-only filesystem), nothing made:
    a probe file made and removed changed the folder's mtime at every compile, and a folder is
    a build's output where Meson declares one (its rule restats it, so everything depending
    on the folder ran again after a compile that changed no file). What access(2) cannot
    tell (a folder of /proc) fails at the write, E0507 for that input."""
    if os.statvfs(folder).f_flag & os.ST_RDONLY:
        raise OSError(errno.EROFS, os.strerror(errno.EROFS), folder)
    if not os.access(folder, os.W_OK | os.X_OK,
                     effective_ids=os.access in os.supports_effective_ids):
        raise OSError(errno.EACCES, os.strerror(errno.EACCES), folder)


def _probe(folder: str) -> None:
    """Create and remove a file in ``folder`` (OSError when that fails). os.open with O_EXCL,
    not tempfile: its import costs a cache hit several milliseconds."""
    for n in itertools.count():
        tmp = os.path.join(folder, f".fxc-probe-{os.getpid()}-{n}")
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        except FileExistsError:
            continue
        os.close(fd)
        os.unlink(tmp)
        return


def expand_inputs(inputs: list[str]) -> list[tuple[str, str]]:
    """(effect path, output sub-folder name) for each input; a folder gives every ``*.fx``
    below it (sorted), named by its path relative to that folder. One effect named twice for
    one sub-folder (``fx/ fx/a.fx``, ``a.fx ./a.fx``) is kept once, where it came first: it
    was E0508, two inputs writing one folder."""
    out: list[tuple[str, str]] = []
    seen: set[tuple[str, str]] = set()

    def add(path: str, sub: str) -> None:
        if len(inputs) > 1:             # one input names each effect once: no realpath
            key = (os.path.realpath(path), sub)
            if key in seen:
                return
            seen.add(key)
        out.append((path, sub))
    for item in inputs:
        if os.path.isdir(item):
            found = []
            for dirpath, dirnames, filenames in os.walk(item):
                dirnames.sort()
                found += [os.path.join(dirpath, f) for f in sorted(filenames)
                          if f.lower().endswith(".fx")]
            for f in found:
                rel = os.path.relpath(f, item)
                add(f, os.path.splitext(rel)[0].replace(os.sep, "/"))
        else:
            add(item, os.path.splitext(os.path.basename(item))[0])
    return out


def _options(args: Any) -> Any:
    from fxc.build.job import TARGETS, JobOptions, is_profile
    from fxc.cli.options import limits_of, parse_defines
    target, profile = args.target or "glsl330", None
    entry, default_entry = args.entry, False
    if not entry and not args.technique and not args.all and target not in TARGETS \
            and not target.startswith("fx_") and is_profile(target):
        # fxc.exe's /E: "If no entry point is given, main is considered to be the shader
        # entry name" (learn.microsoft.com, windows/win32/direct3dtools/
        # dx-graphics-tools-fxc-syntax); with -t or --all the effect's techniques are asked
        entry, default_entry = "main", True
    if entry:
        if args.target is None:
            raise _fail("E0505", f"-E {args.entry} needs its shader profile: add -T ps_3_0 "
                                 "(or vs_3_0, ps_2_0, vs_4_0, ...), as fxc.exe's /T")
        if is_profile(target):
            profile, target = target, args.lang or "glsl330"
        else:
            raise _fail("E0505", f"-E needs a shader profile with -T (vs_3_0, ps_3_0, ...), "
                                 f"not '{target}'; the output language goes with --lang")
    elif args.lang:
        raise _fail("E0509", "--lang goes with -E (the output language of one entry point); "
                             "use -T for techniques")
    if target not in TARGETS and target.startswith("fx_"):
        raise _fail("E0707", f"'{target}' is fxc.exe's effect profile; fxc compiles an effect "
                             f"for a target: -T {' | '.join(TARGETS)} (with -t TECHNIQUE or "
                             "--all, and -o DIR)")
    if target not in TARGETS:
        raise _fail("E0707", f"unknown target '{target}' (expected one of {', '.join(TARGETS)}"
                             "; a profile like ps_3_0 goes with -E)")
    return JobOptions(target=target, techniques=list(args.technique), all=args.all,
                      entry=entry, default_entry=default_entry, profile=profile,
                      defines=parse_defines(getattr(args, "defines", [])),
                      include_dirs=list(getattr(args, "include_dirs", [])),
                      pack_matrix=args.pack_matrix,
                      diagnostics_format=getattr(args, "diagnostics_format", "caret"),
                      cache=not args.no_cache, cache_dir=args.cache_dir,
                      limits=limits_of(args))


def depfile_path(args: Any, dest: Any) -> str | None:
    """The depfile ``args`` ask for (``--depfile F``, ``-MF F``; ``-MD`` alone: named after
    ``dest``'s output, as gcc's -MD names an object's), None for none; ``fxc render``'s too."""
    if args.depfile:
        return str(args.depfile)
    if args.MF:
        return str(args.MF)
    if not args.MD:
        return None
    named = md_depfile(dest)
    if named is None:
        raise _fail("E0509", "-MD needs -o (the depfile is named after the output)")
    return named


def md_depfile(dest: Any) -> str | None:
    """The depfile ``-MD`` alone names after ``dest``'s output (gcc's rule: ``x.glsl`` ->
    ``x.d``, a folder's ``manifest.d``, else after the header); None where it has none."""
    if dest.file:
        return os.path.splitext(dest.file)[0] + ".d"
    if dest.folder:
        return os.path.join(dest.folder, "manifest.d")
    if dest.header:
        return os.path.splitext(dest.header)[0] + ".d"
    return None


def run(args: Any) -> int:
    from fxc.build.writer import Destination
    items = expand_inputs(args.inputs)
    if getattr(args, "Fe", None):
        _check_error_file(args, items)      # first: FILE is kept and written only after it
    for note in getattr(args, "fxc_exe_notes", []):
        from fxc.cli.said import say
        say(args, f"fxc: note: {note}")
    for spelling in ("-o", "--Fo", "--Fh", "--Fe", "-MF", "--depfile", "--listing",
                     "--preprocess"):
        if getattr(args, OPTIONS[spelling].dest, None) == "":
            # `-o $(OUT)` with OUT unset: '' was the current folder (its files written and
            # its stale ones removed there), an empty depfile path none, silently
            raise _fail("E0507", f"{spelling} '' names no file (an empty argument: a build "
                                 "variable left unset?)")
    if args.jobs is not None and args.jobs < 1:
        # was taken as -j 1 in silence; make's -j 0 is refused too, ninja's means "no limit"
        raise _fail("E0511", f"-j {args.jobs}: -j N compiles N inputs at once, N >= 1 (-j 1: "
                             "one after the other, in this process)")
    opts = _options(args)
    if not items:
        raise FxcError(no_effect_in(args.inputs))
    if args.preprocess is not None:
        return _preprocess_only(args, opts, items)
    batch = len(items) > 1 or any(os.path.isdir(i) for i in args.inputs)
    single_product = bool(opts.entry) and not batch
    out = args.output
    fo = getattr(args, "Fo", None)
    if fo is not None:
        if out is not None:
            raise _fail("E0509", f"/Fo '{fo}' and -o '{out}' both name the output: give one")
        if single_product and (os.path.isdir(fo) or fo.endswith(("/", os.sep))):
            # fxc.exe's /Fo is the object file; writing into a folder of that name would
            # leave the build's expected file missing while reporting success.
            raise _fail("E0509", f"/Fo '{fo}' is a folder, but /Fo names the output file of "
                                 "-E; write into a folder with -o DIR/")
        out = fo
    as_file = single_product and out is not None and not os.path.isdir(out) \
        and not out.endswith(("/", os.sep))
    if args.listing:
        _check_listing(args.listing, None if as_file else out, out if as_file else None, args)
    if as_file:
        _check_named_language("/Fo" if fo is not None else "-o", out, opts.target)
    if out is not None and not single_product and not os.path.isdir(out) \
            and os.path.splitext(out)[1].lower() in SHADER_FILE_EXTS:
        raise _fail("E0509", f"-o '{out}' names a file, but this compile writes one file per "
                             "pass and stage and a manifest into a folder: give -o a folder, "
                             "or compile one function with -E ENTRY -T PROFILE -o FILE")
    if args.listing and batch:
        raise _fail("E0509", "--listing (/Fc) is the listing of one effect's compile: compile "
                             "the effects of a batch one at a time to list them")
    if (args.Fh or (out and as_file)) and not single_product:
        raise _fail("E0509", "--Fh (/Fh) and -o FILE (/Fo) need one product: one input "
                             "compiled with -E ENTRY")
    dests: list[Any] = []
    if out is not None and not as_file:
        check_output_dir(out)
        if batch:
            seen: dict[str, str] = {}
            for path, sub in items:
                if sub in seen:
                    raise _fail("E0508", f"'{path}' and '{seen[sub]}' would both write "
                                         f"'{os.path.join(out, sub)}': compile them separately")
                seen[sub] = path
        dests = [Destination(folder=os.path.join(out, sub) if batch else out,
                             listing=args.listing) for _, sub in items]
    else:
        if as_file:
            check_output_dir(os.path.dirname(out) or ".")
        if args.Fh:
            check_output_dir(os.path.dirname(args.Fh) or ".")
        dests = [Destination(file=out if as_file else None, header=args.Fh,
                             variable=args.Vn, listing=args.listing) for _ in items]
    from fxc.cli.batch import compile_and_write
    if batch and args.MD and not (args.depfile or args.MF) and dests:
        # -MD alone names each effect's depfile after its own output, as gcc's -MD does per
        # object: one depfile named after the first effect's folder held every rule
        return compile_and_write(items, dests, opts, args, batch=batch, depfile=None,
                                 depfiles=[depfile_path(args, d) or "" for d in dests])
    depfile = depfile_path(args, dests[0]) if dests else None
    return compile_and_write(items, dests, opts, args, batch=batch, depfile=depfile)


def _check_named_language(spelling: str, path: str, target: str) -> None:
    """E0512 where ``path``'s name says a language other than ``target``, the one written."""
    named = LANGUAGE_OF_NAME.get(os.path.splitext(path)[1].lower())
    if named is not None and target not in named:
        raise _fail("E0512", f"{spelling} '{path}' is named as {named[0]} output, but this "
                             f"compile writes {target} (--lang; glsl330 when not given): give --lang "
                             f"{named[0]}, or "
                             "name the file for what is written")


def _check_listing(listing: str, folder: str | None, file: str | None, args: Any) -> None:
    """E0509 for a listing that would be one of the compile's own outputs: a file in the -o
    folder (the manifest, a shader file, or a name a later compile's may take), the output
    file, the header or the depfile (each would overwrite the other)."""
    here = os.path.abspath(listing)
    if folder is not None and os.path.dirname(here) == os.path.abspath(folder):
        raise _fail("E0509", f"--listing '{listing}' is in the output folder '{folder}', whose "
                             "files are the compile's: write it beside the folder")
    from fxc.build.writer import Destination
    depfile = depfile_path(args, Destination(folder=folder, file=file, header=args.Fh))
    if any(os.path.abspath(p) == here for p in (file, args.Fh, depfile) if p):
        raise _fail("E0509", f"--listing '{listing}' names another output of this compile")


def _check_error_file(args: Any, items: list[tuple[str, str]]) -> None:
    """``--Fe FILE`` (/Fe) that is a folder or names a file the command reads (an input, an
    effect of a folder named: E0507) or another file it writes (the output, header, depfile,
    listing, preprocessed text, a file of an output folder, a batch's effect's among them:
    E0509) is refused before anything runs, and FILE is then not written. Passed, what the
    command says from here on is kept for FILE (``args.said``, fxc/cli/said.py); what it
    reads and writes while it runs is checked again when it ends (said.py
    ``error_file_refused``)."""
    here = os.path.abspath(args.Fe)
    why = None
    if os.path.isdir(args.Fe) or args.Fe.endswith(("/", os.sep)):
        why = ("E0507", f"--Fe '{args.Fe}' is a folder: give the warnings and errors a file")
    from fxc.build.outputs import OutputIsInput, check_not_read
    try:
        check_not_read(args.Fe, [i for i in args.inputs if os.path.isfile(i)]
                       + [path for path, _ in items])
    except OutputIsInput as e:
        why = why or ("E0507", f"cannot write --Fe '{args.Fe}': {e.strerror}")
    out = args.output or getattr(args, "Fo", None)
    others = [out, args.Fh, args.MF, args.depfile, args.listing, args.preprocess]
    if args.MD:
        # the depfile -MD names after the output, as either it turns out to be (a file or a
        # folder: not known yet), or after the header
        from fxc.build.writer import Destination
        others += [md_depfile(Destination(file=out)), md_depfile(Destination(folder=out)),
                   md_depfile(Destination(header=args.Fh))]
    # the output folder, and in a batch (several inputs, a folder) each effect's below it
    folders = {os.path.abspath(out)} if out else set()
    if out and (len(items) > 1 or any(os.path.isdir(i) for i in args.inputs)):
        folders |= {os.path.abspath(os.path.join(out, sub)) for _, sub in items}
    if why is None and (any(os.path.abspath(p) == here for p in others if p)
                        or os.path.dirname(here) in folders):
        why = ("E0509", f"--Fe '{args.Fe}' names another output of this compile: give the "
                        "warnings and errors a file of their own")
    if why is not None:
        raise _fail(*why)
    args.said = []


def _preprocess_only(args: Any, opts: Any, items: list[tuple[str, str]]) -> int:
    """``--preprocess FILE`` (fxc.exe's ``/P``, which "must be used alone"): the one effect as
    the preprocessor made it (``preprocess.line_marked``: ``#line`` markers, the packing
    pragmas) written to FILE, atomically and only when it changed; nothing is compiled.
    Exit 1 on a preprocessor error (nothing written), its diagnostics printed as a
    compile's."""
    if len(items) != 1 or args.output or getattr(args, "Fo", None) or args.Fh or args.MD \
            or args.MF or args.depfile or args.listing:
        raise _fail("E0509", "--preprocess (/P) writes one effect's preprocessed text and "
                             "nothing else: give one effect, without -o, /Fo, /Fh or a "
                             "depfile")
    from fxc import api
    from fxc.build.outputs import check_not_read, write_if_changed
    from fxc.front.preprocess import line_marked, preprocess
    path = items[0][0]
    text, _ = api.read_source(path, None, opts.limits)
    diags = Diagnostics()
    pp = preprocess(text, path, defines=opts.defines, include_dirs=list(opts.include_dirs),
                    diags=diags, limits=opts.limits, pack_matrix=opts.pack_matrix)
    diags.source_map = pp.source_map
    from fxc.build.job import JobResult
    from fxc.cli.said import error_file_refused
    refused = error_file_refused(args, [JobResult(path, deps=pp.includes or [path])], [])
    if refused is not None:             # --Fe names an include: not written
        diags.items += refused.items
    if diags.items:
        from fxc.cli.said import say
        say(args, diags.render(opts.diagnostics_format))
    if diags.has_errors:
        return 1
    try:
        check_not_read(args.preprocess, pp.includes or [path])
        write_if_changed(args.preprocess, line_marked(pp))
    except OSError as e:
        raise _fail("E0507", f"cannot write '{args.preprocess}': {e.strerror}") from None
    return 0

"""The build-time side of fxc's native client (fxc/cli/native_client/): ``make setup`` runs
``python -m fxc.cli.native build VENV``.

Input:  the venv (VENV/bin/fxc: pip's console script, or the native client built before and
        pip's script kept at ``VENV/lib/fxc/client/fxc``), a C compiler (``$CC``, else gcc,
        else cc).
Output: VENV/bin/fxc the native client, and pip's console script (with one line added: it
        drops the argument the native client passes first) at ``VENV/lib/fxc/client/fxc``,
        which the native client execs for every command line it does not hand over itself;
        exit 0. Without a compiler, or with a console script or interpreter this module does
        not recognise, a message and exit 1, and VENV/bin/fxc is left as it was.

What is computed here, once (``facts``), is what only the interpreter can tell: the "python"
key part but its stat line (sys.executable, version, cache tag, flags, -X options, -W
filters), the import-path folders (``sys.path[1:]``, and which one holds the package), the
package's folder, the glslang library's default path, the protocol, and the constants of
fxc/cli/handover.py the client needs (fxc/cli/native_client/client.c's header says how it uses
them). The client computes the rest of the key at each run and must get exactly
``handover.digest(handover.key_parts())``: tests/cli/test_native_client.py compares them.

Invariants:
- The facts are those of a console-script run of this interpreter: taken in a child process
  of the interpreter the script's ``#!`` line names, with no PYTHON* variable (the client
  hands none such over) and a UTF-8 locale (the client hands no C locale over: Python's
  UTF-8 mode would change ``sys.flags``), in ``/`` (``sys.path[0]`` is not in the key).
- The import path is the build's: a .pth file edited in place (site-packages' mtime stays)
  changes Python's path but not the client's key, so run ``make setup`` after such an edit.
- A venv whose import path depends on HOME (user site-packages enabled: a venv with system
  site packages) gets no native client: the client could not tell that path.
- Written under temporary names and renamed into place, the script before the binary: at
  every moment VENV/bin/fxc is a working client, and a failed build leaves pip's script.
- Stdlib only; imports of fxc only fxc.cli and fxc.cli.handover (the CLI's constants).
"""
from __future__ import annotations

import marshal
import os
import shutil
import subprocess
import sys
import tempfile
from typing import Any

from fxc.cli import handover

CLIENT_SCRIPT = os.path.join("lib", "fxc", "client", "fxc")     # below the venv
# The client's sources: every .c file of this folder is compiled (and its .h files are its
# headers), so a file added there needs no list; the Makefile's rebuild rule and the package
# data (pyproject.toml) take the folder's files the same way.
SOURCE_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "native_client")
ELF = b"\x7fELF"
# The line the Python client script gets beside pip's, just inside its ``__main__`` block.
DROP_LINE = ("    del sys.argv[0]  # fxc/cli/native.py: the native client passes the path it "
             "was run as first\n")
MAIN_LINE = "if __name__ == '__main__':\n"


def facts() -> dict[str, Any]:
    """What the client embeds, from this interpreter (run in the child ``build`` starts)."""
    import site
    from fxc.cli import COMMAND_MODULES
    parts = handover.key_parts()
    exe = sys.executable
    stat = handover._stat_line(exe)
    head = f"{exe} {stat}"
    if not parts["python"].startswith(head):
        raise SystemExit(f"the python key part does not start with {head!r}")
    folders = sys.path[1:]
    lines = parts["import path"].split("\n") if folders else []
    holds = [line == f"{p}=holds the package" for p, line in zip(folders, lines)]
    return {"exe": exe, "stat": stat, "rest": parts["python"][len(head):],
            "import_path": folders, "holds": holds, "package": parts["fxc package"],
            "glslang_default": os.path.join(sys.prefix, "lib", "fxc", "libfxcglslang.so"),
            "protocol": parts["protocol"], "watched": handover.WATCHED,
            "own_env": list(handover.OWN_ENV), "locale_env": list(handover.LOCALE_ENV),
            "no_server_env": handover.NO_SERVER_ENV, "go": handover.GO.decode(),
            "began": handover.BEGAN,
            "ack_timeout": int(handover.ACK_TIMEOUT_S), "max_message": handover._MAX_MESSAGE,
            "commands": sorted(COMMAND_MODULES), "user_site": bool(site.ENABLE_USER_SITE)}


def c_string(s: str) -> str:
    """``s`` (UTF-8) as a C string literal."""
    out = []
    for b in s.encode("utf-8", "surrogateescape"):
        c = chr(b)
        if c in '"\\?':
            out.append("\\" + c)
        elif 32 <= b < 127:
            out.append(c)
        else:
            out.append(f"\\{b:03o}")
    return '"' + "".join(out) + '"'


def _array(name: str, items: list[str]) -> str:
    return f"static const char *const {name}[] = {{{', '.join([*map(c_string, items), 'NULL'])}}};"


def header(f: dict[str, Any], script: str) -> str:
    """The C header the client (native_client/client.c) is compiled with."""
    holds = [*(int(h) for h in f["holds"]), 0]     # beside FXC_IMPORT_PATH, NULL-ended
    lines = [
        "/* written by fxc/cli/native.py at build time: do not edit */",
        f"#define FXC_PYTHON {c_string(f['exe'])}",
        f"#define FXC_SCRIPT {c_string(script)}",
        f"#define FXC_PYTHON_STAT {c_string(f['stat'])}",
        f"#define FXC_PYTHON_REST {c_string(f['rest'])}",
        f"#define FXC_PACKAGE {c_string(f['package'])}",
        f"#define FXC_GLSLANG_DEFAULT {c_string(f['glslang_default'])}",
        f"#define FXC_PROTOCOL {c_string(f['protocol'])}",
        f"#define FXC_WATCHED {c_string(f['watched'])}",
        f"#define FXC_NO_SERVER_ENV {c_string(f['no_server_env'])}",
        f"#define FXC_GO {c_string(f['go'])}",
        f"#define FXC_BEGAN {c_string(f['began'])}",
        f"#define FXC_ACK_TIMEOUT_S {int(f['ack_timeout'])}",
        f"#define FXC_MAX_MESSAGE {int(f['max_message'])}u",
        _array("FXC_IMPORT_PATH", f["import_path"]),
        f"static const int FXC_IMPORT_HOLDS[] = {{{', '.join(map(str, holds))}}};",
        _array("FXC_OWN_ENV", f["own_env"]),
        _array("FXC_LOCALE_ENV", f["locale_env"]),
        _array("FXC_COMMANDS", f["commands"]),
    ]
    return "\n".join(lines) + "\n"


def child_env() -> dict[str, str]:
    """The environment the facts are taken in (the module docstring)."""
    env = {k: v for k, v in os.environ.items()
           if not k.startswith("PYTHON") and k not in handover.LOCALE_ENV}
    env["LC_ALL"] = "C.UTF-8"
    return env


def take_facts(python: str) -> dict[str, Any]:
    code = ("import marshal, sys; from fxc.cli.native import facts; "
            "sys.stdout.buffer.write(marshal.dumps(facts()))")
    r = subprocess.run([python, "-c", code], env=child_env(), cwd="/", capture_output=True,
                       timeout=120)
    if r.returncode != 0:
        raise RuntimeError(f"{python} could not tell its facts: "
                           f"{r.stderr.decode(errors='replace')[-800:]}")
    out: dict[str, Any] = marshal.loads(r.stdout)
    return out


def client_script(pip_script: str) -> str:
    """pip's console script with the line that drops the native client's first argument
    (idempotent: a script that has it is returned as it is)."""
    if DROP_LINE in pip_script:
        return pip_script
    if pip_script.count(MAIN_LINE) != 1 or "import sys\n" not in pip_script:
        raise RuntimeError("the console script is not pip's (no one `if __name__ == "
                           "'__main__':` block)")
    return pip_script.replace(MAIN_LINE, MAIN_LINE + DROP_LINE)


def shebang(script: str) -> str:
    first = script.split("\n", 1)[0]
    if not first.startswith("#!") or " " in first[2:].strip():
        raise RuntimeError(f"the console script's first line is not `#!PYTHON`: {first!r}")
    return first[2:].strip()


def sources() -> list[str]:
    """The client's C files (sorted: the same command line each build)."""
    return sorted(os.path.join(SOURCE_DIR, n) for n in os.listdir(SOURCE_DIR)
                  if n.endswith(".c"))


def compiler() -> str | None:
    for cc in (os.environ.get("CC"), "gcc", "cc"):
        if cc and shutil.which(cc):
            return cc
    return None


def build(venv: str) -> int:
    """Build and install the native client into ``venv`` (the module docstring)."""
    bin_fxc = os.path.join(venv, "bin", "fxc")
    kept = os.path.join(venv, CLIENT_SCRIPT)
    with open(bin_fxc, "rb") as fb:
        current = fb.read()
    if current.startswith(ELF):
        if not os.path.exists(kept):
            print(f"native: {bin_fxc} is a native client but {kept} is missing: reinstall "
                  "(pip install -e .) and run make setup again", file=sys.stderr)
            return 1
        with open(kept, encoding="utf-8") as ft:
            pip_script = ft.read()
    else:
        pip_script = current.decode("utf-8")
    script = client_script(pip_script)
    python = shebang(script)
    cc = compiler()
    if cc is None:
        print("native: no C compiler (gcc, cc or $CC)", file=sys.stderr)
        return 1
    f = take_facts(python)
    if f["exe"] != python:
        print(f"native: the console script runs {python} but it calls itself {f['exe']}",
              file=sys.stderr)
        return 1
    if f["user_site"]:
        print("native: this venv's import path includes the user site-packages (HOME's): "
              "no native client", file=sys.stderr)
        return 1
    os.makedirs(os.path.dirname(kept), exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="fxc-native-") as tmp:
        h = os.path.join(tmp, "fxc_native.h")
        with open(h, "w", encoding="utf-8") as out:
            out.write(header(f, os.path.abspath(kept)))
        exe = os.path.join(tmp, "fxc")
        # static where libc.a is there: no dynamic loader, a quarter less CPU a run
        for link in (["-static"], []):
            r = subprocess.run([cc, "-std=gnu11", "-O2", "-s", "-Wall", "-Wextra", *link,
                                "-I", tmp, "-o", exe, *sources()], capture_output=True,
                               text=True)
            if r.returncode == 0:
                break
        else:
            print(f"native: {cc} failed:\n{r.stdout}{r.stderr}", file=sys.stderr)
            return 1
        _replace(kept, script.encode("utf-8"), 0o755)
        with open(exe, "rb") as b:
            _replace(bin_fxc, b.read(), 0o755)
    return 0


def _replace(path: str, data: bytes, mode: int) -> None:
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "wb") as f:
        f.write(data)
    os.chmod(tmp, mode)
    os.replace(tmp, path)


def main(argv: list[str]) -> int:
    if len(argv) != 2 or argv[0] != "build":
        print("usage: python -m fxc.cli.native build VENV", file=sys.stderr)
        return 2
    try:
        return build(argv[1])
    except (OSError, RuntimeError, UnicodeDecodeError, subprocess.SubprocessError) as e:
        print(f"native: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

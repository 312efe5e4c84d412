"""Work and size limits for untrusted effects, and the path policy (one place for both).

Input:  nothing at import; ``Limits`` is built with defaults, from ``--limit NAME=N`` options
        (``parse_limit``) or by the caller (``fxc.load(..., limits=...)``, ``Runtime(limits=...)``).
Output: plain data read by every stage: the preprocessor (source size, macro expansion work,
        include confinement), the parser (nesting depth), lowering (unrolled trip counts), the
        runtime (script passes and commands per render, render-target pixels and memory).

Invariants:
- Every limit has one name (the spelling of ``--limit NAME=N``) and every error that a limit
  causes names it with its value and how to raise it (``limit_hint``), so a user who meets one
  knows which knob to turn; defaults are far above what real effects use (FX Composer's
  samples, the NVIDIA shader library) and low enough that an input under 1 MB stays under
  200 MB of memory and a few seconds of work.
- Work is bounded by counting (steps, tokens, passes), never by a clock: the same input fails
  the same way on a fast and a slow machine.
- Path policy: a file named by an effect (``#include``, a texture's ``ResourceName``) is read
  only when it lies inside the effect's folder, an include/search folder or a folder the user
  allowed (``allowed_dirs``), after resolving ``..`` and symbolic links; ``allow_any_path``
  turns the check off. ``resolve_resource`` finds the file a ``ResourceName`` means (the
  runtime loads it, ``fxc check`` warns when there is none).
"""
from __future__ import annotations

import os

from fxc.record import Frozen

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing
if TYPE_CHECKING:
    import re

MiB = 1 << 20


class Limits(Frozen):
    """The limits of one compile or render (an immutable record, fxc/record.py: a cache hit
    builds one and imports no ``dataclasses``; its ``repr`` is part of the cache key)."""

    __slots__ = ("source_size", "expansion_steps", "expansion_tokens", "nesting_depth",
                 "loop_trips", "script_passes", "script_commands", "target_pixels",
                 "target_memory", "allowed_dirs", "allow_any_path")
    source_size: int                # bytes of effect source read, includes counted
    expansion_steps: int            # macro invocations expanded (object- and function-like)
    expansion_tokens: int           # tokens produced by macro substitution, in total
    nesting_depth: int              # nested blocks, parentheses, if/else-if chains
    loop_trips: int                 # trip count of a loop that is unrolled or run
    script_passes: int              # passes run by the scripts of one render, in total
    script_commands: int            # script commands run in one render, in total
    target_pixels: int              # pixels of one render target
    target_memory: int              # bytes of all render targets of one render
    allowed_dirs: tuple[str, ...]   # --allow-path folders
    allow_any_path: bool            # --allow-any-path

    def __init__(self, source_size: int = 2 * MiB, expansion_steps: int = 200_000,
                 expansion_tokens: int = 300_000, nesting_depth: int = 256,
                 loop_trips: int = 1024, script_passes: int = 4096,
                 script_commands: int = 100_000, target_pixels: int = 16384 * 16384,
                 target_memory: int = 2048 * MiB, allowed_dirs: tuple[str, ...] = (),
                 allow_any_path: bool = False) -> None:
        for name, value in zip(self.__slots__, (
                source_size, expansion_steps, expansion_tokens, nesting_depth, loop_trips,
                script_passes, script_commands, target_pixels, target_memory, allowed_dirs,
                allow_any_path)):
            object.__setattr__(self, name, value)

    def replace(self, **changes: object) -> "Limits":
        """These limits with the named fields changed (``dataclasses.replace``)."""
        values = {n: getattr(self, n) for n in self.__slots__}
        for name in changes:
            if name not in values:
                raise TypeError(f"Limits has no field {name!r}")
        values.update(changes)
        return Limits(**values)  # type: ignore[arg-type]

    def with_options(self, limits: list[str] | tuple[str, ...] = (),
                     allowed: list[str] | tuple[str, ...] = (),
                     any_path: bool = False) -> "Limits":
        """These limits with ``--limit NAME=N`` items, ``--allow-path`` folders and
        ``--allow-any-path`` applied; a bad item raises ``ValueError`` with the reason."""
        out = self
        for item in limits:
            name, value = parse_limit(item)
            out = out.replace(**{name: value})
        if allowed:
            out = out.replace(allowed_dirs=out.allowed_dirs + tuple(allowed))
        if any_path:
            out = out.replace(allow_any_path=True)
        return out


DEFAULT = Limits()
# The names users spell (``--limit script-passes=10000``), field name -> CLI name.
NAMES = {f: f.replace("_", "-") for f in Limits.__slots__
         if f not in ("allowed_dirs", "allow_any_path")}


def parse_limit(item: str) -> tuple[str, int]:
    """``'script-passes=10000'`` -> ``('script_passes', 10000)``; ValueError says what is wrong."""
    name, eq, value = item.partition("=")
    key = name.strip().replace("-", "_")
    if not eq or key not in NAMES:
        raise ValueError(f"--limit expects NAME=N with NAME one of: {', '.join(NAMES.values())}"
                         f" (got {item!r})")
    try:
        n = int(value.strip().replace("_", ""), 0)
    except ValueError:
        raise ValueError(f"--limit {NAMES[key]}: {value!r} is not an integer") from None
    if n < 1:
        raise ValueError(f"--limit {NAMES[key]}: must be at least 1 (got {n})")
    return key, n


def limit_hint(key: str, limits: Limits) -> str:
    """'limit nesting-depth=256; raise it with --limit nesting-depth=N' for an error message."""
    name = NAMES[key]
    return f"limit {name}={getattr(limits, key)}; raise it with --limit {name}=N"


def _real(path: str) -> str:
    return os.path.normcase(os.path.realpath(path))


def path_allowed(path: str, roots: list[str] | tuple[str, ...], limits: Limits) -> bool:
    """Whether ``path`` (after ``..`` and symbolic links) lies inside one of ``roots`` or of
    the user's allowed folders; always True under ``allow_any_path``."""
    if limits.allow_any_path:
        return True
    real = _real(path)
    for root in (*roots, *limits.allowed_dirs):
        r = _real(root or os.curdir)
        if real == r or real.startswith(r.rstrip(os.sep) + os.sep):
            return True
    return False


def _existing(path: str) -> str | None:
    """``path`` if it exists, else a match ignoring letter case in every component below the
    first folder that exists (effects written on Windows: 'Textures\\Bricks.PNG' for
    textures/bricks.png)."""
    if os.path.exists(path):
        return path
    folder, base = os.path.split(path)
    if not base or folder == path:
        return None
    parent = folder if (not folder or os.path.isdir(folder)) else _existing(folder)
    if parent is None:
        return None
    try:
        for entry in sorted(os.listdir(parent or ".")):
            if entry.lower() == base.lower():
                return os.path.join(parent, entry)
    except OSError:
        pass
    return None


def resolve_resource(name: str, base_dir: str,
                     search: list[str] | tuple[str, ...] = ()) -> str | None:
    """ResourceName relative to the effect file's folder, then each search path; Windows
    separators and letter case are tolerated, then the bare file name is tried."""
    name = name.replace("\\", "/")
    if os.path.isabs(name):
        return _existing(name)
    for d in [base_dir, *search]:
        p = _existing(os.path.join(d, name))
        if p:
            return p
    # FX Composer files often name a file by its basename only (or a path from another tree).
    base = os.path.basename(name)
    for d in [base_dir, *search]:
        p = _existing(os.path.join(d, base))
        if p:
            return p
    return None


# Words that open an effect's top-level declarations or preprocessor lines; a file whose first
# meaningful token is none of these (and is not a comment) is not effect source, and its
# contents must not be shown (it may be /etc/passwd reached by a hostile #include).
_EFFECT_START = frozenset("""
    float half double int uint bool dword void string texture texture1D texture2D texture3D
    textureCUBE Texture1D Texture2D Texture3D TextureCube Texture2DArray Texture2DMS Buffer
    sampler sampler1D sampler2D sampler3D samplerCUBE sampler_state SamplerState
    SamplerComparisonState technique technique10 technique11 pass struct typedef static const
    uniform extern export shared volatile inline row_major column_major cbuffer tbuffer matrix vector
    vertexshader pixelshader VertexShader PixelShader GeometryShader BlendState
    DepthStencilState RasterizerState in out inout snorm unorm precise groupshared nointerpolation
    fxgroup min16float min10float min16int min12int min16uint
""".split())


def not_an_effect(path: str) -> str | None:
    """Why ``path`` is plainly not an .fx effect (a scene file, binary data), else None: such
    input would otherwise get a stream of preprocessor errors quoting binary bytes. (Here,
    beside ``looks_like_effect``, so ``fxc compile`` checks it before importing a stage.)"""
    if path.lower().endswith(".toml"):
        return (f"'{path}' is a scene file (TOML), not an effect: render it with "
                f"'fxc render {path} -o out.png'")
    try:
        with open(path, "rb") as f:
            head = f.read(4096)
    except OSError:
        return None                    # the front end reports unreadable files (E0001)
    if head[:2] in (b"\xff\xfe", b"\xfe\xff"):
        return (f"'{path}' is UTF-16 text; effects are read as UTF-8 or ANSI (as by fxc.exe): "
                f"convert it, e.g. 'iconv -f UTF-16 -t UTF-8'")
    if b"\0" in head:
        return f"'{path}' is not a text file (binary data), not an .fx effect"
    return None


def looks_like_effect(text: str) -> bool:
    """Whether ``text`` could be HLSL effect source (an include or main file): empty or only
    comments, or its first token is a preprocessor line, a type or a declaration keyword."""
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c in " \t\r\n\f\v\ufeff":
            i += 1
        elif text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j + 1
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            i = n if j < 0 else j + 2
        else:
            break
    if i >= n:
        return True
    if text[i] in "#;[{}":
        return True
    j = i
    while j < n and (text[j].isalnum() or text[j] == "_"):
        j += 1
    word = text[i:j]
    if not word:
        return False
    if word in _EFFECT_START or word.startswith(("float", "half", "double", "int", "uint",
                                                 "bool", "min16", "min10", "min12")):
        return True
    # A user type then a name then punctuation (``MyStruct foo;``, ``Light lights[2];``,
    # ``VSOut VS(...)``) is HLSL; prose (``Hello world``) and ``root:x:0:0`` are not.
    m = _user_decl().match(text, j)
    return m is not None and word.isidentifier()


_USER_DECL: list[re.Pattern[str]] = []


def _user_decl() -> re.Pattern[str]:
    """Compiled on first use: most effects start with a keyword, and a cache hit (which reads
    the main file through ``looks_like_effect``) then imports no ``re``."""
    if not _USER_DECL:
        import re
        _USER_DECL.append(re.compile(r"[ \t]+[A-Za-z_][A-Za-z0-9_]*[ \t]*[;\[:=(,<{)]"))
    return _USER_DECL[0]

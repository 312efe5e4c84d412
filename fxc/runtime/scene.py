"""TOML scenes (samples/SCENE.md) and their rendering: objects, camera, lights, post chain, variants.

Input:  a .toml scene file (paths inside are relative to it), or a bare .fx path turned into a
        default scene (``default_scene``).
Output: ``Scene`` (plain data) and, through ``SceneRenderer``, a float32 HxWx4 image (top row
        first).

Invariants:
- Camera: D3DX left-handed LookAtLH + PerspectiveFovLH (fov_y in degrees, aspect = W/H).
- world = scale * rotate(x, then y, then z; degrees) * translate (row vectors).
- Objects are drawn in file order into the frame buffer (cleared to ``output.clear``, depth 1,
  stencil 0). With a ``[[post]]`` chain, the objects (or the ``[input]`` image) are drawn into
  an intermediate target of the output size, and each post effect's ``ScriptExternal=color``
  draws the previous result; its frame buffer becomes the next input.
- Parameter overrides: object/post ``params`` are strict (unknown name -> E0614); variant and
  command-line values apply to every effect that has the parameter (an error only when none
  has it).
- Each object's and post effect's technique run is a frame plan after its first frame
  (plan.py): its script is interpreted once per (effect, technique, size, targets, mesh) and
  replayed afterwards; parameters and camera only change uniforms.
- Errors are E0613 diagnostics located in the scene file.
"""
from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fxc import reads
from fxc.diagnostics import FxcError, suggest
from fxc.runtime.errors import error
from fxc.runtime.folders import LoadedFolder
from fxc.runtime.semantics import Frame, Light, look_at_lh, perspective_fov_lh, world_matrix
from fxc.effect.model import Location


@dataclass(slots=True)
class Camera:
    eye: tuple[float, float, float] = (0.0, 0.0, -3.0)
    at: tuple[float, float, float] = (0.0, 0.0, 0.0)
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    fov_y: float = 45.0
    near: float = 0.1
    far: float = 100.0


@dataclass(slots=True)
class SceneObject:
    mesh: str
    effect: str
    technique: str | None = None
    translate: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotate: tuple[float, float, float] = (0.0, 0.0, 0.0)
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    params: dict[str, Any] = field(default_factory=dict)
    textures: dict[str, str] = field(default_factory=dict)
    defines: dict[str, str] = field(default_factory=dict)

    @property
    def world(self) -> np.ndarray:
        return world_matrix(self.translate, self.rotate, self.scale)


@dataclass(slots=True)
class PostEffect:
    effect: str
    technique: str | None = None
    params: dict[str, Any] = field(default_factory=dict)
    textures: dict[str, str] = field(default_factory=dict)
    defines: dict[str, str] = field(default_factory=dict)


@dataclass(slots=True)
class Variant:
    name: str
    params: dict[str, Any] = field(default_factory=dict)


@dataclass(slots=True)
class Scene:
    path: str
    size: tuple[int, int] = (256, 256)
    format: str | None = None              # None: A8R8G8B8 (or float for EXR output, CLI)
    clear: tuple[float, float, float, float] = (0.2, 0.2, 0.25, 1.0)
    camera: Camera = field(default_factory=Camera)
    lights: list[Light] = field(default_factory=list)
    objects: list[SceneObject] = field(default_factory=list)
    post: list[PostEffect] = field(default_factory=list)
    input_image: str | None = None
    variants: list[Variant] = field(default_factory=list)
    size_from_input: bool = False          # bare post effects: --size defaults to the input's
    # -I folders for every effect, as the command line spells them (from the current
    # directory, not the scene's folder): an include is then named as `fxc compile` names it
    include_dirs: list[str] = field(default_factory=list)
    # the scene's folder (fxc/runtime/folders.py: as given while the current folder is the
    # one it was loaded in)
    folder: LoadedFolder = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.folder = LoadedFolder(os.path.dirname(self.path))

    @property
    def base_dir(self) -> str:
        """The scene's folder, the one its meshes are found from."""
        return self.folder.path

    @property
    def name(self) -> str:
        return os.path.splitext(os.path.basename(self.path))[0]

    def rel(self, p: str) -> str:
        """``p`` (written in the scene) as a path from here, spelled from the scene's path as
        typed: diagnostics then name files as the user typed them (as check and compile do)."""
        return p if os.path.isabs(p) else os.path.normpath(os.path.join(self.base_dir, p))

    def frame(self, size: tuple[int, int], time_s: float = 0.0) -> Frame:
        c = self.camera
        return Frame(view=look_at_lh(c.eye, c.at, c.up),
                     projection=perspective_fov_lh(np.radians(c.fov_y), size[0] / size[1],
                                                   c.near, c.far),
                     eye=c.eye, time=time_s, viewport=size,
                     lights=list(self.lights) or [Light()])


# ---- loading ----------------------------------------------------------------------------------

def _key_loc(path: str, what: str) -> Location:
    """Where ``what`` ('output.size', 'objects[1].rotate', 'lights') is written in the scene
    file: tomllib keeps no positions, so the text is searched (the key's first line after its
    table header; the table header itself for a whole table); line 1 when not found."""
    import re
    raw = what.split(".")
    m = re.search(r"\[(\d+)\]$", raw[0])
    index = int(m.group(1)) if m else 0          # objects[2]: the third [[objects]] header
    parts = [re.sub(r"\[\d+\]$", "", x) for x in raw]
    key, table = parts[-1], parts[0] if len(parts) > 1 else None
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            lines = f.read().splitlines()
    except OSError:
        return Location(path, 1, 1)
    in_table = table is None
    for i, line in enumerate(lines, 1):
        t = line.strip()
        if t.startswith("["):
            name = t.strip("[]").strip()
            if table is None and name == key:
                return Location(path, i, line.index("[") + 1)
            if table is not None and name == table:
                index -= 1
            in_table = table is not None and index < 0 and (
                name == table or name.startswith(table + "."))
            if in_table and name == table and index < -1:
                break                                  # past the wanted entry
            continue
        if in_table and re.match(rf"{re.escape(key)}\s*=", t):
            return Location(path, i, line.index(key) + 1)
    return Location(path, 1, 1)


def _vec(v: Any, n: int, what: str, path: str) -> tuple[float, ...]:
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return tuple([float(v)] * n)
    if not isinstance(v, list) or len(v) != n or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
        raise error("E0613", f"{what}: expected a list of {n} numbers, got {v!r}",
                    _key_loc(path, what))
    return tuple(float(x) for x in v)


def _num(v: Any, what: str, path: str, ok: Any, rule: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not ok(float(v)):
        raise error("E0613", f"{what}: expected {rule}, got {v!r}", _key_loc(path, what))
    return float(v)


def _tables(data: dict, key: str, path: str) -> list[dict]:
    """An array of tables (``[[objects]]``)."""
    v = data.get(key, [])
    if not isinstance(v, list) or not all(isinstance(x, dict) for x in v):
        raise error("E0613", f"'{key}' must be an array of tables ([[{key}]])",
                    _key_loc(path, key))
    return v


def _table(d: dict, key: str, path: str) -> dict:
    v = d.get(key, {})
    if not isinstance(v, dict):
        raise error("E0613", f"'{key}' must be a table", _key_loc(path, key))
    return v


# Every table and key a scene may have (samples/SCENE.md documents each; a test checks that):
# anything else is a mistake ('[[object]]', 'tranlate') that would otherwise be ignored.
SCHEMA: dict[str, frozenset[str]] = {
    "output": frozenset({"size", "format", "clear"}),
    "camera": frozenset({"eye", "at", "up", "fov_y", "near", "far"}),
    "lights": frozenset({"name", "position", "direction", "color", "ambient", "specular"}),
    "objects": frozenset({"mesh", "effect", "technique", "translate", "rotate", "scale",
                          "params", "textures", "defines"}),
    "post": frozenset({"effect", "technique", "params", "textures", "defines"}),
    "input": frozenset({"image"}),
    "variants": frozenset({"name", "params"}),
}


def _known(keys: Any, allowed: Any, what: str, where: str, path: str) -> None:
    """E0613 at the first key of ``keys`` not in ``allowed`` (``what``: 'a scene table' or
    'a key of [objects]'; ``where``: the table, for the location)."""
    for k in keys:
        if k not in allowed:
            hint = suggest(k, sorted(allowed))
            raise error("E0613", f"'{k}' is not {what} (samples/SCENE.md; there are: "
                                 f"{', '.join(sorted(allowed))}){hint}",
                        _key_loc(path, f"{where}.{k}" if where else k))


def _check_keys(data: dict, path: str) -> None:
    _known(data, SCHEMA, "a scene table", "", path)
    for table, keys in SCHEMA.items():
        v = data.get(table)
        entries = v if isinstance(v, list) else [v]
        for i, d in enumerate(entries):
            if isinstance(d, dict):
                where = f"{table}[{i}]" if isinstance(v, list) else table
                _known(d, keys, f"a key of [{table}]", where, path)


def _strs(d: dict) -> dict[str, str]:
    return {str(k): str(v) for k, v in d.items()}


def parse_scene(data: dict, path: str) -> Scene:
    _check_keys(data, path)
    s = Scene(path)
    out = _table(data, "output", path)
    if "size" in out:
        w, h = _vec(out["size"], 2, "output.size", path)
        if w != int(w) or h != int(h) or not (1 <= w <= 16384 and 1 <= h <= 16384):
            raise error("E0613", f"output.size: expected [W, H] with whole numbers 1..16384, "
                                 f"got {out['size']!r}", _key_loc(path, "output.size"))
        s.size = (int(w), int(h))
    if "format" in out:
        s.format = str(out["format"])
    if "clear" in out:
        s.clear = _vec(out["clear"], 4, "output.clear", path)  # type: ignore[assignment]
    cam = _table(data, "camera", path)
    c = Camera()
    for k in ("eye", "at", "up"):
        if k in cam:
            setattr(c, k, _vec(cam[k], 3, f"camera.{k}", path))
    if "fov_y" in cam:
        c.fov_y = _num(cam["fov_y"], "camera.fov_y", path, lambda x: 0 < x < 180,
                       "degrees between 0 and 180")
    if "near" in cam:
        c.near = _num(cam["near"], "camera.near", path, lambda x: x > 0, "a number > 0")
    if "far" in cam:
        c.far = _num(cam["far"], "camera.far", path, lambda x: x > c.near,
                     f"a number > near ({c.near:g})")
    s.camera = c
    for i, ld in enumerate(_tables(data, "lights", path)):
        light = Light(name=str(ld.get("name", f"PointLight{i}")))
        for k in ("position", "direction", "color", "ambient", "specular"):
            if k in ld:
                setattr(light, k, _vec(ld[k], 3, f"lights[{i}].{k}", path))
        s.lights.append(light)
    for i, od in enumerate(_tables(data, "objects", path)):
        if "mesh" not in od or "effect" not in od:
            raise error("E0613", f"objects[{i}] needs 'mesh' and 'effect'",
                        _key_loc(path, "objects"))
        o = SceneObject(str(od["mesh"]), str(od["effect"]), od.get("technique"))
        for k in ("translate", "rotate", "scale"):
            if k in od:
                setattr(o, k, _vec(od[k], 3, f"objects[{i}].{k}", path))
        o.params = dict(_table(od, "params", path))
        o.textures = _strs(_table(od, "textures", path))
        o.defines = _strs(_table(od, "defines", path))
        s.objects.append(o)
    for i, pd in enumerate(_tables(data, "post", path)):
        if "effect" not in pd:
            raise error("E0613", f"post[{i}] needs 'effect'", Location(path, 1, 1))
        s.post.append(PostEffect(str(pd["effect"]), pd.get("technique"),
                                 dict(_table(pd, "params", path)),
                                 _strs(_table(pd, "textures", path)),
                                 _strs(_table(pd, "defines", path))))
    inp = _table(data, "input", path)
    if "image" in inp:
        s.input_image = str(inp["image"])
    for i, vd in enumerate(_tables(data, "variants", path)):
        if "name" not in vd:
            raise error("E0613", f"variants[{i}] needs 'name'", Location(path, 1, 1))
        s.variants.append(Variant(str(vd["name"]), dict(_table(vd, "params", path))))
    if not s.objects and not s.post and not s.input_image:
        raise error("E0613", "the scene has no objects, no post effects and no input image",
                    Location(path, 1, 1))
    return s


def load_scene(path: str | os.PathLike) -> Scene:
    p = os.fspath(path)
    try:
        with open(p, "rb") as f:
            data = tomllib.load(f)
        reads.note(p)
    except OSError as e:
        raise error("E0613", f"cannot read scene '{p}': {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise error("E0613", f"bad TOML: {e}", _toml_error_loc(p, e)) from None
    return parse_scene(data, p)


def _toml_error_loc(path: str, e: tomllib.TOMLDecodeError) -> Location:
    """Where tomllib stopped: its ``lineno``/``colno`` (Python 3.14), else the position its
    message gives ('(at line 3, column 5)'), and '(at end of document)' is the end of the
    last line (an unclosed bracket is found there, not on line 1)."""
    import re
    line, col = getattr(e, "lineno", None), getattr(e, "colno", None)
    if isinstance(line, int) and isinstance(col, int):
        return Location(path, line, col)
    m = re.search(r"line (\d+), column (\d+)", str(e))
    if m:
        return Location(path, int(m.group(1)), int(m.group(2)))
    if "end of document" in str(e):
        try:
            with open(path, encoding="utf-8", errors="replace") as f:
                lines = f.read().splitlines() or [""]
        except OSError:
            lines = [""]
        n = len(lines)
        while n > 1 and not lines[n - 1].strip():
            n -= 1                                     # the last line with text on it
        return Location(path, n, len(lines[n - 1]) + 1)
    return Location(path, 1, 1)


def find_test_image(start_dir: str) -> str | None:
    here = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    for base in (start_dir, os.path.join(start_dir, ".."), os.getcwd(), here):
        for rel in ("textures/test_image.png", "samples/textures/test_image.png"):
            p = os.path.normpath(os.path.join(base, rel))
            if os.path.exists(p):
                return p
    return None


def gradient(size: tuple[int, int] = (256, 256)) -> np.ndarray:
    """The stand-in test image: red across, green down, blue a diagonal ramp, alpha 1."""
    w, h = size
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    r, g = (x + 0.5) / w, (y + 0.5) / h
    return np.stack([r, g, 0.5 * (r + g), np.ones_like(r)], -1).astype(np.float32)


def default_scene(fx_path: str, is_post: bool, input_image: str | None = None,
                  mesh: str = "sphere") -> Scene:
    """A bare .fx: object effects on ``mesh`` (a sphere) with the default camera/light; post
    effects on the test image (or ``input_image``)."""
    s = Scene(fx_path)
    # The effect is named from the scene's folder (the .fx's own): Scene.rel spells it back as
    # typed, so its diagnostics read 'blur.fx:3:5', not the absolute path.
    name = os.path.basename(fx_path)
    if is_post:
        s.post = [PostEffect(name)]
        s.input_image = input_image or find_test_image(os.path.dirname(os.path.abspath(fx_path))) \
            or "<gradient>"
        s.size_from_input = True
    else:
        s.objects = [SceneObject(mesh, name)]
        s.lights = [Light()]
    return s


# ---- rendering --------------------------------------------------------------------------------

class SceneRenderer:
    """Renders one ``Scene`` with a ``render.Runtime``."""

    def __init__(self, rt: Any, scene: Scene) -> None:
        self.rt = rt
        self.scene = scene
        # Loaded effects live on the runtime, so frames and variants reuse compiled programs.
        self._effects: dict[tuple, Any] = rt._scene_effects

    def effect(self, path: str, defines: dict[str, str], textures: dict[str, str],
               what: str | None = None) -> Any:
        """The loaded effect ``path`` (as the scene writes it); ``what`` ('objects[1]'): where
        the scene names it, for the error when the file is missing."""
        key = (os.path.abspath(self.scene.rel(path)), tuple(sorted(defines.items())),
               tuple(sorted(textures.items())), self.scene.base_dir,
               # absolute in the key: a relative -I is the current folder's, which may change
               tuple(os.path.abspath(d) for d in self.scene.include_dirs))
        if key not in self._effects:
            if what is not None and not os.path.isfile(self.scene.rel(path)):
                raise error("E0613", f"{what}.effect: cannot read '{self.scene.rel(path)}' "
                                     "(effect paths are relative to the scene file)",
                            _key_loc(self.scene.path, f"{what}.effect"))
            tex = {k: self.scene.rel(v) for k, v in textures.items()}
            self._effects[key] = self.rt.load(self.scene.rel(path), defines=defines or None,
                                              textures=tex,
                                              include_dirs=list(self.scene.include_dirs))
        return self._effects[key]

    def _check_textures(self, textures: dict[str, str], what: str) -> None:
        """E0604 at the scene's line for an image file the scene names that is not there:
        the texture loader's error points at the effect's texture declaration, which does not
        hold the path. With the checker fallback the runtime draws the checker (W0601)."""
        if self.rt.texture_fallback:
            return
        for name, file in textures.items():
            path = self.scene.rel(file)
            if not os.path.exists(path):
                raise error("E0604", f"{what}.textures.{name}: image file '{path}' not found "
                                     "(texture paths are relative to the scene file; "
                                     "--missing-textures=checker draws a checker instead)",
                            _key_loc(self.scene.path, f"{what}.textures.{name}"))

    def input_array(self, override: np.ndarray | None) -> np.ndarray | None:
        if override is not None:
            return override
        p = self.scene.input_image
        if p is None:
            return None
        if p == "<gradient>":
            return gradient()
        from fxc.runtime.textures import read_image
        path = self.scene.rel(p)
        if not os.path.exists(path):
            raise error("E0604", f"input image '{path}' not found",
                        _key_loc(self.scene.path, "input.image"))
        return read_image(path).faces[0][0]

    def render(self, *, size: tuple[int, int] | None, variant: str | None, time_s: float,
               overrides: dict[str, Any], input: np.ndarray | None, technique: str | None,
               textures: dict[str, str], stats: Any = None,
               format: str | None = None) -> np.ndarray:
        with self.rt.active():
            return self._render(size=size, variant=variant, time_s=time_s, overrides=overrides,
                                input=input, technique=technique, textures=textures,
                                stats=stats, format=format)

    def _render(self, *, size: tuple[int, int] | None, variant: str | None, time_s: float,
                overrides: dict[str, Any], input: np.ndarray | None, technique: str | None,
                textures: dict[str, str], stats: Any, format: str | None) -> np.ndarray:
        from fxc.runtime import gl
        from fxc.runtime.formats import lookup
        from fxc.runtime.execution import DrawItem, Execution, RenderStats

        sc = self.scene
        rt = self.rt
        stats = stats if stats is not None else RenderStats()
        inp = self.input_array(input)
        if size is None:
            size = (inp.shape[1], inp.shape[0]) if (inp is not None and sc.size_from_input) else sc.size
        size = (int(size[0]), int(size[1]))
        frame = sc.frame(size, time_s)
        last = rt._scene_clock.get(sc.path)
        frame.elapsed = 0.0 if last is None else time_s - last
        rt._scene_clock[sc.path] = time_s
        fmt = lookup(sc.format or format or "A8R8G8B8")
        # Frame buffers, depth buffer and each effect's targets persist from frame to frame
        # (``fxc render --frames N``: feedback effects read what the last frame left).
        shared = rt.frame_targets
        shared.resize(size)
        st = rt.state
        var_params: dict[str, Any] = {}
        if variant is not None:
            match = [v for v in sc.variants if v.name == variant]
            if not match:
                raise error("E0613", f"no variant '{variant}' in {sc.path}", Location(sc.path, 1, 1))
            var_params = match[0].params
        loose = {**var_params, **overrides}
        used_loose: set[str] = set()

        def apply(fx: Any, params: dict) -> None:
            # An effect file may serve several objects: set its values right before each use.
            fx.values.clear()
            for k, v in params.items():
                fx.set(k, v)
            for k, v in loose.items():
                if fx.set(k, v, strict=False):
                    used_loose.add(k)

        def prepare(path: str, params: dict, defines: dict, texs: dict, what: str) -> Any:
            self._check_textures({k: v for k, v in texs.items() if k not in textures}, what)
            fx = self.effect(path, defines, {**texs, **textures}, what)
            for k, v in params.items():
                try:
                    fx.set(k, v)
                except FxcError as e:       # the scene's own value: point at it
                    raise error(e.diagnostics.items[0].code,
                                f"{what}.params.{k}: {e.diagnostics.items[0].message}",
                                _key_loc(sc.path, f"{what}.params.{k}")) from None
            apply(fx, params)
            return fx

        objects = []
        for i, o in enumerate(sc.objects):
            fx = prepare(o.effect, o.params, o.defines, o.textures, f"objects[{i}]")
            tech = fx.choose(technique if technique and _has(fx, technique) else o.technique)
            objects.append((fx, tech, DrawItem(rt.mesh(o.mesh, sc.base_dir), o.world), o.params))
        posts = []
        for i, p in enumerate(sc.post):
            fx = prepare(p.effect, p.params, p.defines, p.textures, f"post[{i}]")
            tech = fx.choose(technique if technique and _has(fx, technique) else p.technique)
            posts.append((fx, tech, p.params))
        effects: list[Any] = [o[0] for o in objects] + [p[0] for p in posts]
        _check_overrides(sc.path, effects, technique, set(loose) - used_loose, textures)
        scene_items = [it for _, _, it, _ in objects]

        used: list[Any] = []

        def frame_buffer(i: int) -> Any:
            return shared.surface(("<frame buffer>", i), size, fmt)

        depth = shared.default_depth(size)
        current = frame_buffer(0)
        self._clear(rt, current, depth, sc.clear)
        for fx, tech, item, params in objects:
            apply(fx, params)
            targets = fx.targets(size)
            used.append(targets)
            Execution(fx, tech, targets, current, depth, frame, [item], None, None, stats,
                      scene_items).run_timed(planned=True)
            stats.technique = stats.technique or tech.name
        if inp is not None and not objects:
            src = rt.array_texture(("<scene input>", sc.path), inp)
            st.bind_framebuffer(shared.framebuffer((current,), depth))
            st.viewport(0, 0, *size)
            rt.blit(src, size)
        for k, (fx, tech, params) in enumerate(posts):
            apply(fx, params)
            prev = current
            current = frame_buffer(1 + k % 2)
            self._clear(rt, current, depth, sc.clear)
            targets = fx.targets(size)
            used.append(targets)

            def external(ex: Any, _loc: Any, src: Any = prev) -> None:
                ex.bind()
                rt.blit(src, ex.viewport)
            Execution(fx, tech, targets, current, depth, frame,
                      [DrawItem(rt.mesh("quad"), np.identity(4))], external, prev, stats,
                      scene_items).run_timed(planned=True)
            stats.technique = stats.technique or tech.name
        st.bind_read_framebuffer(shared.framebuffer((current,), None))
        st.set("pack_alignment", 1)
        rt.counters.readbacks += 1
        out = gl.read_rgba_f32(0, *size)
        stats.target_bytes = sum(t.bytes_used() for t in {id(u): u for u in used}.values()) \
            + shared.bytes_used()
        return out

    @staticmethod
    def _clear(rt: Any, color: Any, depth: Any, clear: tuple[float, ...]) -> None:
        from fxc.runtime.frame_ops import clear_all
        rt.state.bind_framebuffer(rt.frame_targets.framebuffer((color,), depth))
        rt.state.viewport(0, 0, *color.size)
        clear_all(clear, 1.0, 0, 1, rt.state)


def _check_overrides(path: str, effects: list[Any], technique: str | None,
                     missing_params: set[str], textures: dict[str, str]) -> None:
    """Command-line mistakes (--technique, --set, --texture naming nothing): errors without a
    location (a caret on line 1 of the file would point at nothing) that name the file and
    what it does have."""
    if technique and not any(_has(fx, technique) for fx in effects):
        have = _names(t.name for fx in effects for t in fx.effect.techniques)
        raise error("E0612", f"--technique {technique}: no technique of that name in "
                             f"{path} (techniques: {have})")
    if missing_params:
        have = _names(p.name for fx in effects for p in fx.effect.parameters)
        raise error("E0614", f"no parameter {', '.join(map(repr, sorted(missing_params)))} in "
                             f"{path} (parameters: {have})")
    unknown = [n for n in textures
               if not any(t.name == n for fx in effects for t in fx.effect.textures)]
    if unknown:
        have = _names(t.name for fx in effects for t in fx.effect.textures)
        raise error("E0604", f"--texture {', '.join(map(repr, sorted(unknown)))}: no "
                             f"texture of that name in {path} (textures: {have})")


def _names(names: Any) -> str:
    seen = list(dict.fromkeys(names))
    return ", ".join(seen) if seen else "none"


def _has(fx: Any, technique: str) -> bool:
    return any(t.name == technique for t in fx.effect.techniques)

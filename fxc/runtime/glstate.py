"""The GL state the runtime touches: set only on change, counted, and handed back as found.

Input:  state requests from the runtime (``GLState.enable(BLEND, True)``, ``blend_func(...)``,
        ``bind_framebuffer(fbo)``, ``bind_texture(unit, tex)``, ...), in a context that is
        current (the runtime's own, or a host's: ``Runtime(ctx=...)``).
Output: the raw GL calls that change something, ``Counters`` of the work done, and at the end
        of a session (``end()``) the host's values put back.

Invariants:
- A session starts knowing nothing. The first request for a piece of state reads its current
  value (``glGet*``) and remembers it as the host's; a request equal to the current value makes
  no GL call. So the runtime changes only what differs from what it needs, and ``end()`` puts
  back exactly the pieces it changed (in the order that makes the restore itself correct:
  texture units before the active unit, framebuffers before the viewport).
- Restored at ``end()``: enables (blend, depth test, cull face, stencil test, scissor test),
  depth func/mask, blend func/equation/colour, cull face, front face, polygon mode, colour write
  masks of draw buffers 0-3, stencil func/ops/masks, viewport, draw and read framebuffer,
  pack alignment, the active texture unit, every texture unit's 2D/cube/3D binding and sampler
  object the runtime bound, the current program and vertex array (moderngl's ``render`` binds
  those), the clip control (origin, depth mode; set only in frames drawn into a bottom-up
  destination, render_to's origin="lower-left").
- Not restored (documented for hosts): moderngl's scratch texture unit
  (``ctx.default_texture_unit``) and the ``GL_ARRAY_BUFFER`` / ``GL_ELEMENT_ARRAY_BUFFER``
  bindings, which moderngl itself changes when it *creates* textures, buffers and vertex
  arrays (the first frame, a resize); moderngl hosts rebind those on every use anyway.
- Not restorable: a program the host deleted while it was current (GL only flags it; the
  runtime's first ``glUseProgram`` deletes it for good, and binding its name again is
  GL_INVALID_VALUE, left pending). A host that deletes its current program binds another
  before it draws anyway.
- ``restore=False`` (``Runtime(ctx=..., restore_state=False)``): no ``glGet`` at all and no
  restore. Each session starts with every piece of state unknown, so the first request for it
  is issued for real; the host finds the state the last pass left (documented in the README:
  framebuffer, viewport, program, vertex array, texture units and samplers, blend / depth /
  cull / stencil / scissor state, colour masks, active unit), except the clip control, which
  moderngl has no API for: put back at GL's default (``HOST_DEFAULTS``). For hosts that set
  their own state before each draw anyway: glGet stalls a threaded GL driver, a redundant
  set does not.
- A frame plan's requests are compiled once (``compile``: the reader of the host's value and
  the GL call with its arguments bound) and replayed by ``replay``: the same reads, GL calls
  and counts, in the same order, as ``set`` of each (tests/runtime/test_runtime_replay_work.py).
- moderngl calls that bind behind the tracker's back (texture creation / ``build_mipmaps``,
  ``vao.render``) are followed by ``forget(...)`` so the next request is issued for real;
  a draw is preceded by ``before_draw`` so the host's program and vertex array are read
  before moderngl binds the runtime's (a replayed frame uploads no uniform: its first draw
  is the first thing that binds a program).
- ``end()`` puts back the unit bindings of the unit active when it begins first and those of
  the host's active unit last, so the units are visited with the fewest ``glActiveTexture``;
  with GL 4.5's ``glBindTextureUnit`` (``bind_unit``) a host's non-zero texture goes back
  without visiting its unit at all.
"""
from __future__ import annotations

import contextlib
import ctypes
import functools
from dataclasses import dataclass, field, fields
from typing import Any, Callable, Iterator, NamedTuple

from fxc.runtime import gl
from fxc.runtime.gl import GL

# glGet enums (Khronos gl.xml).
DEPTH_FUNC = 0x0B74
DEPTH_WRITEMASK = 0x0B72
BLEND_SRC_RGB, BLEND_DST_RGB, BLEND_SRC_ALPHA, BLEND_DST_ALPHA = 0x80C9, 0x80C8, 0x80CB, 0x80CA
BLEND_EQUATION_RGB, BLEND_EQUATION_ALPHA = 0x8009, 0x883D
BLEND_COLOR = 0x8005
CULL_FACE_MODE = 0x0B45
FRONT_FACE = 0x0B46
POLYGON_MODE = 0x0B40
COLOR_WRITEMASK = 0x0C23
STENCIL_FUNC, STENCIL_VALUE_MASK, STENCIL_REF = 0x0B92, 0x0B93, 0x0B97
STENCIL_FAIL, STENCIL_PASS_DEPTH_FAIL, STENCIL_PASS_DEPTH_PASS = 0x0B94, 0x0B95, 0x0B96
STENCIL_WRITEMASK = 0x0B98
STENCIL_BACK_FUNC, STENCIL_BACK_FAIL = 0x8800, 0x8801
STENCIL_BACK_PASS_DEPTH_FAIL, STENCIL_BACK_PASS_DEPTH_PASS = 0x8802, 0x8803
STENCIL_BACK_REF, STENCIL_BACK_VALUE_MASK, STENCIL_BACK_WRITEMASK = 0x8CA3, 0x8CA4, 0x8CA5
VIEWPORT = 0x0BA2
DRAW_FRAMEBUFFER_BINDING, READ_FRAMEBUFFER_BINDING = 0x8CA6, 0x8CAA
ACTIVE_TEXTURE = 0x84E0
TEXTURE_BINDING = {gl.TEXTURE_2D: 0x8069, 0x8513: 0x8514, 0x806F: 0x806A}  # 2D, CUBE, 3D
SAMPLER_BINDING = 0x8919
CURRENT_PROGRAM = 0x8B8D
VERTEX_ARRAY_BINDING = 0x85B5
SCISSOR_TEST = 0x0C11
CLIP_ORIGIN, CLIP_DEPTH_MODE = 0x935C, 0x935D       # GL 4.5 / ARB_clip_control
LOWER_LEFT, UPPER_LEFT, NEGATIVE_ONE_TO_ONE = 0x8CA1, 0x8CA2, 0x935E
CAPS = (gl.BLEND, gl.DEPTH_TEST, gl.CULL_FACE, gl.STENCIL_TEST, SCISSOR_TEST)


@dataclass(slots=True)
class Counters:
    """Work the runtime did, for tests and the benchmark (counts, never times)."""
    draws: int = 0
    clears: int = 0
    # Clears of one plane of a packed depth-stencil buffer (Clear=Depth or Clear=Stencil alone):
    # the driver must keep the other plane, a read-modify-write of the buffer instead of a write.
    masked_clears: int = 0
    script_commands: int = 0        # SAS script commands interpreted (0 on a replayed frame)
    plans_recorded: int = 0         # frame plans recorded (plan.py)
    state_changes: int = 0          # GL state calls made (not counting end-of-session restores)
    restores: int = 0               # GL state calls made by ``end()``
    queries: int = 0                # pieces of host state read (first use in a session)
    gl_gets: int = 0                # the glGet*/glIsEnabled calls those reads made
    uniform_uploads: int = 0        # uniform writes (values that changed)
    texture_uploads: int = 0        # texel uploads from host memory (images, arrays)
    texture_binds: int = 0
    sampler_binds: int = 0
    framebuffer_binds: int = 0
    textures_allocated: int = 0     # render targets, depth buffers, frame buffers, host arrays
    framebuffers_allocated: int = 0
    programs_linked: int = 0
    vertex_arrays_allocated: int = 0
    buffers_allocated: int = 0
    samplers_allocated: int = 0
    readbacks: int = 0

    def snapshot(self) -> "Counters":
        return Counters(*(getattr(self, f.name) for f in fields(self)))

    def since(self, before: "Counters") -> "Counters":
        return Counters(*(getattr(self, f.name) - getattr(before, f.name) for f in fields(self)))

    def as_dict(self) -> dict[str, int]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


_GET = {"glGetIntegerv": (None, ctypes.c_uint, ctypes.POINTER(ctypes.c_int)),
        "glGetFloatv": (None, ctypes.c_uint, ctypes.POINTER(ctypes.c_float)),
        "glGetBooleani_v": (None, ctypes.c_uint, ctypes.c_uint, ctypes.POINTER(ctypes.c_ubyte)),
        "glIsEnabled": (ctypes.c_ubyte, ctypes.c_uint),
        "glBindSampler": (None, ctypes.c_uint, ctypes.c_uint),
        "glUseProgram": (None, ctypes.c_uint),
        "glBindVertexArray": (None, ctypes.c_uint),
        "glClipControl": (None, ctypes.c_uint, ctypes.c_uint),
        "glBindTextureUnit": (None, ctypes.c_uint, ctypes.c_uint)}
gl._SIGS.update(_GET)   # resolved lazily by gl.GL like the others


_INTS = (ctypes.c_int * 4)()
_FLOATS = (ctypes.c_float * 4)()
_BOOLS = (ctypes.c_ubyte * 4)()
_UNSIGNED = {STENCIL_VALUE_MASK, STENCIL_WRITEMASK, STENCIL_BACK_VALUE_MASK,
             STENCIL_BACK_WRITEMASK}


def _ints(pname: int, n: int = 1) -> tuple[int, ...]:
    # One buffer for every read (GL writes at most 4 values for the pnames used here).
    GL.glGetIntegerv(pname, _INTS)
    if pname in _UNSIGNED:
        return tuple(int(_INTS[i]) & 0xFFFFFFFF for i in range(n))
    return (_INTS[0],) if n == 1 else tuple(_INTS[:n])


def _floats(pname: int, n: int) -> tuple[float, ...]:
    GL.glGetFloatv(pname, _FLOATS)
    return tuple(_FLOATS[:n])


@dataclass(slots=True)
class GLState:
    """Shadow of the GL state for one session (see the module docstring)."""
    counters: Counters = field(default_factory=Counters)
    _cur: dict[Any, Any] = field(default_factory=dict)
    _saved: dict[Any, Any] = field(default_factory=dict)
    _order: list[Any] = field(default_factory=list)
    active: bool = False
    restore: bool = True          # read the host's state first and put it back at end()
    # glBindTextureUnit is there (GL 4.5 / ARB_direct_state_access): end() puts a host's
    # non-zero texture back on its unit without glActiveTexture (zero unbinds every target of
    # the unit, so a zero goes back through the active unit as without it).
    bind_unit: bool = False
    _calls: dict[Any, Callable[[], None]] = field(default_factory=dict)   # _set_raw's
    # A plan.Recorder while a frame plan is recorded: told every request and every piece of
    # state that becomes unknown (notes, forgets), so that it keeps the requests a replay needs.
    recorder: Any = None

    # --- session ------------------------------------------------------------------------
    def begin(self) -> None:
        self._cur.clear()
        self._saved.clear()
        self._order.clear()
        self.active = True

    def end(self) -> None:
        """Put back every piece of state changed since ``begin`` (the host's values)."""
        # Units first (they need the active unit), the active unit last; the framebuffer
        # before the viewport has no dependency in GL, but keep a fixed, readable order.
        # The unit now active first (its bindings go back without a glActiveTexture), the
        # host's active unit last (no glActiveTexture after it to put the host's back).
        active = self._cur.get("active_texture", UNKNOWN)
        first = active - gl.TEXTURE0 if isinstance(active, int) else -1
        host = self._saved.get("active_texture", UNKNOWN)
        last = host - gl.TEXTURE0 if isinstance(host, int) else -1
        order = (*self._order, first, last)
        keys = _RESTORE_ORDER.get(order)
        if keys is None:
            keys = _RESTORE_ORDER[order] = sorted(
                self._order, key=lambda k: _restore_rank(k, first, last))
            if len(_RESTORE_ORDER) > 256:
                _RESTORE_ORDER.pop(next(iter(_RESTORE_ORDER)))
        bind_unit = self.bind_unit
        for k in keys:
            if k == "active_texture":
                continue
            v = self._saved[k]
            if self._cur.get(k, UNKNOWN) != v:
                if bind_unit and v and isinstance(k, tuple) and k[0] == "tex":
                    # v was read as this target's binding: it is a texture of that target.
                    GL.glBindTextureUnit(k[1], v)
                else:
                    self._set_raw(k, v)
                self.counters.restores += 1
        if "active_texture" in self._saved and \
                self._cur.get("active_texture", UNKNOWN) != self._saved["active_texture"]:
            GL.glActiveTexture(self._saved["active_texture"])
            self.counters.restores += 1
        if not self.restore:
            # State moderngl hosts never set (they cannot): handed back at GL's default even
            # without restore, or every later draw of the host would be mirrored.
            for k, v in HOST_DEFAULTS.items():
                cur = self._cur.get(k, UNKNOWN)
                if cur is not UNKNOWN and cur != v:
                    self._set_raw(k, v)
                    self.counters.restores += 1
        self._cur.clear()
        self._saved.clear()
        self._order.clear()
        self.active = False

    @contextlib.contextmanager
    def unplanned(self) -> Iterator[None]:
        """Requests of work done once, never replayed (an allocation's): kept out of a frame
        plan being recorded, and unknown to it afterwards (plan.Recorder.unplanned)."""
        if self.recorder is None:
            yield
            return
        with self.recorder.unplanned():
            yield

    def forget(self, *keys: Any) -> None:
        """moderngl changed these behind our back: the next request is issued for real."""
        for k in keys:
            if self.recorder is not None:
                self.recorder.forget(k)
            if k in self._cur:
                self._cur[k] = UNKNOWN

    def forget_all(self) -> None:
        """After a host callback (``scene=``): any state may have changed; the host's values
        saved at the start of the session are kept for ``end()``."""
        if self.recorder is not None:
            self.recorder.forget_all()
        for k in self._cur:
            self._cur[k] = UNKNOWN
        for k in ("fbo", "read_fbo", "viewport", "program", "vao", "active_texture"):
            self.note(k)

    def hand_back(self, key: Any) -> None:
        """Put ``key`` back to the host's value now (before a host callback draws), if this
        session changed it (restore=False: to GL's default, for the state hosts never set,
        ``HOST_DEFAULTS``)."""
        cur = self._cur.get(key, UNKNOWN)
        if key in self._saved:
            if cur != self._saved[key]:
                self.set(key, self._saved[key])
        elif key in HOST_DEFAULTS and cur is not UNKNOWN and cur != HOST_DEFAULTS[key]:
            self.set(key, HOST_DEFAULTS[key])

    def before_draw(self) -> None:
        """Before ``vao.render``, which binds moderngl's program and vertex array behind the
        tracker: the host's are read now (first use in the session), not after moderngl has
        bound the runtime's, and both are unknown from here on (nothing between this and the
        render goes through the tracker, so once before it is enough)."""
        self.note("program")
        self.note("vao")

    def scratch(self) -> None:
        """Before moderngl creates a texture, writes texels or builds mipmaps: it binds on its
        scratch unit, leaving that unit active."""
        self.note("active_texture")

    # --- generic ------------------------------------------------------------------------
    def note(self, key: Any) -> None:
        """Record the host's value of ``key`` before something outside us changes it."""
        if self.recorder is not None:
            self.recorder.forget(key)
        if not self.restore:
            self._cur[key] = UNKNOWN
            return
        if key not in self._saved:
            self._saved[key] = self._query(key)
            self._order.append(key)
        self._cur[key] = UNKNOWN

    def set(self, key: Any, value: Any) -> bool:
        rec = self.recorder
        if rec is not None:
            rec.request(key, value)
            # Requests made on the way (the active unit of a texture bind) are not the
            # caller's: the recorder treats what they change as unknown (plan.py).
            self.recorder = None
            try:
                return self.set(key, value)
            finally:
                self.recorder = rec
        if self.restore and key not in self._saved:
            v = self._query(key)
            self._saved[key] = v
            self._cur[key] = v
            self._order.append(key)
        if self._cur.get(key, UNKNOWN) == value:
            return False
        self._set_raw(key, value)
        self._cur[key] = value
        self.counters.state_changes += 1
        return True

    def _query(self, key: Any) -> Any:
        c = self.counters
        c.queries += 1
        if isinstance(key, tuple):
            c.gl_gets += 1
            if key[0] in ("tex", "smp"):
                # The unit's binding is read through the active unit (a request of its own).
                self.set("active_texture", gl.TEXTURE0 + key[1])
            return _reader(key)()
        item = _ITEMS[key]
        c.gl_gets += item.gets
        return item.read()

    def _set_raw(self, key: Any, v: Any) -> None:
        if isinstance(key, tuple) and key[0] == "tex":
            self.set("active_texture", gl.TEXTURE0 + key[1])   # glBindTexture binds on it
        call = self._calls.get((key, v))
        if call is None:
            # The GL call with its arguments bound, kept: a frame sets and restores the same
            # values frame after frame. Per session object, not per module: entry points are
            # bound when made (a test's GL call log is installed before the runtime exists).
            if len(self._calls) >= 1024:
                self._calls.clear()
            fn, args = _gl_call(key, v)
            call = self._calls[(key, v)] = functools.partial(fn, *args)
        call()

    # --- replayed requests (plan.py) ----------------------------------------------------
    def compile(self, key: Any, value: Any) -> Request:
        """A request that a frame plan replays every frame, resolved once: how to read the
        host's value and how to issue this very value (a GL call with its arguments bound),
        so that ``replay`` does the work of ``set`` without its dispatch."""
        count = _BIND_COUNTERS.get(key if isinstance(key, str) else key[0])
        if isinstance(key, tuple) and key[0] in ("tex", "smp"):
            # These switch the active unit on the way (a tracked request of its own).
            return (key, value, None, None, 0, count)
        fn, args = _gl_call(key, value)
        gets = 1 if isinstance(key, tuple) else _ITEMS[key].gets
        return (key, value, _reader(key), functools.partial(fn, *args), gets, count)

    def replay(self, requests: tuple[Request, ...]) -> None:
        """``set(key, value)`` for each compiled request, in order: the same reads of the
        host's values (first use in the session), the same GL calls where the value differs,
        the same counts."""
        if self.recorder is not None:       # a replay inside a recording: keep it exact
            for key, value, _g, _p, _n, count in requests:
                if self.set(key, value) and count:
                    setattr(self.counters, count, getattr(self.counters, count) + 1)
            return
        cur, saved, restore, c = self._cur, self._saved, self.restore, self.counters
        for key, value, get, put, gets, count in requests:
            if get is None or put is None:       # the unit keys (compile)
                changed = self.set(key, value)
            else:
                if restore and key not in saved:
                    c.queries += 1
                    c.gl_gets += gets
                    saved[key] = cur[key] = get()
                    self._order.append(key)
                changed = cur.get(key, UNKNOWN) != value
                if changed:
                    put()
                    cur[key] = value
                    c.state_changes += 1
            if changed and count:
                setattr(c, count, getattr(c, count) + 1)

    # --- typed helpers ------------------------------------------------------------------
    def enable(self, cap: int, on: bool) -> None:
        self.set(("cap", cap), bool(on))

    def color_mask(self, i: int, r: int, g: int, b: int, a: int) -> None:
        self.set(("mask", i), (int(bool(r)), int(bool(g)), int(bool(b)), int(bool(a))))

    def bind_framebuffer(self, fbo: int) -> None:
        """The framebuffer draws and clears go to (GL_DRAW_FRAMEBUFFER only: the read binding
        is the host's until a readback needs it, one glGet less a frame)."""
        if self.set("fbo", fbo):
            self.counters.framebuffer_binds += 1

    def bind_read_framebuffer(self, fbo: int) -> None:
        """The framebuffer a readback (glReadPixels) reads."""
        if self.set("read_fbo", fbo):
            self.counters.framebuffer_binds += 1

    def viewport(self, x: int, y: int, w: int, h: int) -> None:
        self.set("viewport", (x, y, w, h))

    def bind_texture(self, unit: int, target: int, glo: int) -> None:
        if self.set(("tex", unit, target), glo):
            self.counters.texture_binds += 1

    def bind_sampler(self, unit: int, glo: int) -> None:
        if self.set(("smp", unit), glo):
            self.counters.sampler_binds += 1


# A compiled request (GLState.compile): key, value, read the host's value (None: through
# ``set``), issue the value, glGet calls of the read, the Counters field a change adds to.
Request = tuple[Any, Any, "Callable[[], Any] | None", "Callable[[], None] | None", int,
                "str | None"]
_BIND_COUNTERS = {"fbo": "framebuffer_binds", "read_fbo": "framebuffer_binds",
                  "tex": "texture_binds", "smp": "sampler_binds"}


# GL's default of state that moderngl has no API for (so hosts rely on the default).
HOST_DEFAULTS: dict[str, Any] = {"clip_control": (LOWER_LEFT, NEGATIVE_ONE_TO_ONE)}


class _Unknown:
    def __repr__(self) -> str:
        return "<unknown>"


# A value nobody knows (changed behind the tracker's back, or by work a frame plan does not
# replay): equal to no value, so the next request for it is issued (and recorded, plan.py).
UNKNOWN = _Unknown()


def _restore_rank(k: Any, first_unit: int = -1, last_unit: int = -1) -> tuple[int, str]:
    """Unit keys first (they need the active unit): those of ``first_unit`` (the unit active
    when ``end()`` begins), then the others, those of ``last_unit`` (the host's active unit)
    last."""
    if isinstance(k, tuple) and k[0] in ("tex", "smp"):
        return (0 if k[1] == first_unit else 2 if k[1] == last_unit else 1, str(k))
    return (3, str(k))


# The order end() restores a session's keys in, by the order they were first touched (a
# frame plan touches the same keys in the same order every frame: sorted once).
_RESTORE_ORDER: dict[tuple, list] = {}


def _stencil_mask(v: tuple[int, int]) -> None:
    GL.glStencilMaskSeparate(gl.FRONT, v[0])
    GL.glStencilMaskSeparate(gl.BACK, v[1])


def _int(pname: int) -> Callable[[], int]:
    """A reader of one integer (one glGet call, no Python frame between it and GL)."""
    buf = _INTS

    def read() -> int:
        GL.glGetIntegerv(pname, buf)
        return buf[0]
    return read


def _ints_of(*pnames: int) -> Callable[[], tuple[int, ...]]:
    """A reader of one integer from each of ``pnames`` (one glGet call each)."""
    buf = _INTS

    def read() -> tuple[int, ...]:
        out = []
        f = GL.glGetIntegerv
        for p in pnames:
            f(p, buf)
            out.append(int(buf[0]) & 0xFFFFFFFF if p in _UNSIGNED else buf[0])
        return tuple(out)
    return read


def _is_enabled(cap: int) -> bool:
    return bool(GL.glIsEnabled(cap))


def _color_mask(index: int) -> tuple[int, ...]:
    b = _BOOLS
    GL.glGetBooleani_v(COLOR_WRITEMASK, index, b)
    return (int(bool(b[0])), int(bool(b[1])), int(bool(b[2])), int(bool(b[3])))


def _unit_binding(pname: int) -> int:
    """A binding of the active texture unit (the caller made the unit active)."""
    GL.glGetIntegerv(pname, _INTS)
    return _INTS[0]


class _Item(NamedTuple):
    """One piece of GL state that is not per-unit or per-index: how its current value is read
    (``read``, making ``gets`` glGet calls) and the GL call that sets a value: ``entry`` (an
    entry point's name in ``gl.GL``, looked up when a call is made or a request compiled, or a
    function) called with ``prefix`` and then the value, its items where ``spread``."""
    read: Callable[[], Any]
    gets: int
    entry: "str | Callable[..., None]"
    prefix: tuple = ()
    spread: bool = False


# The one table of those pieces: what ``GLState`` reads (``_query``), sets (``_set_raw``) and
# compiles for replay (``compile``) all come from here, so a replayed frame cannot set or read
# a piece otherwise than an interpreted one.
_ITEMS: dict[str, _Item] = {
    "depth_func": _Item(_int(DEPTH_FUNC), 1, "glDepthFunc"),
    "depth_mask": _Item(lambda: int(bool(_ints(DEPTH_WRITEMASK)[0])), 1, "glDepthMask"),
    "blend_func": _Item(_ints_of(BLEND_SRC_RGB, BLEND_DST_RGB, BLEND_SRC_ALPHA, BLEND_DST_ALPHA),
                        4, "glBlendFuncSeparate", spread=True),
    "blend_eq": _Item(_ints_of(BLEND_EQUATION_RGB, BLEND_EQUATION_ALPHA), 2,
                      "glBlendEquationSeparate", spread=True),
    "blend_color": _Item(lambda: _floats(BLEND_COLOR, 4), 1, "glBlendColor", spread=True),
    "cull_face": _Item(_int(CULL_FACE_MODE), 1, "glCullFace"),
    "front_face": _Item(_int(FRONT_FACE), 1, "glFrontFace"),
    "polygon_mode": _Item(lambda: _ints(POLYGON_MODE, 2)[0], 1, "glPolygonMode",
                          (gl.FRONT_AND_BACK,)),
    "stencil_front": _Item(_ints_of(STENCIL_FUNC, STENCIL_REF, STENCIL_VALUE_MASK), 3,
                           "glStencilFuncSeparate", (gl.FRONT,), True),
    "stencil_back": _Item(_ints_of(STENCIL_BACK_FUNC, STENCIL_BACK_REF, STENCIL_BACK_VALUE_MASK),
                          3, "glStencilFuncSeparate", (gl.BACK,), True),
    "stencil_op_front": _Item(_ints_of(STENCIL_FAIL, STENCIL_PASS_DEPTH_FAIL,
                                       STENCIL_PASS_DEPTH_PASS), 3,
                              "glStencilOpSeparate", (gl.FRONT,), True),
    "stencil_op_back": _Item(_ints_of(STENCIL_BACK_FAIL, STENCIL_BACK_PASS_DEPTH_FAIL,
                                      STENCIL_BACK_PASS_DEPTH_PASS), 3,
                             "glStencilOpSeparate", (gl.BACK,), True),
    "stencil_mask": _Item(_ints_of(STENCIL_WRITEMASK, STENCIL_BACK_WRITEMASK), 2, _stencil_mask),
    "viewport": _Item(lambda: _ints(VIEWPORT, 4), 1, "glViewport", spread=True),
    "fbo": _Item(_int(DRAW_FRAMEBUFFER_BINDING), 1, "glBindFramebuffer", (gl.DRAW_FRAMEBUFFER,)),
    "read_fbo": _Item(_int(READ_FRAMEBUFFER_BINDING), 1, "glBindFramebuffer",
                      (gl.READ_FRAMEBUFFER,)),
    "pack_alignment": _Item(_int(gl.PACK_ALIGNMENT), 1, "glPixelStorei", (gl.PACK_ALIGNMENT,)),
    "active_texture": _Item(_int(ACTIVE_TEXTURE), 1, "glActiveTexture"),
    "program": _Item(_int(CURRENT_PROGRAM), 1, "glUseProgram"),
    "vao": _Item(_int(VERTEX_ARRAY_BINDING), 1, "glBindVertexArray"),
    "clip_control": _Item(_ints_of(CLIP_ORIGIN, CLIP_DEPTH_MODE), 2, "glClipControl",
                          spread=True),
}


def _reader(key: Any) -> Callable[[], Any]:
    """What reads the current value of ``key`` (a unit key's: of the active unit)."""
    if isinstance(key, str):
        return _ITEMS[key].read
    read = _READERS.get(key)
    if read is None:
        kind = key[0]
        read = functools.partial(_is_enabled, key[1]) if kind == "cap" else \
            functools.partial(_color_mask, key[1]) if kind == "mask" else \
            functools.partial(_unit_binding, TEXTURE_BINDING[key[2]]) if kind == "tex" else \
            functools.partial(_unit_binding, SAMPLER_BINDING)
        _READERS[key] = read
    return read


# The readers of the per-cap, per-buffer and per-unit keys, made once (they look their GL
# entry points up when called); a few dozen keys at most.
_READERS: dict[Any, Callable[[], Any]] = {}


def _gl_call(key: Any, v: Any) -> tuple[Callable[..., None], tuple]:
    """The GL call (entry point, arguments) that sets ``key`` to ``v`` (a ``tex`` key's on the
    active unit, which the caller sets)."""
    if isinstance(key, str):
        item = _ITEMS[key]
        entry = item.entry
        fn = getattr(GL, entry) if isinstance(entry, str) else entry
        return fn, ((*item.prefix, *v) if item.spread else (*item.prefix, v))
    kind = key[0]
    if kind == "cap":
        return (GL.glEnable if v else GL.glDisable), (key[1],)
    if kind == "mask":
        return GL.glColorMaski, (key[1], *v)
    if kind == "tex":
        return GL.glBindTexture, (key[2], v)
    return GL.glBindSampler, (key[1], v)

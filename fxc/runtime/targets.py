"""Render targets, depth buffers and framebuffers for one render (FX Composer semantics).

Input:  effect ``Texture`` entries used as targets (Dimensions, Width/Height, ViewportRatio,
        Format, MipLevels, depth formats), the output size.
Output: ``GpuTexture`` colour targets (moderngl textures), raw GL depth(-stencil) textures and
        renderbuffers, GL framebuffer objects binding them; ``bytes_used()``.

Invariants:
- Sizes: ``Dimensions`` wins, else ``ViewportRatio`` of the output size rounded like FX Composer
  (``max(1, int(size * ratio))``), else the output size. Limits (E0605, each named, settable
  with ``--limit``): ``MAX_SIZE`` per side, ``target-pixels`` per target, ``target-memory``
  for all the targets of one render together, checked before a target is allocated.
- Targets are created lazily, when a script binds one or a compiled program samples one, so a
  render allocates only what the executed technique reaches.
- A colour target without ``RenderDepthStencilTarget`` uses the *default depth* buffer of its
  size (D24S8), one per size, shared (D3D9 shares the auto depth-stencil surface).
- ``stencil=False`` (the effect never enables the stencil test, ``states.uses_stencil``): the
  effect's depth-stencil targets get no stencil plane (D24S8 -> D24X8, D15S1 -> D16). Nothing
  can read that plane, and keeping it would turn every ``Clear=Depth`` into a masked clear that
  must preserve it (a read-modify-write of the whole buffer instead of a write).
- Persistence (FX Composer semantics): a ``Targets`` lives as long as its effect
  (``LoadedEffect.targets``); targets keep their contents from frame to frame. ``resize`` to a
  new output size releases only what depends on it (``ViewportRatio`` or no size: the output
  size) and the framebuffers that reference what it released; fixed-size targets stay.
  Except that the viewport-dependent targets of the last ``sizes_kept - 1`` other sizes
  (default: 1) are put aside instead of released, with their framebuffers and contents, and
  taken back when that size returns: a host alternating two sizes (two viewports) allocates
  nothing after the first frame of each, each size keeping its own contents; a third size
  releases the least recently used set. ``reserve`` counts the sets put aside.
- ``surface(key, size, fmt)``: a named colour or depth surface (the runtime's frame buffers,
  its row-flip scratch textures) kept while its size and format stay the same, released when
  they change.
- Every allocation is counted in ``counters`` (glstate.py); GL binds go through ``state``.
- Aliasing (opt-in: ``Runtime(alias_targets=True)`` or ``FXC_ALIAS_TARGETS=1``): colour targets
  of one technique run with the same size/format/levels and disjoint lifetimes share one
  texture (``plan_aliases``); a target read before it is written is never shared.
  ``bytes_used`` counts shared storage once, so the saving is measured.
"""
from __future__ import annotations

import ctypes
from dataclasses import dataclass, field

import moderngl

from fxc.runtime import gl
from fxc.runtime.errors import Warnings, error
from fxc.runtime.formats import DEFAULT_DEPTH, FORMATS, FormatInfo, lookup
from fxc.runtime.gl import GL
from fxc.runtime.glstate import Counters, GLState
from fxc.runtime.textures import GpuTexture
from fxc.effect.model import Texture
from fxc.limits import DEFAULT as DEFAULT_LIMITS, Limits, limit_hint

MAX_SIZE = 16384


def target_size(tex: Texture, output: tuple[int, int],
                limits: Limits = DEFAULT_LIMITS) -> tuple[int, int]:
    if tex.dimensions:
        w, h = int(tex.dimensions[0]), int(tex.dimensions[1])
    elif tex.viewport_ratio:
        rx, ry = tex.viewport_ratio
        w, h = max(1, int(output[0] * float(rx))), max(1, int(output[1] * float(ry))) 
    else:
        w, h = output
    if not (0 < w <= MAX_SIZE and 0 < h <= MAX_SIZE):
        raise error("E0605", f"render target '{tex.name}' size {w}x{h} is outside 1..{MAX_SIZE}",
                    tex.location)
    if w * h > limits.target_pixels:
        raise error("E0605", f"render target '{tex.name}' size {w}x{h} has more than "
                             f"{limits.target_pixels} pixels ({limit_hint('target_pixels', limits)})",
                    tex.location)
    return (w, h)


def mip_count(w: int, h: int) -> int:
    return max(w, h).bit_length()


def make_color(ctx: moderngl.Context, name: str, size: tuple[int, int], fmt: FormatInfo,
               levels: int = 1, state: GLState | None = None) -> GpuTexture:
    if state is not None:
        state.scratch()        # moderngl binds the new texture on its scratch unit
        state.counters.textures_allocated += 1
    tex = ctx.texture(size, fmt.components, dtype=fmt.dtype)
    tex.swizzle = fmt.swizzle
    nbytes = size[0] * size[1] * fmt.bytes_per_texel
    if levels > 1:
        tex.build_mipmaps(0, levels - 1)
        nbytes = int(nbytes * 4 / 3)
    if state is not None:
        _zero(tex.glo, state)
    return GpuTexture(name, "2D", size, fmt, tex, levels, nbytes)


def _zero(glo: int, state: GLState) -> None:
    """A new target starts as zeros (GL leaves new storage undefined; a feedback effect reads
    it before writing it)."""
    state.note("fbo")
    state.note("read_fbo")
    with state.unplanned():                  # a first frame's work: no frame plan replays it
        state.color_mask(0, 1, 1, 1, 1)
        state.enable(0x0C11, False)          # GL_SCISSOR_TEST: clears respect it
    fbo = gl.gen("Framebuffers")
    GL.glBindFramebuffer(gl.FRAMEBUFFER, fbo)
    GL.glFramebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, glo, 0)
    gl.draw_buffers(1)
    gl.clear_color(0, (0.0, 0.0, 0.0, 0.0))
    gl.delete("Framebuffers", fbo)


def make_depth_texture(ctx: moderngl.Context, name: str, size: tuple[int, int],
                       fmt: FormatInfo, state: GLState | None = None) -> GpuTexture:
    if state is not None:
        state.scratch()
        state.counters.textures_allocated += 1
    gl.clear_errors()   # the context is shared (conformance, numerics): not our error
    glo = gl.gen("Textures")
    # Bind on moderngl's scratch unit, never on a unit a sampler of the current draw uses.
    GL.glActiveTexture(gl.TEXTURE0 + ctx.default_texture_unit)
    GL.glBindTexture(gl.TEXTURE_2D, glo)
    if fmt.stencil:
        GL.glTexImage2D(gl.TEXTURE_2D, 0, gl.DEPTH24_STENCIL8, size[0], size[1], 0,
                        gl.DEPTH_STENCIL, gl.UNSIGNED_INT_24_8, None)
    elif fmt.name in ("D32F_LOCKABLE",):
        GL.glTexImage2D(gl.TEXTURE_2D, 0, gl.DEPTH_COMPONENT32F, size[0], size[1], 0,
                        gl.DEPTH_COMPONENT, gl.FLOAT, None)
    elif fmt.bytes_per_texel == 2:
        GL.glTexImage2D(gl.TEXTURE_2D, 0, gl.DEPTH_COMPONENT16, size[0], size[1], 0,
                        gl.DEPTH_COMPONENT, gl.UNSIGNED_SHORT, None)
    else:
        GL.glTexImage2D(gl.TEXTURE_2D, 0, gl.DEPTH_COMPONENT24, size[0], size[1], 0,
                        gl.DEPTH_COMPONENT, gl.FLOAT, None)
    for p in (gl.TEXTURE_MIN_FILTER, gl.TEXTURE_MAG_FILTER):
        GL.glTexParameteri(gl.TEXTURE_2D, p, gl.NEAREST)
    GL.glBindTexture(gl.TEXTURE_2D, 0)
    gl.check_error(f"creating depth target '{name}'")
    ext = ctx.external_texture(glo, size, 1, 0, "f4")
    return GpuTexture(name, "2D", size, fmt, ext, 1, size[0] * size[1] * fmt.bytes_per_texel,
                      depth_glo=glo)


@dataclass(slots=True)
class Targets:
    ctx: moderngl.Context
    output: tuple[int, int]
    warnings: Warnings
    color: dict[str, GpuTexture] = field(default_factory=dict)
    depth: dict[str, GpuTexture] = field(default_factory=dict)
    _default_depth: dict[tuple[int, int], GpuTexture] = field(default_factory=dict)
    # key -> (GL name, the attached textures): holding them keeps their ids unique; a
    # framebuffer with a released attachment (another Targets may own it) is rebuilt.
    _fbos: dict[tuple, tuple[int, tuple]] = field(default_factory=dict)
    aliases: dict[str, str] = field(default_factory=dict)     # name -> owner sharing storage
    state: GLState | None = None
    _sized: set[str] = field(default_factory=set)               # names with a fixed size
    _surfaces: dict[object, GpuTexture] = field(default_factory=dict)
    stencil: bool = True                 # False: no pass can read a stencil plane (docstring)
    generation: int = 0                  # bumped when a target or framebuffer is released
    sizes_kept: int = 2                  # output sizes whose targets are kept (docstring)
    # output size -> (its colour, depth and default-depth targets), least recent first.
    _aside: dict[tuple[int, int], tuple[dict, dict, dict]] = field(default_factory=dict)
    # bytes_used()'s sum, None once a target was made, released, put aside or taken back:
    # every frame's stats read it, and it changes only on the frames that allocate
    _bytes: int | None = None

    def depth_format(self, fmt: FormatInfo) -> FormatInfo:
        """The format a depth-stencil target of ``fmt`` is allocated with (module docstring)."""
        if fmt.stencil and not self.stencil:
            return FORMATS["D16" if fmt.bytes_per_texel == 2 else "D24X8"]
        return fmt

    @property
    def counters(self) -> Counters:
        return self.state.counters if self.state is not None else Counters()

    def resize(self, output: tuple[int, int]) -> None:
        """A new output size: put aside (or release) what depends on it, keep fixed-size
        targets, take back what was put aside for ``output`` (module docstring)."""
        if output == self.output:
            return
        old, self.output = self.output, output
        self._bytes = None
        keep_sizes = {t.size for n, t in [*self.color.items(), *self.depth.items()]
                      if n in self._sized}
        color = {n: t for n, t in self.color.items() if n not in self._sized}
        depth = {n: t for n, t in self.depth.items() if n not in self._sized}
        default = {s: t for s, t in self._default_depth.items() if s not in keep_sizes}
        self.color = {n: t for n, t in self.color.items() if n not in color}
        self.depth = {n: t for n, t in self.depth.items() if n not in depth}
        self._default_depth = {s: t for s, t in self._default_depth.items() if s not in default}
        if self.sizes_kept > 1 and (color or depth or default):
            self._aside.pop(old, None)
            self._aside[old] = (color, depth, default)
        else:
            self._release([*color.values(), *depth.values(), *default.values()])
        back = self._aside.pop(output, None)
        if back is not None:
            self.color.update(back[0])
            self.depth.update(back[1])
            self._default_depth.update(back[2])
        while len(self._aside) > max(0, self.sizes_kept - 1):
            c, d, dd = self._aside.pop(next(iter(self._aside)))
            self._release([*c.values(), *d.values(), *dd.values()])

    def aside_bytes(self) -> int:
        """Bytes of the targets put aside for other output sizes (aliases counted once)."""
        seen = {id(t): t for sets in self._aside.values() for part in sets
                for t in part.values()}
        return sum(t.nbytes for t in seen.values())

    def surface(self, key: object, size: tuple[int, int], fmt: FormatInfo) -> GpuTexture:
        t = self._surfaces.get(key)
        if t is not None and (t.size != size or t.fmt != fmt):
            del self._surfaces[key]
            self._release([t])
            t = None
        if t is None:
            t = (make_depth_texture(self.ctx, str(key), size, fmt, self.state) if fmt.depth
                 else make_color(self.ctx, str(key), size, fmt, state=self.state))
            self._bytes = None
            self._surfaces[key] = t
        return t

    def _release(self, textures: list[GpuTexture]) -> None:
        """Release textures and every framebuffer that has one attached (ids may be reused)."""
        self.generation += 1
        self._bytes = None
        gone = {id(t) for t in textures}
        for key in [k for k in self._fbos if gone & ({*k[0], k[1]} - {0})]:
            gl.delete("Framebuffers", self._fbos.pop(key)[0])
        for t in {id(t): t for t in textures}.values():
            if t.depth_glo:
                gl.delete("Textures", t.depth_glo)
                t.released = True
            else:
                t.release()

    limits: Limits = DEFAULT_LIMITS

    def reserve(self, name: str, nbytes: int, loc: object = None) -> None:
        """Refuse (E0605) a new target that would take all targets past ``target-memory``."""
        used = self.bytes_used() + self.aside_bytes()
        if used + nbytes > self.limits.target_memory:
            raise error("E0605", f"render target '{name}' ({nbytes} bytes) would take the render "
                                 f"targets of this render to {used + nbytes} bytes, more than "
                                 f"{self.limits.target_memory} "
                                 f"({limit_hint('target_memory', self.limits)})",
                        loc)  # type: ignore[arg-type]

    def color_target(self, tex: Texture) -> GpuTexture:
        owner = self.aliases.get(tex.name)
        if owner is not None and owner in self.color and tex.name not in self.color:
            self.color[tex.name] = self.color[owner]        # shared storage: no new bytes
        if tex.name not in self.color:
            fmt = lookup(tex.format, tex.location)
            if fmt.depth:
                raise error("E0606", f"texture '{tex.name}' has depth format {fmt.name}: it "
                                     f"cannot be a colour target", tex.location)
            if not fmt.render_target:
                raise error("E0606", f"format {fmt.name} of '{tex.name}' cannot be rendered to",
                            tex.location)
            w, h = target_size(tex, self.output, self.limits)
            levels = 1
            if tex.mip_levels is not None and tex.mip_levels != 1:
                full = mip_count(w, h)
                levels = full if tex.mip_levels == 0 else min(full, int(tex.mip_levels))
            nbytes = w * h * fmt.bytes_per_texel
            self.reserve(tex.name, nbytes * 4 // 3 if levels > 1 else nbytes, tex.location)
            self.color[tex.name] = make_color(self.ctx, tex.name, (w, h), fmt, levels, self.state)
            self._bytes = None
            if tex.dimensions:
                self._sized.add(tex.name)
        return self.color[tex.name]

    def depth_target(self, tex: Texture) -> GpuTexture:
        if tex.name not in self.depth:
            fmt = lookup(tex.format, tex.location, default=DEFAULT_DEPTH)
            if not fmt.depth:
                raise error("E0606", f"texture '{tex.name}' (format {fmt.name}) is not a depth "
                                     f"format; RenderDepthStencilTarget needs D24S8, D16, ...",
                            tex.location)
            size = target_size(tex, self.output, self.limits)
            self.reserve(tex.name, size[0] * size[1] * fmt.bytes_per_texel, tex.location)
            fmt = self.depth_format(fmt)
            self.depth[tex.name] = make_depth_texture(self.ctx, tex.name, size, fmt,
                                                      self.state)
            self._bytes = None
            if tex.dimensions:
                self._sized.add(tex.name)
        return self.depth[tex.name]

    def default_depth(self, size: tuple[int, int]) -> GpuTexture:
        if size not in self._default_depth:
            self._default_depth[size] = make_depth_texture(self.ctx, f"<depth {size[0]}x{size[1]}>",
                                                           size,
                                                           self.depth_format(lookup(DEFAULT_DEPTH)),
                                                           self.state)
            self._bytes = None
        return self._default_depth[size]

    def framebuffer(self, colors: tuple[GpuTexture | None, ...], depth: GpuTexture | None) -> int:
        # Every frame binds through here: no generator (id(None) names "no attachment").
        key = (tuple(map(id, colors)), id(depth))
        hit = self._fbos.get(key)
        if hit is not None and _any_released(hit[1]):
            self.generation += 1
            gl.delete("Framebuffers", hit[0])
            del self._fbos[key]
            hit = None
        if hit is not None:
            return hit[0]
        if self.state is not None:
            self.state.note("fbo")          # bound below (draw and read), outside the tracker
            self.state.note("read_fbo")
            self.counters.framebuffers_allocated += 1
        fbo = gl.gen("Framebuffers")
        GL.glBindFramebuffer(gl.FRAMEBUFFER, fbo)
        bufs = []
        for i, c in enumerate(colors):
            if c is not None:
                GL.glFramebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0 + i,
                                          gl.TEXTURE_2D, c.tex.glo, 0)
                bufs.append(i)
        if depth is not None:
            att = gl.DEPTH_STENCIL_ATTACHMENT if depth.fmt.stencil else gl.DEPTH_ATTACHMENT
            GL.glFramebufferTexture2D(gl.FRAMEBUFFER, att, gl.TEXTURE_2D, depth.depth_glo, 0)
        n = (max(bufs) + 1) if bufs else 0
        arr = (ctypes.c_uint * max(1, n))(*[(gl.COLOR_ATTACHMENT0 + i) if i in bufs else 0
                                             for i in range(max(1, n))])
        GL.glDrawBuffers(max(1, n) if bufs else 1, arr if bufs else (ctypes.c_uint * 1)(0))
        status = GL.glCheckFramebufferStatus(gl.FRAMEBUFFER)
        if status != gl.FRAMEBUFFER_COMPLETE:
            names = ", ".join(c.name for c in colors if c) or "no colour"
            raise error("E0605", f"framebuffer ({names}) is incomplete (GL status 0x{status:04x})")
        self._fbos[key] = (fbo, (*colors, depth))
        return fbo

    def bytes_used(self) -> int:
        """Bytes of the targets held for the current output size (colour, depth, default
        depth, surfaces), storage that aliases share counted once."""
        if self._bytes is None:
            held = {id(t): t for part in (self.color, self.depth, self._default_depth,
                                          self._surfaces) for t in part.values()}
            self._bytes = sum(t.nbytes for t in held.values())
        return self._bytes

    def release(self) -> None:
        self.generation += 1
        self._bytes = None
        for fbo, _ in self._fbos.values():
            gl.delete("Framebuffers", fbo)
        self._fbos.clear()
        aside = [t for sets in self._aside.values() for part in sets for t in part.values()]
        self._aside.clear()
        self._release([*self.color.values(), *self.depth.values(),
                       *self._default_depth.values(), *self._surfaces.values(), *aside])
        self.color.clear()
        self.depth.clear()
        self._default_depth.clear()
        self._surfaces.clear()


# ---- aliasing -----------------------------------------------------------------------------------

@dataclass(slots=True)
class _Use:
    first: int
    last: int
    first_is_write: bool


def _trace(block: list, technique, pass_reads, uses: dict[str, _Use], state: dict,
           pos: list[int], span: tuple[int, int] | None) -> None:
    """Walk a structured script in program order, recording each colour target's first and
    last access. Inside a loop every access counts at the loop's whole span (it repeats)."""
    from fxc.runtime.script import Loop

    def touch(name: str | None, write: bool) -> None:
        if not name:
            return
        a, b = span if span is not None else (pos[0], pos[0])
        u = uses.get(name)
        if u is None:
            uses[name] = _Use(a, b, write)
        else:
            u.first, u.last = min(u.first, a), max(u.last, b)

    for item in block:
        if isinstance(item, Loop):
            start = pos[0]
            inner = span if span is not None else (start, start + _count_positions(item.body, technique))
            _trace(item.body, technique, pass_reads, uses, state, pos, inner)
            continue
        pos[0] += 1
        cmd, value = item.command.lower(), item.value.strip()
        if cmd.startswith("rendercolortarget"):
            idx = item.index if cmd == "rendercolortarget" else int(cmd[-1])
            state[idx] = value or None
        elif cmd == "scriptexternal" or (cmd == "clear" and value.lower().startswith("color")):
            for n in list(state.values()):
                touch(n, True)
        elif cmd == "pass":
            try:
                p = technique.pass_(value)
            except KeyError:
                continue
            _run_pass(p, pass_reads, state, pos, touch)


def _count_positions(block: list, technique) -> int:
    from fxc.runtime.script import Loop
    n = 0
    for item in block:
        if isinstance(item, Loop):
            n += _count_positions(item.body, technique)
        else:
            n += 1
            if item.command.lower() == "pass":
                try:
                    p = technique.pass_(item.value.strip())
                    n += len(p.script or []) + 1
                except KeyError:
                    pass
    return n


def _run_pass(p, pass_reads, state, pos, touch) -> None:
    cmds = p.script
    reads = pass_reads(p)
    if cmds is None:
        pos[0] += 1
        for r in reads:
            touch(r, False)
        for n in list(state.values()):
            touch(n, True)
        return
    for c in cmds:
        pos[0] += 1
        cmd, value = c.command.lower(), c.value.strip()
        if cmd.startswith("rendercolortarget"):
            idx = c.index if cmd == "rendercolortarget" else int(cmd[-1])
            state[idx] = value or None
        elif cmd == "draw":
            for r in reads:
                touch(r, False)
            for n in list(state.values()):
                touch(n, True)
        elif cmd == "clear" and value.lower().startswith("color"):
            for n in list(state.values()):
                touch(n, True)


def plan_aliases(technique, pass_reads, key_of) -> dict[str, str]:
    """Colour targets of one technique run that may share storage: same ``key_of(name)``
    (size, format, levels) and disjoint lifetimes [first access, last access]. A target read
    before it is written (its old contents matter) is never shared. Returns name -> the name
    whose texture it uses (only for names that share)."""
    from fxc.runtime.script import structure
    uses: dict[str, _Use] = {}
    if technique.script is None:
        return {}
    _trace(structure(technique.script), technique, pass_reads, uses, {0: None}, [0], None)
    cands = sorted((u.first, u.last, n) for n, u in uses.items() if u.first_is_write and key_of(n))
    slots: list[tuple[object, int, str]] = []        # (key, last use, owner name)
    out: dict[str, str] = {}
    for first, last, name in cands:
        key = key_of(name)
        for i, (k, end, owner) in enumerate(slots):
            if k == key and end < first:
                out[name] = owner
                slots[i] = (k, last, owner)
                break
        else:
            slots.append((key, last, name))
    return out


def _any_released(textures: tuple[GpuTexture | None, ...]) -> bool:
    for t in textures:
        if t is not None and t.released:
            return True
    return False

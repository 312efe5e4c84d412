"""``fxc render``: headless rendering from the command line (``fxc demo`` is cli/demo.py).

Input:  argparse namespaces built by fxc/cli.py.
Output: image files (PNG 8-bit, EXR float; written atomically, top row first), a one-line
        summary per image on stdout, warnings/errors as diagnostics on stderr; exit status
        0 (ok), 1 (errors; ``demo``: any sample failed, the others are still rendered); with
        ``-MD``/``-MF``/``--depfile`` a Make/Ninja depfile after the images (their rule: every
        file the render read, fxc/reads.py), so a build re-renders when a texture, an include
        or the scene changes.
Invariants: an image is written atomically and top row first, or not at all; a texture file that
        cannot be found is an error unless the checker fallback is asked for (below).

``fxc render X.toml`` renders the scene (and each ``[[variants]]`` entry to
``<out stem>_<variant><ext>``); ``fxc render X.fx`` builds a default scene: object effects on a
sphere (``--mesh teapot|torus|plane|cube|quad|PATH.obj``) with the default camera and light, post effects (STANDARDSGLOBAL ScriptOrder=postprocess
or ScriptClass=scene) on ``--input`` or samples/textures/test_image.png (a generated gradient if
missing), with ``--size`` defaulting to the input's size.

A texture file that cannot be found is an E0604 error; with ``--missing-textures=checker`` (or
``FXC_TEXTURE_FALLBACK=1`` in the environment when the option is not given) a magenta/black
checker is used instead, with a W0601 warning. ``-I`` folders are searched for the includes of
every effect the render loads (the .fx itself and a scene's effects), exactly as ``fxc check``.
``--frames N`` renders N frames (``<out>_0000.png``...; Time advances 1/30 s a frame, ElapsedTime
is 1/30 after the first): every effect's render targets keep their contents from one frame to
the next (FX Composer's semantics), so feedback effects (trails, motion blur) see the previous
frame. ``FXC_ALIAS_TARGETS=1`` lets colour targets with disjoint lifetimes share storage (the
"targets KiB" figure shows the saving).
"""
from __future__ import annotations

import argparse
import os
import sys
from typing import Any

from fxc.cli.options import counted, limits_of, name_values, parse_defines
from fxc.runtime.errors import error  # one located FxcError, as the runtime raises


def _device(args: argparse.Namespace) -> bool | None:
    if getattr(args, "gpu", False) and getattr(args, "cpu", False):
        raise error("E0601", "--gpu and --cpu exclude each other")
    return True if getattr(args, "gpu", False) else False if getattr(args, "cpu", False) else None


def _size(text: str | None) -> tuple[int, int] | None:
    if not text:
        return None
    w, sep, h = text.lower().partition("x")
    try:
        size = (int(w), int(h if sep else w))
    except ValueError:
        size = (0, 0)
    if size[0] <= 0 or size[1] <= 0 or max(size) > 16384:
        raise error("E0605", f"--size {text!r}: expected WxH with 1..16384 per side")
    return size


def _pairs(items: list[str], what: str) -> dict[str, str]:
    """``what``'s NAME=VALUE items (``--set``, ``--texture``); E0614 for a malformed one."""
    return name_values(items, lambda it: error("E0614", f"{what} {it!r}: expected NAME=VALUE"))


def _mesh(args: argparse.Namespace, rt: Any, is_post: bool) -> str:
    """``--mesh``, checked before rendering: a built-in name, or an .obj file from the current
    folder (the default scene resolves names from the effect's folder)."""
    name = args.mesh or "sphere"
    if args.mesh and is_post:
        raise error("E0615", f"--mesh: {args.input} is a post-process effect (it draws "
                             "full-screen quads); --mesh is for object effects")
    if name.lower().endswith(".obj"):
        if not os.path.isfile(name):
            raise error("E0615", f"--mesh: cannot read mesh '{name}'")
        name = os.path.abspath(name)
    rt.mesh(name)                  # E0615 for an unknown name or an unreadable file
    return name


def _print_warnings(rt: Any, fmt: str, technique: str | None = None) -> None:
    # The effects' own warnings first (tolerated legacy constructs, scripts naming what is
    # missing): a render that goes on past them must still say so, as fxc check does.
    # Only warnings: the render succeeded, so an error here is a technique's that was not
    # run (asm passes, a Script's fallback), which W0605 names; printed as an error it made
    # a successful render look failed.
    from fxc.api import effect_diagnostics, technique_diagnostics
    from fxc.diagnostics import Diagnostics
    seen: set[int] = set()
    for fx in rt._scene_effects.values():
        diags = effect_diagnostics(fx.effect)
        said = diags
        if technique is not None and any(t.name == technique for t in fx.effect.techniques):
            # --technique: the warnings of what that technique reaches and the effect-wide
            # ones, not those of techniques that were not rendered (their asm passes, their
            # states, the functions only they call), as fxc compile -t
            said = technique_diagnostics(fx.effect, [technique])
        shown = [d for d in said.items if d.severity.value != "error"]
        if id(diags) not in seen and shown:
            seen.add(id(diags))
            print(Diagnostics(source_map=diags.source_map, items=shown,
                              files=diags.files).render(fmt), file=sys.stderr)
    if rt.warnings.diagnostics.items:
        print(rt.warnings.diagnostics.render(fmt), file=sys.stderr)


def _frame_format(out: str) -> str:
    """Float outputs get a float frame buffer unless the scene names a format."""
    ext = os.path.splitext(out)[1].lower()
    return "A32B32G32R32F" if ext in (".exr", ".hdr", ".tif", ".tiff", ".pfm") else "A8R8G8B8"


def _variant_path(out: str, variant: str) -> str:
    stem, ext = os.path.splitext(out)
    return f"{stem}_{variant}{ext or '.png'}"


def run(args: argparse.Namespace) -> int:
    """Render, then write the depfile (when asked): every image written is a target, every
    file the render read (the scene, its effects and their includes, textures, meshes, the
    input image; fxc/reads.py) a dependency."""
    from fxc import reads
    from fxc.build.writer import Destination
    from fxc.cli.compile import depfile_path
    depfile = depfile_path(args, Destination(file=args.output))    # -MD: out/a.png -> out/a.d
    written: list[str] = []
    with reads.recorded() as rec:
        status = _render(args, written)
    if depfile is not None and written:
        from fxc.build.depfile import write_depfile
        deps = [p for p in rec.files if p not in written]   # -o over --input: no cycle
        write_depfile(depfile, [(written, deps)], rec.files)
    return status


def _render(args: argparse.Namespace, written: list[str]) -> int:
    """The render itself; each image's path goes into ``written`` once it is written."""
    from fxc.runtime.render import RenderStats, Runtime
    from fxc.runtime.scene import default_scene, load_scene
    from fxc.runtime.textures import check_output_path, read_image, write_image

    fmt = getattr(args, "diagnostics_format", "caret")
    given = _pairs(args.texture, "--texture")
    textures = {k: os.path.abspath(v) for k, v in given.items()}
    for k, v in given.items():
        if not os.path.isfile(textures[k]):
            # the user's own file: said as typed, not at the effect's ResourceName
            raise error("E0604", f"--texture {k}={v}: no such file")
    missing = getattr(args, "missing_textures", None)
    rt = Runtime(gpu=_device(args),
                 texture_fallback=None if missing is None else missing == "checker",
                 limits=limits_of(args),
                 # ResourceName files are looked up in the -I folders too (README, "Untrusted
                 # effects": the -I folders are the runtime's search paths)
                 search_paths=[os.path.abspath(d) for d in args.include_dirs])
    size = _size(args.size)
    overrides: dict[str, Any] = dict(_pairs(args.set, "--set"))
    defines = parse_defines(args.defines)
    path = args.input
    inp = None
    if args.input_image:
        if not os.path.exists(args.input_image):
            raise error("E0604", f"--input image '{args.input_image}' not found")
        inp = read_image(args.input_image).faces[0][0]
    is_scene = path.lower().endswith(".toml")
    if is_scene:
        if args.mesh:
            raise error("E0615", f"--mesh: {path} is a scene, which names each object's mesh "
                                 "([[objects]] mesh = ...); --mesh is for an effect file")
        scene = load_scene(path)
    else:
        from fxc.cli.info import not_an_effect
        why = not_an_effect(path)
        if why:
            raise error("E0001", why)
        fx = rt.load(path, defines=defines, include_dirs=args.include_dirs)
        scene = default_scene(path, fx.is_post, args.input_image, _mesh(args, rt, fx.is_post))
        if defines:
            for obj in scene.objects:
                obj.defines = dict(defines)
            for post in scene.post:
                post.defines = dict(defines)
    # Relative -I folders are the command line's (the current directory), not the scene's;
    # kept as typed, so the depfile names an include once, as compile's does (they were made
    # absolute, and the effect loaded above named it relative: twice).
    scene.include_dirs = list(args.include_dirs)
    if inp is not None and not scene.post and not scene.input_image:
        # An object effect draws its meshes: the image would be dropped without a word.
        raise error("E0604", f"--input: {path} has no post-process effect to read an input image "
                             f"(STANDARDSGLOBAL ScriptOrder=\"postprocess\" or a [[post]] chain)")
    if inp is not None and scene.post and size is None and not is_scene:
        scene.size_from_input = True
    if args.frames < 1:
        raise error("E0605", f"--frames {args.frames}: expected 1 or more")
    frames = args.frames
    jobs: list[tuple[str | None, str]] = [(None, args.output)]
    jobs += [(v.name, _variant_path(args.output, v.name)) for v in scene.variants]
    for _, out in jobs:   # before rendering: a bad output path must not cost a render
        check_output_path(out)
    for variant, out in jobs:
        for i in range(frames):
            stats = RenderStats()
            t_s = float(args.time) + i / 30.0
            img = rt.render_scene(scene, size=size, variant=variant, time_s=t_s,
                                  overrides=overrides, input=inp, technique=args.technique,
                                  textures=textures, stats=stats, format=_frame_format(out))
            target = out if frames == 1 else _variant_path(out, f"{i:04d}")
            write_image(target, img)
            written.append(target)
            gpu = f", GPU {stats.gpu_ms:.2f} ms" if stats.gpu_ms is not None else ""
            print(f"wrote {target} ({img.shape[1]}x{img.shape[0]}, technique {stats.technique}, "
                  f"{counted(stats.passes, 'pass')}, {counted(stats.draws, 'draw')}, targets "
                  f"{stats.target_bytes / 1024:.0f} KiB, wall {stats.wall_ms:.1f} ms{gpu}; "
                  f"{rt.gl.renderer})")
    _print_warnings(rt, fmt, args.technique)
    return 0

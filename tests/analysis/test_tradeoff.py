"""``fxc tradeoff`` (fxc/analysis/variants.py, fxc/analysis/tradeoff.py, fxc/cli/tradeoff.py):
variant expansion of each kind of name, the Pareto front, GPU time from timer queries only, the
monotonic sanity of the blur trade-off and the plot's data."""
from __future__ import annotations

import json
import pathlib
import statistics
import subprocess
import sys

import numpy as np
import pytest

import fxc
import fxc.runtime.render
from fxc import cli
from fxc.analysis import tradeoff as T
from fxc.analysis import variants as V
from fxc.diagnostics import FxcError

import needs

SAMPLES = pathlib.Path(__file__).parents[2] / "samples"
BLOOM = SAMPLES / "bloom.fx"
BLUR = SAMPLES / "blur.fx"


@pytest.fixture(scope="module")
def bloom() -> fxc.Effect:
    return fxc.load(str(BLOOM))


def _code(e: pytest.ExceptionInfo[FxcError]) -> str:
    return e.value.diagnostics.items[0].code


# --- variant expansion ------------------------------------------------------------------------

def test_each_kind_of_name_resolves_and_expands(bloom):
    axes = [V.parse_vary("BloomIntensity=0.5,1.5", bloom),          # a parameter (uniform)
            V.parse_vary("BLOOM_TAPS=3,7", bloom),                   # a macro the source tests
            V.parse_vary("BloomMap1.ViewportRatio=0.5,0.25:0.125", bloom),
            V.parse_vary("BloomMap2.Format=A8R8G8B8|A16B16G16R16F", bloom),
            V.parse_vary("precision=float|half", bloom)]
    assert [a.kind for a in axes] == ["param", "macro", "target", "target", "precision"]
    assert axes[2].target == "BloomMap1" and axes[2].field == "ViewportRatio"
    vs = V.expand(axes)
    assert len(vs) == 2 ** 5
    # The last axis varies fastest; every combination appears once.
    assert [v.settings[-1][1] for v in vs[:2]] == ["float", "half"]
    assert len({v.label for v in vs}) == 32
    v = vs[-1]
    assert v.label == ("BloomIntensity=1.5 BLOOM_TAPS=7 BloomMap1.ViewportRatio=0.25:0.125 "
                       "BloomMap2.Format=A16B16G16R16F precision=half")
    assert v.params == {"BloomIntensity": "1.5"} and v.defines == {"BLOOM_TAPS": "7"}
    assert v.targets == {"BloomMap1": {"ViewportRatio": (0.25, 0.125)},
                         "BloomMap2": {"Format": "A16B16G16R16F"}}
    assert v.precision == "half"
    # The target edits land on the Effect the runtime and the reference read.
    eff = fxc.load(str(BLOOM))
    v.apply_targets(eff)
    assert eff.texture("BloomMap1").viewport_ratio == (0.25, 0.125)
    assert eff.texture("BloomMap2").format == "A16B16G16R16F"
    assert eff.texture("ScnMap").viewport_ratio == (1.0, 1.0)      # untouched


def test_the_most_accurate_value_of_each_kind(bloom):
    def best(text: str) -> str:
        return V.parse_vary(text, bloom).best_value
    assert best("BloomMap1.ViewportRatio=0.125,0.5,0.25") == "0.5"
    assert best("BloomMap1.Format=A16B16G16R16F,A32B32G32R32F,A8R8G8B8") == "A32B32G32R32F"
    assert best("precision=half|float") == "float"
    assert best("BLOOM_TAPS=7,3,5") == "7"
    assert best("BloomIntensity=2,1") == "2"
    axes = [V.parse_vary("BLOOM_TAPS=3,5,7", bloom), V.parse_vary("BloomIntensity=1,2", bloom)]
    vs = V.expand(axes)
    assert vs[V.best_index(axes, vs)].label == "BLOOM_TAPS=7 BloomIntensity=2"
    assert vs[V.best_index(axes, vs, {"BloomIntensity": "1"})].label == \
        "BLOOM_TAPS=7 BloomIntensity=1"


@pytest.mark.parametrize("text, words", [
    ("NoSuchName=1,2", "not a parameter"),
    ("precision=float|double", "unknown value 'double'"),
    ("BloomMap1.Width=1,2", "ViewportRatio or Format"),
    ("Bloom1Samp.ViewportRatio=0.5", "not a render target"),
    ("BloomMap1.ViewportRatio=0,0.5", "not a ratio"),
    ("BloomMap1.Format=A8R8G8B8,D24S8", "not a colour render-target format"),
    ("BloomMap1.Format=NOPE", "unknown format"),
    ("BloomIntensity=1,abc", "cannot parse"),
    ("BloomIntensity=1,,2", "empty value"),
    ("BloomIntensity=1,1", "listed twice"),
    ("BloomIntensity", "expected NAME=v1,v2"),
])
def test_bad_vary_is_a_coded_error(bloom, text, words):
    with pytest.raises(FxcError) as e:
        V.parse_vary(text, bloom)
    assert _code(e) == "E0575" and words in str(e.value)


def test_bad_best_is_a_coded_error(bloom):
    axes = [V.parse_vary("BLOOM_TAPS=3,5", bloom)]
    with pytest.raises(FxcError) as e:
        V.best_index(axes, V.expand(axes), {"BLOOM_TAPS": "7"})
    assert _code(e) == "E0575" and "not one of its values" in str(e.value)
    with pytest.raises(FxcError) as e:
        V.best_index(axes, V.expand(axes), {"Other": "1"})
    assert "not one of the varied names" in str(e.value)


# --- Pareto front ---------------------------------------------------------------------------

def test_pareto_front_on_a_hand_made_set():
    pts = [(1.0, 0.50),    # 0 fastest: on the front
           (2.0, 0.50),    # 1 slower, not better: dominated by 0
           (2.0, 0.20),    # 2 front
           (3.0, 0.30),    # 3 dominated by 2
           (4.0, 0.00),    # 4 front (exact)
           (4.0, 0.00),    # 5 a tie with 4: neither dominates the other
           (0.5, 0.90),    # 6 front: fastest of all
           (5.0, 0.10)]    # 7 dominated by 4
    assert V.pareto_front(pts) == [0, 2, 4, 5, 6]
    assert V.pareto_front([]) == []
    assert V.pareto_front([(1.0, 1.0)]) == [0]


# --- GPU runs ------------------------------------------------------------------------------

class CountingQuery:
    """Wraps the runtime's GL_TIME_ELAPSED query: counts every read of ``elapsed`` and answers
    with scripted nanoseconds, so a time in the report can only have come from a query."""

    def __init__(self, real, script):
        self.real, self.script, self.reads = real, script, []

    def __enter__(self):
        self.real.__enter__()
        return self

    def __exit__(self, *exc):
        return self.real.__exit__(*exc)

    @property
    def elapsed(self) -> int:
        self.real.elapsed             # the real query is still waited for and read
        ns = self.script[len(self.reads) % len(self.script)]
        self.reads.append(ns)
        return ns


def test_times_are_medians_of_gpu_timer_queries(monkeypatch):
    needs.gl_context()
    from fxc.runtime.render import Runtime
    script = [3_000_000, 1_000_000, 9_000_000, 2_000_000]      # ns: 3, 1, 9, 2 ms
    counters: list[CountingQuery] = []
    real_timer = Runtime.timer_query

    def timer_query(self):
        if not hasattr(self, "_counting"):
            q = real_timer(self)
            assert q is not None, "llvmpipe and GPUs have GL_TIME_ELAPSED"
            self._counting = CountingQuery(q, script)
            counters.append(self._counting)
        return self._counting
    monkeypatch.setattr(Runtime, "timer_query", timer_query)
    rep = T.tradeoff(str(BLUR), ["Passes=1,2"], technique="Repeat", reps=3, size=(32, 32),
                     gpu=None)
    # One fresh runtime per variant; each renders once untimed-for-the-report (the first
    # read) and then 3 timed renders, one technique run (one query) each.
    assert len(counters) == 2
    assert [len(c.reads) for c in counters] == [4, 4]
    for r in rep.rows:
        assert r.samples_ms == [1.0, 9.0, 2.0]       # reads 2..4 of the script
        assert r.time_ms == statistics.median([1.0, 9.0, 2.0]) == 2.0
        assert r.queries == 3


def _blur_errors(size=(48, 48)) -> list[float]:
    rep = T.tradeoff(str(BLUR), ["Passes=1,2,3,4,5,6,7,8"], technique="Repeat", reps=1,
                     size=size)
    by = {int(r.settings["Passes"]): r for r in rep.rows}
    assert rep.best == "Passes=8" and by[8].best
    return [by[k].rms for k in range(1, 9)]


def test_more_blur_rounds_never_increase_the_error_against_the_widest_blur():
    needs.gl_context()
    errs = _blur_errors()
    # Each round moves the image towards the 8-round blur: the RMS error may only shrink
    # (1e-6: float32 summation order of the error itself).
    assert all(b <= a + 1e-6 for a, b in zip(errs, errs[1:])), errs
    assert errs[0] > 2 * errs[6] > 0


def test_more_bloom_taps_never_increase_the_error_against_the_widest_kernel():
    needs.gl_context()
    rep = T.tradeoff(str(BLOOM), ["BLOOM_TAPS=3,5,7"], technique="Bloom", reps=1, size=(64, 64),
                     defines={"BLOOM_SCALE": "0.5"})
    by = {int(r.settings["BLOOM_TAPS"]): r for r in rep.rows}
    assert rep.best == "BLOOM_TAPS=7"
    assert by[3].rms >= by[5].rms >= by[7].rms
    assert by[3].max_abs >= by[5].max_abs >= by[7].max_abs
    assert by[3].rms > 0


def test_target_ratio_variants_allocate_what_they_ask(monkeypatch):
    """A ViewportRatio variant reaches the runtime's targets (the edit is applied before any
    target is allocated), and a Format variant changes the stored precision."""
    needs.gl_context()
    sizes: dict[str, set] = {}
    real_targets = fxc.runtime.render.LoadedEffect.targets

    def targets(self, size):
        t = real_targets(self, size)
        tex = self.effect.texture("BloomMap1")
        sizes.setdefault(str(tex.viewport_ratio), set()).add(tex.format)
        return t
    monkeypatch.setattr(fxc.runtime.render.LoadedEffect, "targets", targets)
    rep = T.tradeoff(str(BLOOM), ["BloomMap1.ViewportRatio=0.25,0.5",
                                  "BloomMap1.Format=A8R8G8B8,A16B16G16R16F"],
                     technique="Bloom", reps=1, size=(32, 32))
    assert set(sizes) == {"(0.25, 0.25)", "(0.5, 0.5)"}
    assert sizes["(0.5, 0.5)"] == {"A8R8G8B8", "A16B16G16R16F"}
    assert len(rep.rows) == 4 and sum(r.best for r in rep.rows) == 1
    assert rep.best == "BloomMap1.ViewportRatio=0.5 BloomMap1.Format=A16B16G16R16F"


def test_compare_images_against_numpy():
    ref = np.zeros((2, 3, 4))
    img = ref.copy()
    img[1, 2, 0] = 0.5
    img[0, 0, 3] = -0.1
    mx, rms, psnr, worst = T.compare_images(img, ref)
    assert mx == 0.5 and worst == {"pixel": [2, 1], "channel": "r", "gpu": 0.5, "reference": 0.0}
    want = np.sqrt((0.25 + 0.01) / 24)
    assert abs(rms - want) < 1e-12 and abs(psnr - 20 * np.log10(1 / want)) < 1e-9


# --- table, JSON, plot ------------------------------------------------------------------------

def _report() -> T.TradeoffReport:
    rows = [T.Row(f"N={n}", {"N": str(n)}, t, [t], 1, e * 2, e, 20.0, {}, best=n == 8)
            for n, t, e in [(1, 1.0, 0.4), (2, 2.0, 0.1), (4, 3.0, 0.2), (8, 5.0, 0.0)]]
    for i in V.pareto_front([(r.time_ms, r.rms) for r in rows]):
        rows[i].pareto = True
    return T.TradeoffReport("x.fx", "Main", (8, 8), "test device (x)", 1, "rms", "float64",
                            "N=8", [], rows)


def test_plot_has_one_labelled_point_per_variant(tmp_path):
    from fxc.cli import tradeoff as cli_tradeoff
    rep = _report()
    assert cli_tradeoff.plot_points(rep) == [("N=1", 1.0, 0.4, True), ("N=2", 2.0, 0.1, True),
                                             ("N=4", 3.0, 0.2, False), ("N=8", 5.0, 0.0, True)]
    fig = cli_tradeoff.build_figure(rep)
    ax = fig.axes[0]
    offsets = ax.collections[0].get_offsets()
    assert [tuple(map(float, p)) for p in offsets] == [(1.0, 0.4), (2.0, 0.1), (3.0, 0.2),
                                                        (5.0, 0.0)]
    labels = {t.get_text(): tuple(map(float, t.xy)) for t in ax.texts}
    assert labels == {"N=1": (1.0, 0.4), "N=2": (2.0, 0.1), "N=4": (3.0, 0.2),
                      "N=8": (5.0, 0.0)}
    # The front's line joins exactly the front's points, in time order.
    (line,) = ax.get_lines()
    assert list(line.get_xdata()) == [1.0, 2.0, 5.0]
    out = tmp_path / "plot.png"
    cli_tradeoff.write_plot(rep, str(out))
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    from fxc.runtime.textures import read_image
    img = read_image(str(out)).faces[0][0]
    assert img.shape[1] == 770 and img.shape[0] == 528          # 7 x 4.8 inches at 110 dpi


def test_cli_json_and_plot(tmp_path, capsys):
    needs.gl_context()
    plot = tmp_path / "t.png"
    rc = cli.main(["tradeoff", str(BLUR), "-t", "Repeat", "--vary", "Passes=1,3", "--reps", "2",
                   "--size", "16x16", "--json", "--plot", str(plot)])
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    assert data["technique"] == "Repeat" and data["best"] == "Passes=3"
    assert [v["label"] for v in data["variants"]] == ["Passes=1", "Passes=3"] or \
        sorted(v["time_ms"] for v in data["variants"]) == [v["time_ms"] for v in data["variants"]]
    assert all(len(v["samples_ms"]) == 2 for v in data["variants"])
    assert plot.read_bytes()[:4] == b"\x89PNG"


def test_cli_table_and_errors(capsys):
    needs.gl_context()
    rc = cli.main(["tradeoff", str(BLUR), "-t", "Repeat", "--vary", "Passes=1,2", "--reps", "1",
                   "--size", "16x16"])
    out = capsys.readouterr().out
    assert rc == 0 and "Passes=2 (reference)" in out and "Pareto front" in out
    rc = cli.main(["tradeoff", str(BLUR), "--vary", "Nope=1,2"])
    err = capsys.readouterr().err
    assert rc == 1 and "E0575" in err and "Nope" in err
    rc = cli.main(["tradeoff", str(BLUR), "-t", "Missing", "--vary", "Passes=1,2"])
    err = capsys.readouterr().err
    assert rc == 1 and "E0576" in err and "no technique 'Missing'" in err


def test_the_compile_path_does_not_load_matplotlib(tmp_path):
    # Importing the command's module is allowed to stay cheap too: matplotlib loads only when
    # a plot is drawn.
    code = ("import sys, fxc.cli; from fxc.cli import tradeoff; "
            "rc = fxc.cli.main(['compile', %r, '--all', '-o', %r, '-q', '--no-cache']); "
            "print('RESULT', 'matplotlib' in sys.modules, rc)" % (str(BLUR), str(tmp_path)))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out[out.index("RESULT") + 1:] == ["False", "0"]


def test_half_precision_links_mediump_glsl_es(monkeypatch):
    """precision=half: every pass of the half variant links as GLSL ES 3.00 whose default float
    precision is mediump in both stages; its float twin links the same code with highp."""
    needs.gl_context()
    import moderngl
    linked: list[tuple[str, str]] = []
    real_program = moderngl.Context.program

    def program(self, *a, **kw):
        linked.append((kw["vertex_shader"], kw["fragment_shader"]))
        return real_program(self, *a, **kw)
    monkeypatch.setattr(moderngl.Context, "program", program)
    rep = T.tradeoff(str(BLUR), ["precision=float|half"], technique="Main", reps=1,
                     size=(16, 16))
    assert rep.best == "precision=float"
    assert {r.label for r in rep.rows} == {"precision=float", "precision=half"}
    # The effect's passes (the runtime's own blit program of the input image aside).
    shaders = [s for vs, fs in linked if "o_COLOR0" in fs for s in (vs, fs)]
    assert shaders and all(s.startswith("#version 300 es\n") for s in shaders)
    mediump = [s for s in shaders if "\nprecision mediump float;\n" in s]
    highp = [s for s in shaders if "\nprecision highp float;\n" in s]
    # Main has 3 passes: 3 programs per variant, 2 stages each.
    assert len(mediump) == len(highp) == 6
    assert any("precision" in n and "GLSL ES" in n for n in rep.notes)


def test_demo_writes_the_tradeoff_plots(tmp_path, monkeypatch, capsys):
    """``fxc demo`` runs each trade-off of TRADEOFFS whose file is in the samples folder (here
    a small one) in its own process and writes its plot and JSON."""
    needs.gl_context()
    import shutil
    from fxc.cli import demo
    samples = tmp_path / "samples"
    shutil.copytree(SAMPLES / "include", samples / "include")
    (samples / "textures").mkdir()
    shutil.copy(SAMPLES / "textures" / "test_image.png", samples / "textures")
    shutil.copy(BLUR, samples / "blur.fx")
    (samples / "blur.toml").write_text('[output]\nsize = [16, 16]\n[input]\nimage = '
                                       '"textures/test_image.png"\n[[post]]\neffect = "blur.fx"\n')
    monkeypatch.setattr(demo, "TRADEOFFS", [
        ("blur", "blur.fx", "Repeat", ["Passes=1,2"], "16x16"),
        ("absent", "nothere.fx", "Main", ["X=1,2"], None)])      # not in the folder: not run
    out = tmp_path / "out"
    rc = cli.main(["demo", str(samples), "-o", str(out), "--tradeoff-reps", "2"])
    text = capsys.readouterr().out
    assert rc == 0, text
    data = json.loads((out / "tradeoff_blur.json").read_text())
    assert [v["label"] for v in sorted(data["variants"], key=lambda v: v["label"])] == \
        ["Passes=1", "Passes=2"]
    assert data["best"] == "Passes=2" and data["size"] == [16, 16]
    assert all(len(v["samples_ms"]) == 2 for v in data["variants"])
    assert (out / "tradeoff_blur.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (out / "tradeoff_absent.png").exists()
    assert "tradeoff_blur" in text and "tradeoff_absent" not in text


def test_plot_marks_the_reference_side_error_of_a_precision_trade_off():
    """With precision varied, each variant's own reference (float64 or fp16) error is a hollow
    marker at its time; without it the plot has only the GPU points."""
    from fxc.cli import tradeoff as cli_tradeoff
    rep = _report()
    assert cli_tradeoff.ref_points(rep) == []
    assert len(cli_tradeoff.build_figure(rep).axes[0].collections) == 1
    rep.rows[0].ref_max_abs, rep.rows[0].ref_rms = 0.3, 0.05     # the "half" row
    rep.rows[3].ref_max_abs, rep.rows[3].ref_rms = 0.0, 0.0      # the best (float) row
    assert cli_tradeoff.ref_points(rep) == [("N=1", 1.0, 0.05), ("N=8", 5.0, 0.0)]
    ax = cli_tradeoff.build_figure(rep).axes[0]
    hollow = ax.collections[1].get_offsets()
    assert [tuple(map(float, p)) for p in hollow] == [(1.0, 0.05), (5.0, 0.0)]
    rep.metric = "max"
    assert cli_tradeoff.ref_points(rep)[0] == ("N=1", 1.0, 0.3)


def test_an_object_scene_is_compared_with_its_float64_reference(tmp_path):
    """pom.toml (one object: the parallax plane; tex2Dgrad with ddx/ddy of its uv) is compared
    with the float64 reference of its most accurate variant like a post effect, not with its
    own GPU image; more search steps never increase the error. The best variant's own error
    is float32 arithmetic only: a step of the search taken one sample earlier or later in a
    few pixels (max abs up to ~0.5 there), RMS under 0.01 (0.002 measured at 256x256)."""
    needs.gl_context()
    rep = T.tradeoff(str(SAMPLES / "pom.toml"), ["NumSteps=4,16,48"], technique="POM", reps=1,
                     size=(96, 96))
    assert rep.reference == "float64" and rep.best == "NumSteps=48"
    assert not any("no float64 reference" in n for n in rep.notes)
    by = {int(r.settings["NumSteps"]): r for r in rep.rows}
    assert by[4].rms > by[16].rms > by[48].rms
    assert 0 < by[48].rms < 0.01
    # A scene of two effects is still compared with the best variant's GPU image (the
    # reference runs one technique at a time), and says so.
    two = tmp_path / "two.toml"
    fx = (SAMPLES / "pom.fx").as_posix()
    tex = {k: (SAMPLES / "textures" / f"bricks_{k}.png").as_posix()
           for k in ("diffuse", "normal", "height")}
    obj = (f'[[objects]]\nmesh = "plane"\neffect = "{fx}"\n[objects.textures]\n'
           f'colorTexture = "{tex["diffuse"]}"\nnormalTexture = "{tex["normal"]}"\n'
           f'heightTexture = "{tex["height"]}"\n')
    two.write_text('[output]\nsize = [32, 32]\n' + obj + obj.replace('"plane"', '"sphere"'))
    rep2 = T.tradeoff(str(two), ["NumSteps=4,8"], technique="POM", reps=1)
    assert rep2.reference == "gpu"
    assert any("several effects" in n for n in rep2.notes)
    assert [r.max_abs for r in rep2.rows if r.best] == [0.0]

"""GL's sampling rules in the float64 reference (fxc/analysis/texsample.py), each against a
value computed by hand from the OpenGL 3.3 definitions (section 3.8.8, 3.8.9)."""
from __future__ import annotations

import numpy as np
import pytest

from fxc.analysis.texsample import TexImage, mip_chain, sample
from fxc.runtime.states import sampler_states


def _row(values: list[float]) -> TexImage:
    img = np.zeros((1, len(values), 4))
    img[0, :, 0] = values
    img[..., 3] = 1.0
    return TexImage([img])


@pytest.mark.parametrize("mode,want", [
    # u = 0: texel space -0.5, so half of texel -1 and half of texel 0 (values 0..3).
    ("WRAP", 1.5),          # texel -1 is texel 3
    ("CLAMP", 0.0),         # texel -1 is texel 0
    ("MIRROR", 0.0),        # texel -1 mirrors to texel 0
    ("BORDER", 0.5),        # texel -1 is the border colour, red 1.0
])
def test_linear_addressing_at_the_left_edge(mode, want):
    st = sampler_states({"MinFilter": "LINEAR", "MagFilter": "LINEAR", "AddressU": mode,
                         "AddressV": "CLAMP", "BorderColor": 0xFFFF0000})
    got = sample(_row([0.0, 1.0, 2.0, 3.0]), st, np.array([[0.0, 0.5]]))
    assert got[0, 0] == pytest.approx(want, abs=1e-15)


def test_point_sampling_takes_floor_of_u_times_width():
    st = sampler_states({"AddressU": "CLAMP", "AddressV": "CLAMP"})     # D3D9 default: POINT
    got = sample(_row([0.0, 1.0, 2.0, 3.0]), st, np.array([[0.99, 0.5], [0.25, 0.5],
                                                           [0.2499, 0.5]]))
    assert list(got[:, 0]) == [3.0, 1.0, 0.0]


def test_mip_levels_box_filter_and_point_mip_selection():
    base = np.arange(16, dtype=np.float64).reshape(4, 4)
    img = np.repeat(base[..., None], 4, axis=2)
    chain = mip_chain(img, 3)
    assert chain[1][..., 0].tolist() == [[2.5, 4.5], [10.5, 12.5]]      # 2x2 means
    assert chain[2][0, 0, 0] == pytest.approx(7.5)
    st = sampler_states({"MinFilter": "POINT", "MagFilter": "POINT", "MipFilter": "POINT",
                         "AddressU": "CLAMP", "AddressV": "CLAMP"})
    tex = TexImage(chain)
    uv = np.array([[0.1, 0.1], [0.1, 0.1], [0.1, 0.1]])
    # lod 1.4 -> level ceil(1.9) - 1 = 1; lod 1.6 -> level 2; lod 0 -> magnification, level 0.
    got = sample(tex, st, uv, np.array([1.4, 1.6, 0.0]))
    assert got[:, 0].tolist() == [2.5, 7.5, 0.0]
    lin = sampler_states({"MinFilter": "POINT", "MagFilter": "POINT", "MipFilter": "LINEAR",
                          "AddressU": "CLAMP", "AddressV": "CLAMP"})
    assert sample(tex, lin, uv[:1], np.array([1.25]))[0, 0] == pytest.approx(0.75 * 2.5 + 0.25 * 7.5)


def test_format_swizzle_reads_missing_channels_as_one():
    img = np.full((1, 1, 4), 0.25)
    got = sample(TexImage([img], "R111"), sampler_states({}), np.array([[0.5, 0.5]]))
    assert got[0].tolist() == [0.25, 1.0, 1.0, 1.0]

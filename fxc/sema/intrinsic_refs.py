"""The numpy references of the HLSL intrinsics: what each intrinsic means
(``fxc.sema.intrinsics``' reference column, ``N.``).

Input:  numpy values of the arguments already converted to ``sig.params`` (see ``Ref``).
Output: the result value, or ``(result, [value of each out argument])``.
Invariant: a reference computes at the precision of its arguments: float64 in the interpreter
(fxc.analysis), float32 when the constant evaluator folds (fxc.sema.consteval); numpy is
imported on first use (fxc/lazy.py), so building the table does not import it.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable

from fxc.lazy import lazy
from fxc.sema.intrinsic_sigs import Sig
from fxc.sema.types import Numeric

if TYPE_CHECKING:
    import numpy as np
else:
    np = lazy("numpy")  # imported on first use (fxc/lazy.py)

# The reference: numpy values of the arguments already converted to ``sig.params`` (one row per
# lane: (N,) + the component shape, (N, k) for scalars and vectors, (N, rows, cols) for
# matrices; ``None`` for out arguments), the signature and the shader profile -> the result,
# or ``(result, [value of each out argument])`` for intrinsics with out arguments.
Ref = Callable[[list[Any], Sig, str], Any]


def lane_sum(a: np.ndarray) -> np.ndarray:
    return a.sum(axis=1, keepdims=True)


def d3d_pow(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    # D3D: pow(x, y) = exp(log(x) * y): NaN for x < 0 and for pow(0, 0), as GPUs compute it.
    return np.exp2(y * np.log2(x))


def saturate(x: np.ndarray) -> np.ndarray:
    return np.where(np.isnan(x), 0, np.clip(x, 0, 1)).astype(x.dtype)


def lit(nl: np.ndarray, nh: np.ndarray, m: np.ndarray) -> np.ndarray:
    one = np.ones_like(nl)
    spec = np.where((nl < 0) | (nh < 0), 0, d3d_pow(nh, m))
    return np.concatenate([one, np.maximum(nl, 0), spec, one], axis=1)


def refract(i: np.ndarray, n: np.ndarray, eta: np.ndarray) -> np.ndarray:
    d = lane_sum(n * i)
    k = 1 - eta * eta * (1 - d * d)
    r = eta * i - (eta * d + np.sqrt(np.maximum(k, 0))) * n
    return np.where(k < 0, 0, r).astype(i.dtype)


def faceforward(n: np.ndarray, i: np.ndarray, ng: np.ndarray) -> np.ndarray:
    # D3D (and GLSL): n when dot(i, ng) < 0, else -n; dot == 0 gives -n (the HLSL page's
    # "-n * sign(dot(i, ng))" would give 0 there, which no driver returns).
    return np.where(lane_sum(i * ng) < 0, n, -n)


def mul(a: np.ndarray, b: np.ndarray, pa: Numeric, pb: Numeric) -> np.ndarray:
    if pa.is_scalar or pb.is_scalar:
        if pa.is_matrix or pb.is_matrix:
            s, m = (a, b) if pa.is_scalar else (b, a)
            return m * np.asarray(s).reshape(-1, 1, 1)
        return a * b
    if pa.is_vector and pb.is_vector:
        return lane_sum(a * b)
    if pa.is_vector and pb.is_matrix:      # row vector times matrix
        return np.einsum("ni,nic->nc", a, b)
    if pa.is_matrix and pb.is_vector:      # matrix times column vector
        return np.einsum("nri,ni->nr", a, b)
    return np.matmul(a, b)


def bits(x: np.ndarray, src: str, dst: str) -> np.ndarray:
    """asfloat/asint/asuint: reinterpret the 32 bits (int results as int64 lanes)."""
    if src == dst:
        return x
    if src == "float":
        raw = x.astype(np.float32).view(np.int32 if dst == "int" else np.uint32)
        return raw.astype(np.int64)
    i = x.astype(np.int64).astype(np.uint32 if src == "uint" else np.int32)
    if dst == "float":
        return i.view(np.float32).astype(np.float64)
    return i.astype(np.uint32 if dst == "uint" else np.int32).astype(np.int64)


def fract(x: np.ndarray) -> np.ndarray:
    return x - np.floor(x)


def noise_hash(c: np.ndarray) -> np.ndarray:
    """``fxc_noise_hash``: uint32 arithmetic on the integer cell (wraps as GLSL's uint)."""
    u = c.astype(np.int64).astype(np.uint32)
    h = (u[:, 0] * np.uint32(1664525) + u[:, 1] * np.uint32(22695477)
         + u[:, 2] * np.uint32(1103515245))
    h ^= h >> np.uint32(16)
    h *= np.uint32(2246822519)
    h ^= h >> np.uint32(13)
    h *= np.uint32(3266489917)
    h ^= h >> np.uint32(16)
    return h


def noise_grad(i: np.ndarray) -> np.ndarray:
    h = noise_hash(i)
    m = np.uint32(1023)
    g = np.stack([h & m, (h >> np.uint32(10)) & m, (h >> np.uint32(20)) & m], axis=1)
    g = g.astype(i.dtype) / 511.5 - 1.0 + 1e-6
    return g / np.sqrt(lane_sum(g * g))


def noise(x: np.ndarray) -> np.ndarray:
    """The GLSL helper ``_NOISE``, term for term: gradient noise on the integer lattice."""
    n = x.shape[1]
    p = np.concatenate([x[:, :3], np.zeros((x.shape[0], max(3 - n, 0)), x.dtype)], axis=1)
    i = np.floor(p)
    f = p - i
    u = f * f * f * (f * (f * 6.0 - 15.0) + 10.0)

    def corner(c: tuple[int, int, int]) -> np.ndarray:
        o = np.array(c, x.dtype)
        return lane_sum(noise_grad(i + o) * (f - o))[:, 0]

    def mix(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
        return a * (1 - t) + b * t
    ux, uy, uz = u[:, 0], u[:, 1], u[:, 2]
    r = mix(mix(mix(corner((0, 0, 0)), corner((1, 0, 0)), ux),
                mix(corner((0, 1, 0)), corner((1, 1, 0)), ux), uy),
            mix(mix(corner((0, 0, 1)), corner((1, 0, 1)), ux),
                mix(corner((0, 1, 1)), corner((1, 1, 1)), ux), uy), uz)
    return np.clip(r * 1.6, -1.0, 1.0)[:, None]


def frexp(x: np.ndarray) -> tuple[np.ndarray, list[Any]]:
    m, e = np.frexp(x)
    return m, [None, e.astype(x.dtype)]


def modf(x: np.ndarray) -> tuple[np.ndarray, list[Any]]:
    ip = np.trunc(x)
    return x - ip, [None, ip]


def all_any(fn: str) -> Ref:
    def ref(a: list[Any], sig: Sig, profile: str) -> np.ndarray:
        v = np.asarray(a[0]).reshape(a[0].shape[0], -1) != 0
        return (v.all(axis=1) if fn == "all" else v.any(axis=1))[:, None]
    return ref


def numpy_fn(name: str) -> Callable[..., Any]:
    """numpy's function ``name``, looked up at the call: the table is built at import without
    importing numpy (fxc/lazy.py), which only folding and the interpreter need."""
    return lambda *a: getattr(np, name)(*a)


def r1(f: Callable[[np.ndarray], np.ndarray]) -> Ref:
    return lambda a, sig, profile: f(a[0])


def r2(f: Callable[[np.ndarray, np.ndarray], np.ndarray]) -> Ref:
    return lambda a, sig, profile: f(a[0], a[1])


def r3(f: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]) -> Ref:
    return lambda a, sig, profile: f(a[0], a[1], a[2])


def derivative(a: list[Any], sig: Sig, profile: str) -> np.ndarray:
    # Lanes are not 2x2 quads: the interpreter's derivatives are 0 (documented there).
    return np.zeros_like(a[0])

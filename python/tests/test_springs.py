"""sb.Spring against the text's analytic cases and the reference: Hooke's law, k (1 − cos θ), the
wrench as −dV by finite differences, every backend against backend="cpu-ref", and bad input
named.

Tolerances, of the spring's scale (its largest stiffness times (1 + |p|)²), as tests/springs.rs:
f32 5e-7 (a few roundings of 6e-8 on each term; measured 2.5e-8), f64 1e-15 (measured 7e-17). Finite differences at h = 1e-6: truncation
~h² and rounding ~1e-16/h of an energy of order 1, so 1e-8.
"""

import os

import numpy as np
import pytest

import screwbatch as sb
from gpu import gpu_or_skip, has_f64

SEED = int(os.environ.get("SCREWBATCH_TEST_SEED", "20261225"))


def rng():
    print(f"seed {SEED} (replay with SCREWBATCH_TEST_SEED={SEED})")
    return np.random.default_rng(SEED)


def hat(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def exp_twist(t):
    """exp of the twist (ω, v) as a 4x4, by the matrix exponential's series (|t| small here or
    moderate: 30 terms are exact to rounding)."""
    x = np.zeros((4, 4))
    x[:3, :3], x[:3, 3] = hat(t[:3]), t[3:]
    out, term = np.eye(4), np.eye(4)
    for k in range(1, 30):
        term = term @ x / k
        out = out + term
    return out


def random_spd(g, lo, hi):
    q, _ = np.linalg.qr(g.normal(size=(3, 3)))
    return q @ np.diag(g.uniform(lo, hi, 3)) @ q.T


def random_spring(g):
    c = g.normal(size=(3, 3)) * 0.5
    return sb.Spring(random_spd(g, 1.0, 5.0), random_spd(g, 50.0, 200.0), c + c.T)


def scale(H):
    """The spring's scale over the poses ``H``, as tests/springs.rs: its stiffnesses' largest
    entries (those of random_spring bound them) times (1 + |p|)²."""
    reach = np.linalg.norm(H[..., :3, 3], axis=-1).max()
    return 5.0 + 200.0 * (1.0 + reach) ** 2 + 4.0 * (1.0 + reach)


def random_poses(g, n):
    return np.stack([exp_twist(np.concatenate([g.normal(size=3), g.normal(size=3) * 0.3])) for _ in range(n)])


def test_translation_is_hookes_law_and_rotation_stores_k_one_minus_cos():
    s = sb.Spring(K_o=3.0, K_t=100.0, K_c=0.0)
    H = np.eye(4)
    H[:3, 3] = [0.1, -0.2, 0.05]
    assert s.energy(H) == pytest.approx(0.5 * 100.0 * 0.0525, abs=1e-12)
    np.testing.assert_allclose(s.wrench(H), [0, 0, 0, -10.0, 20.0, -5.0], atol=1e-12)
    theta = 2.5
    turn = exp_twist(np.array([0.0, 0.0, theta, 0.0, 0.0, 0.0]))
    assert s.energy(turn) == pytest.approx(3.0 * (1 - np.cos(theta)), abs=1e-12)
    assert s.energy(np.eye(4)) == 0.0


def test_the_wrench_is_minus_the_energy_differential():
    g = rng()
    s = random_spring(g)
    H = random_poses(g, 5)
    W = s.wrench(H)
    h = 1e-6
    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        plus = s.energy(H @ exp_twist(e))
        minus = s.energy(H @ exp_twist(-e))
        np.testing.assert_allclose(W[:, k], -(plus - minus) / (2 * h), atol=1e-8)


def test_shapes_single_and_float32():
    g = rng()
    s = random_spring(g)
    H = random_poses(g, 17)
    energy, wrench = s.evaluate(H)
    assert energy.shape == (17,) and wrench.shape == (17, 6) and energy.dtype == np.float64
    assert np.shape(s.energy(H[3])) == () and s.wrench(H[3]).shape == (6,)
    np.testing.assert_array_equal(s.wrench(H[3]), wrench[3])
    e32 = s.energy(H.astype(np.float32))
    assert e32.dtype == np.float32
    np.testing.assert_allclose(e32, energy, atol=5e-7 * scale(H))
    # Fortran order and the other byte order are converted once.
    np.testing.assert_array_equal(s.energy(np.asfortranarray(H)), energy)
    np.testing.assert_array_equal(s.energy(H.astype(">f8")), energy)


@pytest.mark.parametrize("backend", ["cpu", "gpu"])
def test_every_backend_matches_the_reference(backend):
    g = rng()
    s = random_spring(g)
    H = random_poses(g, 16 * 64 + 17)
    ref_e, ref_w = s.evaluate(H, backend="cpu-ref")
    if backend == "gpu":
        gpu = gpu_or_skip()
        cases = [("f32", 5e-7)] + ([("f64", 1e-15)] if has_f64(gpu) else [])
        backend = gpu
    else:
        cases = [("f32", 5e-7), ("f64", 1e-15)]
    for precision, tol in cases:
        e, w = s.evaluate(H, backend=backend, precision=precision)
        assert e.dtype == np.float64  # the input's dtype, whatever precision computed it
        np.testing.assert_allclose(e, ref_e, atol=tol * scale(H), err_msg=precision)
        np.testing.assert_allclose(w, ref_w, atol=tol * scale(H), err_msg=precision)


def test_bad_stiffnesses_and_poses_are_named():
    with pytest.raises(ValueError, match="K_c is not symmetric"):
        sb.Spring(1.0, 1.0, [[0, 1, 0], [0, 0, 0], [0, 0, 0]])
    with pytest.raises(ValueError, match="K_t is not finite"):
        sb.Spring(1.0, np.full((3, 3), np.nan), 0.0)
    with pytest.raises(ValueError, match=r"K_o: shape \(2, 2\)"):
        sb.Spring(np.eye(2), 1.0, 0.0)
    with pytest.raises(ValueError, match="K_o: not an array"):
        sb.Spring("stiff", 1.0, 0.0)
    s = sb.Spring(1.0, 10.0)
    with pytest.raises(ValueError, match=r"poses: shape"):
        s.energy(np.zeros((3, 3, 3)))
    H = np.tile(np.eye(4), (4, 1, 1))
    H[2, 0, 0] = 2.0
    with pytest.raises(ValueError, match="pose 2"):
        s.energy(H)
    H = np.tile(np.eye(4), (4, 1, 1))
    H[1, 0, 3] = np.nan
    with pytest.raises(ValueError, match="pose 1"):
        s.wrench(H)
    with pytest.raises(ValueError, match="backend="):
        s.energy(np.eye(4), backend="tpu")
    with pytest.raises(ValueError, match="dtype"):
        s.energy(np.eye(4, dtype=np.complex128))

"""Ideal constraints on the tool (the text's section 2.3.3) from Python: the projector and the
constrained dynamics against NumPy's KKT solves made from the package's own crba, rnea and
Jacobians, every backend against backend="cpu-ref", broadcasting, and bad contacts named.

Tolerances: f64 1e-9 relative (products of order-1 matrices, conditioned by M); J̇ q̇ by central
differences at h = 1e-6 (truncation ~h², rounding ~1e-16/h), so 1e-6 on the accelerations in
torque space; f32 backends 2e-4 relative and the GPU's f64 1e-11, as tests/constraints.rs.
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


def states(g, arm, n, k):
    q = g.uniform(arm.lower, arm.upper, (n, arm.dof))
    qd = g.uniform(-1, 1, (n, arm.dof))
    tau = g.uniform(-10, 10, (n, arm.dof))
    Z = g.normal(size=(n, k, 6))
    return q, qd, tau, Z / np.linalg.norm(Z, axis=-1, keepdims=True)


def test_the_projector_is_the_kinetic_co_energys_minimum():
    g = rng()
    arm = sb.Robot("panda")
    q, qd, tau, Z = states(g, arm, 12, 3)
    P, forces = arm.constraint_projector(q, Z, backend="cpu-ref")
    assert P.shape == forces.shape == (12, 7, 7)
    J = arm.jacobian(q, frame="world-aligned")
    M = arm.crba(q)
    for i in range(12):
        A = Z[i] @ J[i]
        kkt = np.block([[M[i], A.T], [A, np.zeros((3, 3))]])
        nearest = np.linalg.solve(kkt, np.concatenate([M[i] @ qd[i], np.zeros(3)]))[:7]
        np.testing.assert_allclose(P[i] @ qd[i], nearest, atol=1e-9 * (1 + np.abs(qd[i]).max()))
        np.testing.assert_allclose(A @ P[i] @ qd[i], 0, atol=1e-9)
        # The force complement does no work on an allowed motion.
        assert abs((P[i] @ qd[i]) @ (forces[i] @ tau[i])) < 1e-8 * (1 + np.abs(tau[i]).max())
        np.testing.assert_allclose(P[i].T + forces[i], np.eye(7), atol=1e-12)


def test_the_constrained_dynamics_are_the_kkt_solve_of_rnea_and_crba():
    g = rng()
    arm = sb.Robot("ur5e")
    q, qd, tau, Z = states(g, arm, 10, 2)
    qdd, lam = arm.constrained_aba(q, qd, tau, Z, backend="cpu-ref")
    assert qdd.shape == (10, 6) and lam.shape == (10, 2)
    M = arm.crba(q)
    h = arm.rnea(q, qd, np.zeros_like(q))
    step = 1e-6
    J = arm.jacobian(q, frame="world-aligned")
    dJ = (arm.jacobian(q + step * qd, frame="world-aligned") - arm.jacobian(q - step * qd, frame="world-aligned")) / (2 * step)
    for i in range(10):
        A = Z[i] @ J[i]
        kkt = np.block([[M[i], -A.T], [A, np.zeros((2, 2))]])
        x = np.linalg.solve(kkt, np.concatenate([tau[i] - h[i], -Z[i] @ dJ[i] @ qd[i]]))
        err = np.abs(M[i] @ (qdd[i] - x[:6])).max() / (1 + np.abs(tau[i]).max())
        assert err < 1e-6, (i, qdd[i], x[:6])
        np.testing.assert_allclose(lam[i], x[6:], atol=1e-6 * (1 + np.abs(x[6:]).max()))
    # RNEA at those accelerations needs τ plus the contact's wrench mapped by Jᵀ.
    needed = tau + np.einsum("nkj,nk->nj", np.einsum("nkw,nwj->nkj", Z, J), lam)
    np.testing.assert_allclose(arm.rnea(q, qd, qdd), needed, atol=1e-9 * (1 + np.abs(needed).max()))


@pytest.mark.parametrize("backend", ["cpu", "gpu"])
def test_every_backend_matches_the_reference(backend):
    g = rng()
    arm = sb.Robot("panda")
    q, qd, tau, Z = states(g, arm, 37, 2)
    if backend == "gpu":
        gpu = gpu_or_skip()
        cases = [("f32", 2e-4)] + ([("f64", 1e-11)] if has_f64(gpu) else [])
        backend = gpu
    else:
        cases = [("f32", 2e-4)]
    M = arm.crba(q)
    for precision, tol in cases:
        dtype = np.float32 if precision == "f32" else np.float64
        q_, qd_, tau_ = (x.astype(dtype) for x in (q, qd, tau))
        want_qdd, want_lam = arm.constrained_aba(q_.astype(np.float64), qd_.astype(np.float64),
                                                 tau_.astype(np.float64), Z, backend="cpu-ref")
        qdd, lam = arm.constrained_aba(q_, qd_, tau_, Z, backend=backend)
        assert qdd.dtype == dtype and lam.dtype == dtype
        err = np.abs(np.einsum("nij,nj->ni", M, qdd - want_qdd)).max(axis=1) / (1 + np.abs(tau).max(axis=1))
        assert err.max() < tol, (precision, err.max())
        scale = 1 + np.abs(want_lam).max(axis=1, keepdims=True)
        assert (np.abs(lam - want_lam) / scale).max() < tol, precision
        P, _ = arm.constraint_projector(q_, Z, backend=backend)
        want_P, _ = arm.constraint_projector(q_.astype(np.float64), Z, backend="cpu-ref")
        assert np.abs(P - want_P).max() / (1 + np.abs(want_P).max()) < tol, precision


def test_one_contact_stands_for_every_row_and_one_row_is_one_item():
    g = rng()
    arm = sb.Robot("iiwa14")
    q, qd, tau, Z = states(g, arm, 5, 2)
    one, each = arm.constrained_aba(q, qd, tau, Z[0]), arm.constrained_aba(q, qd, tau, np.repeat(Z[:1], 5, axis=0))
    np.testing.assert_array_equal(one[0], each[0])
    np.testing.assert_array_equal(one[1], each[1])
    qdd, lam = arm.constrained_aba(q[2], qd[2], tau[2], Z[2])
    assert qdd.shape == (7,) and lam.shape == (2,)
    np.testing.assert_array_equal(qdd, arm.constrained_aba(q, qd, tau, Z)[0][2])
    P, forces = arm.constraint_projector(q[2], Z[2])
    assert P.shape == (7, 7)
    # None is zero velocity and torque.
    np.testing.assert_array_equal(arm.constrained_aba(q, None, None, Z)[0],
                                  arm.constrained_aba(q, np.zeros_like(q), np.zeros_like(q), Z)[0])


def test_bad_contacts_are_named():
    arm = sb.Robot("panda")
    q = np.tile([0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8], (4, 1))
    with pytest.raises(ValueError, match=r"Z: shape"):
        arm.constraint_projector(q, np.zeros((4, 2, 5)))
    with pytest.raises(ValueError, match="3 contacts for 4 configurations"):
        arm.constraint_projector(q, np.ones((3, 1, 6)))
    Z = np.tile([[[0, 0, 0, 0, 0, 1.0]]], (4, 1, 1))
    Z[2, 0, 4] = np.nan
    with pytest.raises(ValueError, match="Z: row 2: wrench 0, entry 4 is NaN"):
        arm.constrained_aba(q, None, None, Z)
    Z = np.tile([[[0, 0, 0, 0, 0, 1.0], [0, 0, 0, 0, 0, 2.0]]], (4, 1, 1))  # dependent
    with pytest.raises(ValueError, match=r"Z: row 0: A M⁻¹ Aᵀ \(A = Z J\) is singular"):
        arm.constraint_projector(q, Z)
    with pytest.raises(ValueError, match="expected .k, 6. for one configuration"):
        arm.constraint_projector(q[0], np.ones((2, 1, 6)))
    with pytest.raises(ValueError, match="qd"):
        arm.constrained_aba(q, np.zeros((3, 7)), None, [[0, 0, 0, 0, 0, 1.0]])
    with pytest.raises(ValueError, match="whole tree"):
        sb.Robot("panda", base="free").constraint_projector(np.zeros(14), [[0, 0, 0, 0, 0, 1.0]])


def solo():
    here = os.path.dirname(os.path.abspath(__file__))
    return sb.Robot.from_urdf(os.path.join(here, "..", "..", "tests", "data", "urdf", "solo12.urdf"), base="free")


FEET = ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]
POINT = np.hstack([np.zeros((3, 3)), np.eye(3)])  # the three forces at a link's origin


def foot_bias(robot, q, v, foot, h=1e-6):
    """J̇ v of a foot's world-aligned Jacobian by central differences along v, through integrate."""
    def jac(s):
        return robot.jacobian(robot.integrate(q, v, s), frames=foot, frame="world-aligned", backend="cpu-ref")[0]
    return (jac(h) - jac(-h)) / (2 * h) @ v


def test_a_quadruped_on_its_feet_is_the_kkt_solve_of_its_tree():
    g = rng()
    robot = solo()
    n, nv = 4, robot.nv
    q = robot.random(n, seed=int(g.integers(1 << 30)))
    v, tau = g.uniform(-1, 1, (n, nv)), g.uniform(-5, 5, (n, nv))
    a, lam = robot.constrained_aba(q, v, tau, [POINT] * 4, tool=FEET, backend="cpu-ref")
    assert a.shape == (n, nv) and lam.shape == (n, 12)
    P, forces = robot.constraint_projector(q, [POINT] * 4, tool=FEET, backend="cpu-ref")
    assert P.shape == forces.shape == (n, nv, nv)
    M, h = robot.crba(q, backend="cpu-ref"), robot.rnea(q, v, np.zeros((n, nv)), backend="cpu-ref")
    J = robot.jacobian(q, frames=FEET, frame="world-aligned", backend="cpu-ref")  # (n, 4, 6, nv)
    for i in range(n):
        A = np.vstack([J[i, c, 3:] for c in range(4)])
        b = np.concatenate([foot_bias(robot, q[i], v[i], f)[3:] for f in FEET])
        kkt = np.block([[M[i], -A.T], [A, np.zeros((12, 12))]])
        x = np.linalg.solve(kkt, np.concatenate([tau[i] - h[i], -b]))
        assert np.abs(M[i] @ (a[i] - x[:nv])).max() < 1e-6 * (1 + np.abs(tau[i]).max())
        np.testing.assert_allclose(lam[i], x[nv:], atol=1e-6 * (1 + np.abs(x[nv:]).max()))
        np.testing.assert_allclose(A @ P[i] @ v[i], 0, atol=1e-10 * (1 + np.abs(v[i]).max()))


def test_a_trees_contacts_on_the_fast_path_match_the_reference():
    g = rng()
    robot = solo()
    q = robot.random(37, seed=int(g.integers(1 << 30)))
    v, tau = g.uniform(-1, 1, (37, robot.nv)), g.uniform(-5, 5, (37, robot.nv))
    want_a, want_l = robot.constrained_aba(q, v, tau, [POINT, POINT], tool=FEET[:2], backend="cpu-ref")
    a, lam = robot.constrained_aba(q, v, tau, [POINT, POINT], tool=FEET[:2], backend="cpu", precision="f32")
    assert a.dtype == np.float32
    M = robot.crba(q, backend="cpu-ref")
    scale = 1 + np.abs(tau).max() + np.abs(want_l).max()
    assert np.abs(np.einsum("nij,nj->ni", M, a - want_a)).max() < 2e-4 * scale
    assert np.abs(lam - want_l).max() < 2e-4 * scale


def test_a_trees_contacts_are_named():
    robot = solo()
    q = robot.neutral()
    with pytest.raises(ValueError, match="whole tree: give tool=LINK"):
        robot.constraint_projector(q, POINT)
    with pytest.raises(ValueError, match="a list of 2 wrench bases"):
        robot.constrained_aba(q, None, None, POINT, tool=FEET[:2])
    with pytest.raises(ValueError, match="tool.*NO_SUCH_LINK"):
        robot.constrained_aba(q, None, None, POINT, tool="NO_SUCH_LINK")
    with pytest.raises(ValueError, match="named twice"):
        robot.constrained_aba(q, None, None, [POINT, POINT], tool=[FEET[0], FEET[0]])
    with pytest.raises(ValueError, match="row 0.*singular"):
        robot.constrained_aba(q, None, None, [[0, 0, 0, 0, 0, 1.0], [0, 0, 0, 0, 0, 1.0]], tool=FEET[0])

"""Chain dynamics of a batch: inverse dynamics (RNEA), the mass matrix (CRBA) and forward
dynamics (ABA), on the f64 reference and the fast f32 path; ABA undoes RNEA.

    python python/examples/dynamics.py          # the CPU backends
    python python/examples/dynamics.py --gpu    # the GPU as well, where an adapter opens
"""

import sys

import numpy as np

import screwbatch as sb

arm = sb.Robot("panda")
n = 5_000
rng = np.random.default_rng(1)
# Positions within the joint limits; velocities (rad/s) and accelerations (rad/s²) of the same size.
q, qd, qdd = (rng.uniform(arm.lower, arm.upper, (n, arm.dof)) for _ in range(3))
gravity = (0.0, 0.0, -9.81)  # m/s², in the base frame (the default), an argument of every call
print(f"{n} states of the {arm.name} ({arm.dof} joints)")

# (backend, precision): the f64 reference, then the fast path in f32 on the same float64 arrays.
runs = [("cpu-ref", "f64"), ("cpu", "f32")]
if "--gpu" in sys.argv[1:]:
    try:
        runs.append((sb.Gpu(), "f32"))
    except RuntimeError as e:
        print(f"no GPU: {e}")
for backend, precision in runs:
    on = dict(backend=backend, precision=precision)
    # tau = M(q) qdd + C(q, qd) qd + g(q): the torques that give these accelerations, (n, dof).
    tau = arm.rnea(q, qd, qdd, gravity=gravity, **on)
    # M(q), (n, dof, dof): with the bias torques (RNEA at qdd = 0), M qdd gives tau back.
    M = arm.crba(q, **on)
    bias = arm.rnea(q, qd, np.zeros_like(q), gravity=gravity, **on)
    e_m = np.abs(np.einsum("nij,nj->ni", M, qdd) + bias - tau).max() / np.abs(tau).max()
    # qdd = M(q)^-1 (tau - C(q, qd) qd - g(q)): ABA from those torques gives the accelerations back.
    back = arm.aba(q, qd, tau, gravity=gravity, **on)
    e_aba = np.abs(back - qdd).max() / np.abs(qdd).max()
    print(arm.backend(backend, precision=precision))
    print(f"  first item's torques (N m): {np.round(tau[0], 3).tolist()}")
    print(f"  M qdd + bias against RNEA's tau: {e_m:.1e} of the largest torque")
    print(f"  ABA(RNEA(qdd)) against qdd:      {e_aba:.1e} of the largest acceleration")
    # f64 agrees to rounding; f32 to a few digits (the inverse of M amplifies its errors).
    bound = 1e-9 if precision == "f64" else 1e-3
    assert e_m < bound and e_aba < bound, "the three algorithms disagree"

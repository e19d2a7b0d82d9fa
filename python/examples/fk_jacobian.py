"""Forward kinematics and Jacobians of a batch of configurations, on the fast f32 SIMD path and
on the f64 reference, and how closely the two agree.

    python python/examples/fk_jacobian.py          # the CPU backends
    python python/examples/fk_jacobian.py --gpu    # the GPU as well, where an adapter opens
"""

import sys

import numpy as np

import screwbatch as sb

arm = sb.Robot("panda")  # a built-in (sb.builtins()); sb.Robot.from_urdf(path, tip=...) reads your own
n = 10_000
# n configurations uniform within the joint limits, one row of arm.dof values each.
q = np.random.default_rng(7).uniform(arm.lower, arm.upper, (n, arm.dof))
print(f"{n} configurations of the {arm.name} ({arm.dof} joints)")

# Tip poses (n, 4, 4) and world-aligned Jacobians (n, 6, dof), rows (omega, v), on the reference:
# f64 on every core ("cpu" on a float64 array is the reference too).
T, J = arm.fk(q, jacobian="world-aligned", backend="cpu-ref")
print(f"first tip at {np.round(T[0, :3, 3], 4).tolist()} m")
print(f"{arm.backend('cpu-ref')}: the reference the others are held to")

# The fast path computes in f32 across SIMD lanes and cores: asked for by precision="f32" (or by
# a float32 array, which it reads and writes without a copy). The results are float64 here.
backends = ["cpu"]
if "--gpu" in sys.argv[1:]:
    try:
        backends.append(sb.Gpu())  # an adapter and its compiled pipelines, for every call given it
    except RuntimeError as e:
        print(f"no GPU: {e}")
for backend in backends:
    T2, J2 = arm.fk(q, jacobian="world-aligned", backend=backend, precision="f32")
    dp, dj = np.abs(T2 - T).max(), np.abs(J2 - J).max()
    print(f"{arm.backend(backend, precision='f32')}: poses within {dp:.1e}, Jacobians within {dj:.1e} of the reference")
    # f32 holds about 7 digits: the README's tolerances are 5e-6 m and 1e-5.
    assert dp < 5e-6 and dj < 1e-5, "the backends disagree"

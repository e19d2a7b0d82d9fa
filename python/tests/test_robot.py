"""The Python package against the Rust reference (backend="cpu-ref", f64) and identities, on
every backend this machine has, with the edge cases of its boundary: single items, Fortran
order, float32, wrong shapes, NaN, threads.

Tolerances: f64 1e-10 (the reference and the GPU's f64 agree to ~1e-14 in Rust's tests); f32
poses 5e-6 m and Jacobians 1e-5 (tests/fast.rs), dynamics 1e-5 relative to the row's largest
entry (tests/common/dynamics.rs). Finite differences of fk by central differences at h = 1e-6:
truncation ~h² and rounding ~1e-16/h, so 1e-8.
"""

import os
import pathlib
import subprocess
import sys
import threading
import warnings

import numpy as np
import pytest

import screwbatch as sb
from gpu import gpu_or_skip, has_f64

ROOT = pathlib.Path(__file__).resolve().parents[2]
SEED = int(os.environ.get("SCREWBATCH_TEST_SEED", "20261216"))


def rng():
    print(f"seed {SEED} (replay with SCREWBATCH_TEST_SEED={SEED})")
    return np.random.default_rng(SEED)


def configurations(arm, n, r):
    lo = np.where(np.isfinite(arm.lower), arm.lower, -np.pi)
    hi = np.where(np.isfinite(arm.upper), arm.upper, np.pi)
    return lo + (hi - lo) * r.random((n, arm.dof))


def backends():
    """(backend, dtype, pose tolerance) for each backend and precision."""
    # cpu-ref on float32: computed in f64, rounded once to float32 (an ulp of 1 m is 6e-8).
    out = [("cpu-ref", np.float64, 1e-10), ("cpu-ref", np.float32, 1e-6)]
    out += [("cpu", np.float32, 5e-6), ("cpu", np.float64, 1e-10)]
    gpu = gpu_or_skip()
    out.append((gpu, np.float32, 5e-6))
    if has_f64(gpu):
        out.append((gpu, np.float64, 1e-10))
    return out


ROBOTS = ["panda", "ur5e", "iiwa14"]


@pytest.fixture(scope="module")
def pr2():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return sb.Robot.from_urdf(ROOT / "tests/data/urdf/pr2.urdf", tip="r_gripper_l_finger_tip_link")


@pytest.mark.parametrize("name", ROBOTS)
def test_every_backend_matches_the_reference(name):
    arm = sb.Robot(name)
    r = rng()
    q = configurations(arm, 37, r)  # 37: divides neither 16 lanes nor a workgroup
    T_ref, J_ref = arm.fk(q, jacobian="body", backend="cpu-ref")
    M_ref = arm.crba(q, backend="cpu-ref")
    for backend, dtype, tol in backends():
        qx = q.astype(dtype)
        T, J = arm.fk(qx, jacobian="body", backend=backend)
        assert T.dtype == dtype and J.dtype == dtype, "results come back in the input's dtype"
        assert T.shape == (37, 4, 4) and J.shape == (37, 6, arm.dof)
        # f32 inputs are rounded: compare with the reference at the rounded configurations.
        T_want, J_want = arm.fk(qx.astype(np.float64), jacobian="body", backend="cpu-ref")
        assert np.abs(T - T_want).max() <= tol, backend
        assert np.abs(J - J_want).max() <= 2 * tol, backend
        assert np.abs(arm.fk(qx, backend=backend) - T_want).max() <= tol
        M = arm.crba(qx, backend=backend)
        M_want = arm.crba(qx.astype(np.float64), backend="cpu-ref")
        assert np.abs(M - M_want).max() <= 2 * tol * (1 + np.abs(M_want).max())
    assert np.abs(T_ref - arm.fk(q, backend="cpu")).max() == 0.0, "f64 on cpu is the reference"
    assert np.allclose(M_ref, np.swapaxes(M_ref, 1, 2))


@pytest.mark.parametrize("name", ROBOTS)
def test_jacobian_is_the_derivative_of_fk(name):
    """The space Jacobian's columns are the twists ``(ω, v)`` of ``Ḣ H⁻¹`` per joint rate:
    ``ω̃ = Ṙ Rᵀ``, ``v = ṗ − ω × p``, from central differences of fk."""
    arm = sb.Robot(name)
    q = configurations(arm, 5, rng())
    T, J = arm.fk(q, jacobian="space", backend="cpu-ref")
    h = 1e-6
    for k in range(arm.dof):
        dq = np.zeros(arm.dof)
        dq[k] = h
        dT = (arm.fk(q + dq, backend="cpu-ref") - arm.fk(q - dq, backend="cpu-ref")) / (2 * h)
        R, p = T[:, :3, :3], T[:, :3, 3]
        W = dT[:, :3, :3] @ np.swapaxes(R, 1, 2)
        w = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1)
        v = dT[:, :3, 3] - np.cross(w, p)
        assert np.abs(J[:, :3, k] - w).max() < 1e-8
        assert np.abs(J[:, 3:, k] - v).max() < 1e-8


@pytest.mark.parametrize("backend,dtype,tol", [b for b in [("cpu-ref", np.float64, 1e-10), ("cpu", np.float32, 1e-5)]])
def test_dynamics_identities(backend, dtype, tol):
    """``M q̈ + h = rnea(q, q̇, q̈)`` with ``h = rnea(q, q̇, 0)``, and ``aba`` inverts ``rnea``."""
    arm = sb.Robot("iiwa14")
    r = rng()
    n = 19
    q = configurations(arm, n, r).astype(dtype)
    qd = r.uniform(-2, 2, (n, arm.dof)).astype(dtype)
    qdd = r.uniform(-5, 5, (n, arm.dof)).astype(dtype)
    g = (0.0, 0.0, -9.81)
    tau = arm.rnea(q, qd, qdd, gravity=g, backend=backend).astype(np.float64)
    h = arm.rnea(q, qd, None, gravity=g, backend=backend).astype(np.float64)
    M = arm.crba(q, backend=backend).astype(np.float64)
    scale = 1 + np.abs(tau).max()
    assert np.abs(np.einsum("nij,nj->ni", M, qdd.astype(np.float64)) + h - tau).max() <= tol * scale
    back = arm.aba(q, qd, tau.astype(dtype), gravity=g, backend=backend).astype(np.float64)
    # In torque space, since q̈ errs by cond(M) times the torque error.
    assert np.abs(np.einsum("nij,nj->ni", M, back - qdd)).max() <= 3 * tol * scale


# A plain chain, and one with a mimic branch (the Panda to its left finger: the right follows).
FLOAT32_ARMS = (("iiwa14", None), ("panda", "panda_leftfinger"))


def float32_inputs(arm, n):
    """q within the limits, q̇ in [-2, 2], q̈ in [-5, 5], as float32."""
    r = rng()
    q = configurations(arm, n, r)
    qd, qdd = r.uniform(-2, 2, q.shape), r.uniform(-5, 5, q.shape)
    return (a.astype(np.float32) for a in (q, qd, qdd))


def test_float32_dynamics_stay_float32():
    """float32 in, float32 out: the fast path reads and writes f32, so the result is bit for bit
    the f32 computation of the same values given as float64; a chain with mimic branches (the
    Panda to its left finger: the right one follows it) is reduced in f64 and rounded once.
    Tolerances: the branches' result against the f32 computation given as float64, both f64
    reductions of the same f32 parts, differ only by the last rounding: 1e-6."""
    for robot, tip in FLOAT32_ARMS:
        arm = sb.Robot(robot, tip)
        q, qd, qdd = float32_inputs(arm, 13)
        for algo, args in (("rnea", (q, qd, qdd)), ("aba", (q, qd, qdd)), ("crba", (q,))):
            got = getattr(arm, algo)(*args, backend="cpu")
            assert got.dtype == np.float32, (robot, algo)
            wide = getattr(arm, algo)(*(a.astype(np.float64) for a in args), backend="cpu", precision="f32")
            assert wide.dtype == np.float64
            if tip is None:
                assert np.array_equal(got, wide.astype(np.float32)), (robot, algo)
            else:
                assert np.allclose(got, wide, rtol=1e-6, atol=1e-6 * np.abs(wide).max()), (robot, algo)
        # A float64 qd beside a float32 q is read in q's dtype.
        assert arm.rnea(q, qd.astype(np.float64), qdd).dtype == np.float32
    # Inverse kinematics of float32 targets: float32 solutions, rounded once as they are gathered.
    arm = sb.Robot("ur5e")
    targets = arm.fk(configurations(arm, 5, rng()), backend="cpu-ref").astype(np.float32)
    q, status = arm.ik(targets, seeds=16, backend="cpu")
    assert q.dtype == np.float32 and status["converged"].all()
    assert np.abs(arm.fk(q.astype(np.float64), backend="cpu-ref") - targets).max() < 1e-4


def test_float32_stays_float32_on_the_gpu():
    """float32 goes up to the GPU and comes back as float32 (converted on the way where the
    kernel computes in f64): bit for bit what the same values given as float64 give, rounded
    once; the Panda to its left finger (a branch, reduced in f64 on the host) within 1e-6 as
    above. A float64 Fortran-order qd beside float32 q is read as float32 q's values."""
    gpu = gpu_or_skip()
    precisions = ["f32"] + (["f64"] if has_f64(gpu) else [])
    for robot, tip in FLOAT32_ARMS:
        arm = sb.Robot(robot, tip)
        q, qd, qdd = float32_inputs(arm, 70)
        calls = {
            "fk": lambda *a, **k: arm.fk(*a, **k),
            "jacobian": lambda *a, **k: arm.fk(*a, jacobian="world-aligned", **k)[1],
            "rnea": arm.rnea, "aba": arm.aba, "crba": arm.crba,
        }
        for precision in precisions:
            for algo, call in calls.items():
                args = (q,) if algo in ("fk", "jacobian", "crba") else (q, qd, qdd)
                got = call(*args, backend=gpu, precision=precision)
                assert got.dtype == np.float32, (robot, algo, precision)
                wide = call(*(a.astype(np.float64) for a in args), backend=gpu, precision=precision)
                assert wide.dtype == np.float64
                if tip is None or algo in ("fk", "jacobian"):
                    assert np.array_equal(got, wide.astype(np.float32)), (robot, algo, precision)
                else:
                    assert np.allclose(got, wide, rtol=1e-6, atol=1e-6 * np.abs(wide).max()), (robot, algo)
        mixed = arm.rnea(q, np.asfortranarray(qd.astype(np.float64)), qdd, backend=gpu)
        assert mixed.dtype == np.float32 and np.array_equal(mixed, arm.rnea(q, qd, qdd, backend=gpu))


def test_a_machine_without_a_display_hears_nothing_from_the_gpu():
    """Importing the package and running fk on the GPU, in a process without a display, prints
    nothing at all: Mesa's device-select layer would print `error: XDG_RUNTIME_DIR is invalid or
    not set in the environment.` at each instance, were the library not to switch it off
    (`gpu::context::quiet_headless_vulkan`)."""
    gpu_or_skip()
    away = {"DISPLAY", "WAYLAND_DISPLAY", "XDG_RUNTIME_DIR", "NODEVICE_SELECT", "MESA_VK_DEVICE_SELECT"}
    env = {k: v for k, v in os.environ.items() if k not in away}
    code = (
        "import os, numpy as np, screwbatch as sb\n"
        "adapter = os.environ.get('SCREWBATCH_TEST_ADAPTER') or None\n"
        "gpu = sb.Gpu(fallback=adapter is None, adapter=adapter)\n"
        "print(sb.Robot('panda').fk(np.zeros((3, 7)), backend=gpu).shape)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout == "(3, 4, 4)\n", out.stdout
    assert out.stderr == "", f"stray lines on stderr: {out.stderr!r}"


def test_gravity_is_per_call():
    arm = sb.Robot("ur5e")
    q = np.zeros(6)
    down = arm.rnea(q, backend="cpu")
    up = arm.rnea(q, gravity=(0, 0, 9.81), backend="cpu")
    assert np.abs(down).max() > 1 and np.allclose(up, -down, atol=1e-4)


def test_gpu_dynamics_and_ik_match_the_reference():
    gpu = gpu_or_skip()
    arm = sb.Robot("panda")
    r = rng()
    q = configurations(arm, 21, r).astype(np.float32)
    qd = r.uniform(-2, 2, q.shape).astype(np.float32)
    for algo in ("rnea", "aba"):
        got = getattr(arm, algo)(q, qd, None, backend=gpu)
        want = getattr(arm, algo)(q.astype(np.float64), qd.astype(np.float64), None, backend="cpu-ref")
        if algo == "rnea":
            assert np.abs(got - want).max() <= 1e-5 * (1 + np.abs(want).max())
        else:
            M = arm.crba(q.astype(np.float64), backend="cpu-ref")
            h = arm.rnea(q.astype(np.float64), qd.astype(np.float64), backend="cpu-ref")
            err = np.abs(np.einsum("nij,nj->ni", M, got - want)).max()
            assert err <= 3e-5 * (1 + np.abs(h).max())
    goals = configurations(arm, 6, r)
    targets = arm.fk(goals, backend="cpu-ref")
    sol, status = arm.ik(targets, seeds=16, backend=gpu, polish=True, precision="f32")
    assert status["converged"].all()
    assert np.abs(arm.fk(sol, backend="cpu-ref") - targets).max() < 1e-8


def test_coupled_chain(pr2):
    assert pr2.is_coupled and pr2.dof == 9  # torso, 7 arm joints, the gripper
    q = configurations(pr2, 9, rng())
    T, J = pr2.fk(q, jacobian="world-aligned", backend="cpu-ref")
    T32, J32 = pr2.fk(q.astype(np.float32), jacobian="world-aligned", backend="cpu")
    T_want, J_want = pr2.fk(q.astype(np.float32).astype(np.float64), jacobian="world-aligned", backend="cpu-ref")
    assert np.abs(T32 - T_want).max() < 5e-6 and np.abs(J32 - J_want).max() < 1e-5
    assert J.shape == (9, 6, 9)


def test_single_items_fortran_order_and_integer_inputs():
    arm = sb.Robot("panda")
    q = configurations(arm, 4, rng())
    T = arm.fk(q, backend="cpu-ref")
    assert arm.fk(q[2], backend="cpu-ref").shape == (4, 4)
    assert np.array_equal(arm.fk(q[2], backend="cpu-ref"), T[2])
    assert np.array_equal(arm.fk(np.asfortranarray(q), backend="cpu-ref"), T)
    assert np.array_equal(arm.fk(q[:, ::1][::2], backend="cpu-ref"), T[::2]), "strided rows"
    assert arm.fk(np.zeros(7, dtype=int)).dtype == np.float64
    q32 = q.astype(np.float32)
    T32 = arm.fk(q32)
    assert T32.dtype == np.float32 and np.array_equal(arm.fk(np.asfortranarray(q32)), T32)
    assert np.array_equal(arm.fk(q32[::2]), T32[::2]), "strided float32 rows"
    assert sb._prepare(q32, "q", 1, keep_float32=True)[0] is q32, "C-contiguous float32 is not copied"
    assert sb._prepare(q, "q", 1)[0] is q, "C-contiguous float64 is not copied"
    t, j = arm.fk(q[0], jacobian="body")
    assert t.shape == (4, 4) and j.shape == (6, 7)
    assert arm.rnea(q[0]).shape == (7,) and arm.crba(q[0]).shape == (7, 7)
    sol, status = arm.ik(T[0], seeds=4, backend="cpu-ref")
    assert sol.shape == (7,) and set(status) == {"converged", "iterations", "position_error", "orientation_error"}
    assert arm.fk(np.zeros((0, 7))).shape == (0, 4, 4)


def test_bad_inputs_raise_value_errors_that_name_them():
    arm = sb.Robot("panda")
    with pytest.raises(ValueError, match=r"q: shape \[2, 6\], but the robot has 7 coordinates"):
        arm.fk(np.zeros((2, 6)))
    with pytest.raises(ValueError, match="expected"):
        arm.fk(np.zeros((2, 3, 7)))
    q = np.zeros((3, 7))
    q[1, 3] = np.nan
    with pytest.raises(ValueError, match=r"row 1, joint 'panda_joint4'.*NaN"):
        arm.fk(q)
    with pytest.raises(ValueError, match="2 rows, but q has 3"):
        arm.rnea(np.zeros((3, 7)), np.zeros((2, 7)))
    with pytest.raises(ValueError, match="complex128"):
        arm.fk(np.zeros(7, dtype=complex))
    with pytest.raises(ValueError, match="frames are"):
        arm.fk(np.zeros(7), jacobian="tool")
    with pytest.raises(ValueError, match="backends are"):
        arm.fk(np.zeros(7), backend="tpu")
    with pytest.raises(ValueError, match="not a rotation"):
        arm.ik(2 * np.eye(4))
    for shape in [(2, 3, 4), (2, 4, 3)]:
        with pytest.raises(ValueError, match=r"targets: shape \[2, [34], [34]\], expected \(N, 4, 4\)"):
            arm.ik(np.zeros(shape))
    with pytest.raises(ValueError, match="unknown built-in robot 'ur10'"):
        sb.Robot("ur10")
    with pytest.raises(FileNotFoundError):
        sb.Robot.from_urdf("/nonexistent/robot.urdf")
    with pytest.raises(RuntimeError, match="no GPU adapter"):
        sb.Gpu(adapter="no such adapter anywhere")


def test_loader_warnings_are_python_warnings():
    urdf = """<robot name="w">
      <link name="a"/><link name="b"/>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="ghost"/></joint>
    </robot>"""
    with pytest.warns(UserWarning, match="ghost"):
        arm = sb.Robot.from_urdf_string(urdf, name="w.urdf")
    assert arm.dof == 1 and any("ghost" in w for w in arm.warnings)


def test_joints_without_limits_have_infinite_bounds():
    urdf = """<robot name="u">
      <link name="a"/><link name="b"/><link name="c"/>
      <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
      <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 1 0"/>
        <limit lower="-1" upper="2" effort="1" velocity="1"/></joint>
    </robot>"""
    arm = sb.Robot.from_urdf_string(urdf, name="u.urdf")
    assert list(arm.lower) == [-np.inf, -1.0] and list(arm.upper) == [np.inf, 2.0]


def test_two_threads_share_one_robot():
    arm = sb.Robot("iiwa14")
    r = rng()
    qs = [configurations(arm, 2000, r) for _ in range(4)]
    want = [arm.fk(q, jacobian="world-aligned", backend="cpu-ref") for q in qs]
    got = [None] * len(qs)

    def run(i):
        got[i] = arm.fk(qs[i], jacobian="world-aligned", backend="cpu-ref")

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(qs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for (t, j), (tw, jw) in zip(got, want):
        assert np.array_equal(t, tw) and np.array_equal(j, jw)


def test_adapters_and_builtins():
    assert sb.builtins() == ["panda", "ur5e", "iiwa14"]
    for a in sb.adapters():
        assert {"name", "backend", "shader_f64", "u64_pairs", "texel_loads"} <= set(a)


def test_workspace_study_agrees_across_backends():
    arm = sb.Robot("panda")
    gpu = gpu_or_skip()
    runs = {b: sb.workspace(arm, samples=30_000, voxel=0.1, seed=3, backend=b, refine=False)
            for b in ("cpu-ref", "cpu", gpu)}
    ref = runs["cpu-ref"]
    assert ref["summary"]["samples"] == 30_000 and ref["summary"]["backend"] == "cpu-ref"
    assert ref["voxels"].shape[1] == len(ref["voxel_columns"]) == 11
    assert "refinement" not in ref["summary"]
    assert ref["counts"].sum() + ref["summary"]["samples_outside_grid"] == 30_000
    # The voxel table and the maps are one reduction: the table's counts are the map's entries.
    ix = ref["voxels"][:, :3].astype(int)
    assert np.array_equal(ref["counts"][ix[:, 0], ix[:, 1], ix[:, 2]], ref["voxels"][:, 6])
    for b, run in runs.items():
        # The same samples (the plan's configurations are f32 on every backend); a tip within
        # f32 rounding of a voxel face may fall on either side.
        assert abs(run["summary"]["occupied_voxels"] - ref["summary"]["occupied_voxels"]) <= 3, b
        assert np.abs(run["counts"] - ref["counts"]).sum() <= 6, b
    saved = sb.workspace(arm, samples=100, voxel=0.1, backend="cpu", save_samples=True)
    assert saved["samples"].shape == (100, len(saved["sample_columns"])) == (100, 7 + 14)
    assert saved["sample_columns"][:2] == ["panda_joint1", "panda_joint2"]
    # Refinement adds voxels that the uniform samples missed, and leaves their counts alone.
    refined = sb.workspace(arm, samples=30_000, voxel=0.1, seed=3, backend="cpu", max_samples=200_000)
    r = refined["summary"]["refinement"]
    assert r["uniform_volume_m3"] == runs["cpu"]["summary"]["reachable_volume_m3"]
    assert refined["summary"]["reachable_volume_m3"] > r["uniform_volume_m3"]
    assert np.array_equal(refined["counts"], runs["cpu"]["counts"])
    assert r["rounds"][-1]["samples"] <= 200_000 and r["refinement_samples"] > 0
    with pytest.raises(ValueError, match="max_samples"):
        sb.workspace(arm, samples=1000, max_samples=10)
    with pytest.raises(ValueError, match="samples=0"):
        sb.workspace(arm, samples=0)
    with pytest.raises(ValueError, match="GPU workspace kernel runs in f32"):
        sb.workspace(arm, samples=10, backend=gpu, precision="f64")


def _workspace_shard(k):
    # A worker of its own: a process that loads the robot and runs one shard (module level, so
    # that a spawned process can import it).
    import screwbatch as sb
    return sb.workspace(sb.Robot("panda"), samples=20_011, voxel=0.05, seed=7, backend="cpu",
                        refine=False, shard=(k, 3))


def test_workspace_shards_from_other_processes_merge_into_the_single_run():
    """Three shards, each in a spawned process (its result pickled back, as Ray or Dask would),
    merged in any order: every array and measure of the single run, bit for bit; the volume's
    convergence holds the single run's points. A missing, doubled or foreign part is refused."""
    import concurrent.futures
    import multiprocessing

    arm = sb.Robot("panda")
    single = sb.workspace(arm, samples=20_011, voxel=0.05, seed=7, backend="cpu", refine=False)
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(2, mp_context=context) as pool:
        parts = list(pool.map(_workspace_shard, (3, 1, 2)))
    merged = sb.merge_workspace(parts)
    for k in ("voxels", "voxel_sums", "histogram", "counts", "max_manipulability"):
        assert merged[k].dtype == single[k].dtype and np.array_equal(merged[k], single[k], equal_nan=True), k
    assert merged["voxel_sums"].dtype == np.uint64
    skip = {"backend", "adapter", "wall_s", "throughput_per_s", "volume_convergence", "merged_from"}
    for k, v in single["summary"].items():
        if k not in skip:
            assert merged["summary"][k] == v, k
    assert merged["summary"]["backend"] == "merged" and len(merged["summary"]["merged_from"]) == 3
    # The volume read after each shard in order: at the shards' ends, the last the single run's.
    convergence = merged["summary"]["volume_convergence"]
    ends = sorted(p["summary"]["shard"]["end"] for p in parts)
    assert [c["samples"] for c in convergence] == ends
    assert convergence[-1] == single["summary"]["volume_convergence"][-1]
    with pytest.raises(ValueError, match=r"\[2\] of 3 are missing"):
        sb.merge_workspace([parts[0], parts[1]])
    with pytest.raises(ValueError, match="twice"):
        sb.merge_workspace([parts[0], parts[0], parts[1]])
    with pytest.raises(ValueError, match="not a shard"):
        sb.merge_workspace([single])
    other = sb.workspace(arm, samples=20_011, voxel=0.05, seed=8, backend="cpu", refine=False, shard=(2, 3))
    with pytest.raises(ValueError, match="another study"):
        sb.merge_workspace([parts[0], parts[1], other])
    with pytest.raises(ValueError, match="shard"):
        sb.workspace(arm, samples=100, backend="cpu", refine=False, shard=(4, 3))


def test_refined_workspace_shards_merge():
    """Refined shards: the merge keeps the uniform single run's counts and histogram exactly, its
    volume is at least every shard's, and its refinement lists each shard's rounds. A uniform
    part beside refined ones is refused."""
    arm = sb.Robot("ur5e")
    run = lambda **k: sb.workspace(arm, samples=12_001, voxel=0.1, seed=4, backend="cpu", **k)
    uniform = run(refine=False)
    parts = [run(shard=(k, 3)) for k in (2, 3, 1)]
    merged = sb.merge_workspace(parts)
    assert np.array_equal(merged["counts"], uniform["counts"])
    assert np.array_equal(merged["histogram"], uniform["histogram"])
    r = merged["summary"]["refinement"]
    assert [s["index"] for s in r["shards"]] == [1, 2, 3]
    assert r["uniform_volume_m3"] == uniform["summary"]["reachable_volume_m3"]
    assert r["max_samples"] == 24_002 and r["rounds"] == []
    for p in parts:
        assert merged["summary"]["reachable_volume_m3"] >= p["summary"]["reachable_volume_m3"]
    assert merged["summary"]["reachable_volume_m3"] > uniform["summary"]["reachable_volume_m3"]
    with pytest.raises(ValueError, match="shard 3 is uniform"):
        sb.merge_workspace([parts[0], parts[2], run(refine=False, shard=(3, 3))])


def test_capability_map_on_the_cpu_and_the_gpu():
    arm = sb.Robot("ur5e")
    gpu = gpu_or_skip()
    runs = {b: sb.capability(arm, samples=40_000, max_samples=40_000, voxel=0.1, orientations="48x6", backend=b)
            for b in ("cpu-ref", "cpu", gpu)}
    ref = runs["cpu-ref"]
    s = ref["summary"]
    assert s["samples"] == 40_000 and s["backend"] == "cpu-ref" and not s["converged"]
    assert s["orientations"]["cells"] == 288 and len(s["convergence"]) == 3
    table, bits = ref["reachability"], ref["bitsets"]
    assert table.shape == (s["reached_voxels"], len(ref["columns"])) and bits.dtype == np.uint32
    # D of each voxel is its bitset's population over the cells, and the grid's index agrees.
    popcount = np.unpackbits(bits.view(np.uint8), axis=1).sum(axis=1)
    assert np.allclose(table[:, 7], popcount / 288)
    ix = table[:, 1:4].astype(int)
    assert np.array_equal(ref["index"][ix[:, 0], ix[:, 1], ix[:, 2]], table[:, 7])
    assert table[:, 9].sum() + s["samples_outside_grid"] == 40_000
    for b, run in runs.items():
        # f32 and f64 tips change cell only within rounding of an edge.
        assert abs(run["summary"]["mean_index"] - s["mean_index"]) < 1e-3, b
    with pytest.raises(ValueError, match="orientations"):
        sb.capability(arm, samples=100, orientations="100x12", backend="cpu")


def python_examples(page):
    """The ```python blocks of a page of the repository (README.md, docs/python.md), as written."""
    text = (ROOT / page).read_text()
    return [block.split("```")[0] for block in text.split("```python\n")[1:]]


def test_the_readme_example_runs_as_written():
    """README.md's one Python example, executed: every name and argument it uses exists, and its
    comments' shapes hold."""
    blocks = python_examples("README.md")
    assert len(blocks) == 1, "one Python example in README.md"
    ns = {}
    exec(blocks[0], ns)
    n, dof = ns["q"].shape
    assert (n, dof) == (100_000, 7)
    assert ns["T"].shape == (n, 4, 4) and ns["J"].shape == (n, 6, dof)
    assert ns["tau"].shape == (n, dof)
    # The comment's "gravity torques": at rest, RNEA is the gradient of the potential energy,
    # whose first joint (a turn about the vertical) feels none.
    assert np.abs(ns["tau"][:, 0]).max() < 1e-8 and np.abs(ns["tau"][:, 1]).max() > 1


def test_the_readmes_python_guide_example_runs_as_written(monkeypatch):
    """docs/python.md's tour, executed: every name and argument it uses exists, and its
    comments' shapes and identity hold. Only the studies' sample counts are capped (their
    defaults take minutes), by wrapping `workspace` and `capability`, which still run with the
    page's other arguments."""
    gpu_or_skip()
    blocks = python_examples("docs/python.md")
    assert len(blocks) == 1, "one Python example in docs/python.md"
    calls = {}

    def capped(study, samples, **limits):
        def run(robot, *args, **kwargs):
            calls[study.__name__] = kwargs
            return study(robot, *args, **{**kwargs, "samples": samples, **limits})
        return run

    monkeypatch.setattr(sb, "workspace", capped(sb.workspace, 20_000, max_samples=40_000))
    monkeypatch.setattr(sb, "capability", capped(sb.capability, 20_000, max_samples=20_000))
    ns = {}
    exec(blocks[0], ns)
    n, dof = ns["q"].shape
    assert (n, dof) == (1000, 7)
    assert ns["T"].shape == (n, 4, 4) and ns["J"].shape == (n, 6, dof)
    assert ns["tau"].shape == (n, dof) and ns["M"].shape == (n, dof, dof)
    # f64 on "cpu": the reference both ways; M's condition on the Panda stays under 1e4, so the
    # round trip's rounding is ~1e-12.
    assert np.abs(ns["qdd_back"] - ns["qdd"]).max() < 1e-8
    # The targets are FK's own poses, so reachable: the GPU's f32 solves nearly all of them.
    assert ns["q_ik"].shape == (n, dof) and ns["status"]["converged"].mean() > 0.95
    assert calls["workspace"] == {"samples": 10**6, "voxel": 0.02}
    assert calls["capability"] == {"voxel": 0.05, "orientations": "192x12"}
    assert ns["ws"]["summary"]["samples"] == 20_000 and ns["ws"]["voxel"] == 0.02
    assert ns["cm"]["summary"]["orientations"]["cells"] == 192 * 12


def test_the_type_stubs_match_the_package():
    """`screwbatch/__init__.pyi` against the package: every public name has a stub, and each
    Python-defined function's stub has its parameters, in order, of the same kind (positional or
    keyword-only) and, where the stub writes a literal, the same default. Stubs that drift
    mislead every editor and type checker that reads them."""
    import ast
    import inspect

    tree = ast.parse((ROOT / "python" / "screwbatch" / "__init__.pyi").read_text())
    stubs, classes = {}, {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            classes[node.name] = {m.name for m in node.body if isinstance(m, ast.FunctionDef)}
            stubs.update((f"{node.name}.{m.name}", m) for m in node.body if isinstance(m, ast.FunctionDef))
        elif isinstance(node, ast.FunctionDef):
            stubs.setdefault(node.name, node)
    for name in sb.__all__:
        assert name in classes or name in stubs, f"{name} has no stub"
    public = {n for n, _ in inspect.getmembers(sb.Robot) if not n.startswith("_")} | {"__init__"}
    assert public == classes["Robot"], public ^ classes["Robot"]

    def stub_params(fn):
        a = fn.args
        positional = a.posonlyargs + a.args
        defaults = [None] * (len(positional) - len(a.defaults)) + list(a.defaults)
        out = [(x.arg, "positional", d) for x, d in zip(positional, defaults)]
        out += [(x.arg, "keyword", d) for x, d in zip(a.kwonlyargs, a.kw_defaults)]
        return [p for p in out if p[0] not in ("self", "cls")]

    checked = 0
    for name, fn in stubs.items():
        owner, _, attr = name.rpartition(".")
        runtime = getattr(getattr(sb, owner) if owner else sb, attr)
        if isinstance(runtime, property) or not inspect.isfunction(getattr(runtime, "__func__", runtime)):
            continue  # properties, and the extension's own classes (no Python signature)
        overloaded = any(isinstance(d, ast.Name) and d.id == "overload" for d in fn.decorator_list)
        got = [(p.name, "keyword" if p.kind == p.KEYWORD_ONLY else "positional", p.default)
               for p in inspect.signature(runtime).parameters.values() if p.name not in ("self", "cls")]
        want = stub_params(fn)
        assert [w[:2] for w in want] == [g[:2] for g in got], f"{name}: stub {want} against {got}"
        for (pname, _, stub_default), (_, _, default) in zip(want, got):
            if overloaded or stub_default is None:
                continue
            try:
                value = ast.literal_eval(stub_default)
            except ValueError:
                continue  # an expression
            if value is Ellipsis:
                continue
            assert value == default, f"{name}({pname}): stub default {value!r}, package {default!r}"
        checked += 1
    assert checked >= 10, checked

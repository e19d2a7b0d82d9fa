"""The package against hostile input: arrays of the other byte order (accepted, as NumPy's own
dtypes are) and of other dtypes (refused by name), every bad argument a ``ValueError`` that names
it (negative, fractional, NaN and infinite numbers, bools, text, values out of their range), a
grid too large for memory refused by name, and Ctrl-C honoured in long calls.

Everything here is quick: the bad arguments are refused before any work, and the Ctrl-C cases
run side by side in child processes, each interrupted two seconds into its call.
"""

import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import screwbatch as sb
from gpu import gpu_or_none

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def arm():
    return sb.Robot("panda")


def swapped(a):
    """``a`` in the other byte order: the same values, the bytes of each swapped."""
    a = np.asarray(a)
    return a.astype(a.dtype.newbyteorder())


def configurations(arm, n, seed=0):
    r = np.random.default_rng(seed)
    lo = np.where(np.isfinite(arm.lower), arm.lower, -np.pi)
    hi = np.where(np.isfinite(arm.upper), arm.upper, np.pi)
    return lo + (hi - lo) * r.random((n, arm.dof))


# --- byte order and dtypes ----------------------------------------------------------------------


def test_big_endian_arrays_are_accepted_by_every_function_that_takes_arrays(arm, tmp_path):
    q = configurations(arm, 5)
    assert swapped(q).dtype.byteorder != "=" and np.array_equal(swapped(q), q)
    # The case: an array saved big-endian, loaded back as it is.
    np.save(tmp_path / "be.npy", q.astype(">f8"))
    be = np.load(tmp_path / "be.npy")
    assert be.dtype == np.dtype(">f8")
    T = arm.fk(q, backend="cpu-ref")
    assert np.array_equal(arm.fk(be, backend="cpu-ref"), T)
    assert np.array_equal(arm.fk(be[0], backend="cpu-ref"), T[0])
    assert np.array_equal(arm.fk(np.asfortranarray(be), backend="cpu-ref"), T)
    # float32 of the other byte order stays float32.
    T32 = arm.fk(q.astype(np.float32))
    out = arm.fk(swapped(q.astype(np.float32)))
    assert out.dtype == np.float32 and np.array_equal(out, T32)
    t, j = arm.fk(be, jacobian="body", backend="cpu-ref")
    t0, j0 = arm.fk(q, jacobian="body", backend="cpu-ref")
    assert np.array_equal(t, t0) and np.array_equal(j, j0)
    qd, qdd = 0.1 * q, 0.2 * q
    tau = arm.rnea(q, qd, qdd, backend="cpu-ref")
    assert np.array_equal(arm.rnea(be, swapped(qd), swapped(qdd), backend="cpu-ref"), tau)
    assert np.array_equal(arm.crba(be, backend="cpu-ref"), arm.crba(q, backend="cpu-ref"))
    assert np.array_equal(arm.aba(be, swapped(qd), swapped(tau), backend="cpu-ref"),
                          arm.aba(q, qd, tau, backend="cpu-ref"))
    gravity = np.array([0.0, 0.0, -9.81], dtype=">f8")
    assert np.array_equal(arm.rnea(be, gravity=gravity, backend="cpu-ref"), arm.rnea(q, backend="cpu-ref"))
    sol, status = arm.ik(swapped(T[:2]), seeds=4, backend="cpu-ref")
    want, want_status = arm.ik(T[:2], seeds=4, backend="cpu-ref")
    assert np.array_equal(sol, want) and np.array_equal(status["converged"], want_status["converged"])
    assert arm.ik(swapped(T[0].astype(np.float32)), seeds=4)[0].dtype == np.float32
    assert "f32" in arm.backend("cpu", dtype=">f4") and "f32" not in arm.backend("cpu", dtype=">f8")


def test_merge_workspace_takes_shards_whose_arrays_are_big_endian(arm):
    run = lambda **k: sb.workspace(arm, samples=4_000, voxel=0.2, backend="cpu", refine=False, **k)
    parts = [run(shard=(k, 2)) for k in (1, 2)]
    for p in parts:
        for key in ("voxels", "voxel_sums", "histogram"):
            p[key] = swapped(p[key])
    merged, single = sb.merge_workspace(parts), run()
    assert np.array_equal(merged["voxels"], single["voxels"])
    assert np.array_equal(merged["histogram"], single["histogram"])


def test_merge_workspace_names_what_is_not_a_shard(arm):
    """Parts of the wrong types are ValueErrors that name the part and the key, not TypeErrors
    or AttributeErrors from inside the merge."""
    shard = sb.workspace(arm, samples=3_000, voxel=0.2, backend="cpu", refine=False, shard=(1, 2))
    for parts, want in [
        (5, "parts=5: give a list"),
        ([5], "part 0: not a shard"),
        ([dict(shard, summary=[1])], "part 0: not a shard"),
        ([dict(shard, voxel_sums="x")], "part 0: voxel_sums: not the study's array of uint64"),
        ([dict(shard, histogram=None)], "part 0: histogram: not the study's array"),
    ]:
        with pytest.raises(ValueError, match=want):
            sb.merge_workspace(parts)


@pytest.mark.parametrize("dtype", [np.float16, np.complex128, np.longdouble, object, "U3", "M8[s]"])
def test_other_dtypes_are_refused_by_name(arm, dtype):
    if np.dtype(dtype) == np.float64:
        pytest.skip("longdouble is float64 on this machine")
    bad = np.zeros((2, 7)).astype(dtype)
    for call, name in [
        (lambda: arm.fk(bad), "q"),
        (lambda: arm.fk(bad, jacobian="space"), "q"),
        (lambda: arm.rnea(np.zeros((2, 7)), bad), "qd"),
        (lambda: arm.rnea(np.zeros((2, 7)), None, bad), "qdd"),
        (lambda: arm.aba(np.zeros((2, 7)), None, bad), "tau"),
        (lambda: arm.crba(bad), "q"),
    ]:
        with pytest.raises(ValueError, match=f"^{name}: dtype .*expected float32 or float64"):
            call()
    with pytest.raises(ValueError, match="^targets: dtype"):
        arm.ik(np.zeros((4, 4)).astype(dtype))


def test_what_is_not_an_array_of_numbers_is_refused_by_name(arm):
    with pytest.raises(ValueError, match="^q: "):
        arm.fk([[0.0] * 7, [0.0] * 6])  # ragged
    with pytest.raises(ValueError, match="^q: dtype"):
        arm.fk(["a"] * 7)
    with pytest.raises(ValueError, match="^targets: "):
        arm.ik([np.eye(4), np.eye(3)])


# --- every bad argument a ValueError that names it ----------------------------------------------


def refused(call, fragment):
    with pytest.raises(ValueError, match=fragment):
        call()


@pytest.mark.parametrize("value, fragment", [
    (-1, r"seeds=-1: give a whole number"),
    (2.5, r"seeds=2\.5: give a whole number"),
    (True, r"seeds=True"),
    ("8", r"seeds='8'"),
    (float("nan"), r"seeds=nan"),
    (float("inf"), r"seeds=inf"),
    (None, r"seeds=None"),
    (2**64, r"seeds=18446744073709551616"),
    (0, r"seeds = 0: inverse kinematics needs at least one seed"),
])
def test_bad_ik_seeds(arm, value, fragment):
    refused(lambda: arm.ik(arm.home, seeds=value, backend="cpu-ref"), fragment)


def test_whole_numbers_of_any_kind_are_counts(arm):
    target = arm.fk(configurations(arm, 1)[0])
    want, _ = arm.ik(target, seeds=4, backend="cpu-ref")
    for seeds in (4.0, np.int64(4), np.uint8(4), np.float32(4)):
        assert np.array_equal(arm.ik(target, seeds=seeds, backend="cpu-ref")[0], want), repr(seeds)
    ws = sb.workspace(arm, samples=2e3, voxel=0.2, backend="cpu", refine=False, seed=np.uint64(2**64 - 1))
    assert ws["summary"]["samples"] == 2000


def test_bad_ik_arguments(arm):
    refused(lambda: arm.ik(arm.home, seed=-1), r"^seed=-1")
    refused(lambda: arm.ik(arm.home, seed=0.5), r"^seed=0\.5")
    refused(lambda: arm.ik(arm.home, polish="no"), r"^polish='no': give True or False")
    refused(lambda: arm.ik(arm.home, polish=2), r"^polish=2")
    refused(lambda: arm.ik(arm.home, precision=32), r"^precision=32")
    refused(lambda: arm.ik(arm.home, precision="f16"), r"precision='f16'")
    refused(lambda: arm.ik(arm.home, backend=3), r"^backend=3")


def test_bad_kinematics_and_dynamics_arguments(arm):
    q = np.zeros(7)
    refused(lambda: arm.fk(q, jacobian=3), r"^jacobian=3")
    refused(lambda: arm.fk(q, precision=1.0), r"^precision=1\.0")
    refused(lambda: arm.rnea(q, gravity="abc"), r"^gravity")
    refused(lambda: arm.rnea(q, gravity=5.0), r"^gravity: 1 values, expected 3")
    refused(lambda: arm.rnea(q, gravity=(0, 0)), r"^gravity: 2 values, expected 3")
    refused(lambda: arm.rnea(q, gravity=(0, 0, float("nan"))), r"^gravity=nan")
    refused(lambda: arm.aba(q, gravity=(0, float("inf"), 0)), r"^gravity=inf")
    refused(lambda: arm.backend("cpu", dtype="no such dtype"), r"^dtype='no such dtype'")


def test_bad_robot_arguments():
    refused(lambda: sb.Robot(3), r"^name=3: give a str")
    refused(lambda: sb.Robot("panda", tip=3), r"^tip=3: give a str or None")
    refused(lambda: sb.Robot("panda", strict_inertia="yes"), r"^strict_inertia='yes'")
    refused(lambda: sb.Robot.from_urdf(3), r"^path=3")
    refused(lambda: sb.Robot.from_urdf_string(b"<robot/>"), r"^text=b'<robot/>'")
    refused(lambda: sb.Robot.from_urdf_string("<robot/>", name=None), r"^name=None")


WORKSPACE_BAD = [
    (dict(samples=-5), r"samples=-5: give a whole number"),
    (dict(samples=2.5), r"samples=2\.5"),
    (dict(samples=True), r"samples=True"),
    (dict(samples=0), r"samples=0: a study needs at least one sample"),
    (dict(samples=2**40), r"samples = 1099511627776: at most 4294967295"),
    (dict(voxel=float("nan")), r"voxel=nan: give a finite number"),
    (dict(voxel=float("inf")), r"voxel=inf"),
    (dict(voxel=-1), r"voxel = -1"),
    (dict(voxel=0), r"voxel = 0"),
    (dict(voxel="0.1"), r"voxel='0\.1'"),
    (dict(sigma_threshold=float("nan")), r"sigma_threshold=nan"),
    (dict(sigma_threshold=float("inf")), r"sigma_threshold=inf"),
    (dict(sigma_threshold=-1), r"sigma_threshold = -1: the smallest singular value"),
    (dict(tolerance=float("nan")), r"tolerance=nan"),
    (dict(tolerance=0), r"tolerance = 0: a fraction of the volume"),
    (dict(tolerance=1.5), r"tolerance = 1\.5"),
    (dict(max_samples=-1), r"max_samples=-1"),
    (dict(max_samples=10.5), r"max_samples=10\.5"),
    (dict(max_samples=10), r"max_samples = 10: the study's whole budget"),
    (dict(seed=-1), r"seed=-1"),
    (dict(seed=2**64), r"seed=18446744073709551616"),
    (dict(shard=(0, 2)), r"shard = 0/2"),
    (dict(shard=(3, 2)), r"shard = 3/2"),
    (dict(shard=(1.5, 2)), r"shard=1\.5"),
    (dict(shard=(-1, 2)), r"shard=-1"),
    (dict(shard=(1, 2**32)), r"shard=4294967296"),
    (dict(shard=(1,)), r"shard=\(1,\): give \(k, n\)"),
    (dict(shard="1/2"), r"shard='1/2'"),
    (dict(save_samples="yes"), r"save_samples='yes'"),
    (dict(refine=2), r"refine=2"),
    (dict(sampler=3), r"sampler=3"),
    (dict(sampler="grid"), r"sampler='grid'"),
    (dict(precision=64), r"precision=64"),
]


@pytest.mark.parametrize("kwargs, fragment", WORKSPACE_BAD)
def test_bad_workspace_arguments(arm, kwargs, fragment):
    args = dict(samples=1_000, voxel=0.2, backend="cpu") | kwargs
    refused(lambda: sb.workspace(arm, **args), fragment)


CAPABILITY_BAD = [
    (dict(samples=-1), r"samples=-1"),
    (dict(samples=7.5), r"samples=7\.5"),
    (dict(samples=3), r"samples = 3: a map needs 4"),
    (dict(voxel=float("nan")), r"voxel=nan"),
    (dict(voxel=-0.1), r"voxel = -0\.1"),
    (dict(tolerance=float("nan")), r"tolerance=nan"),
    (dict(tolerance=0), r"tolerance = 0: a change of D"),
    (dict(max_samples=-1), r"max_samples=-1"),
    (dict(max_samples=100), r"max_samples = 100"),
    (dict(orientations=3), r"orientations=3: give a str"),
    (dict(orientations="lots"), r"orientations"),
    (dict(seed=1.5), r"seed=1\.5"),
]


@pytest.mark.parametrize("kwargs, fragment", CAPABILITY_BAD)
def test_bad_capability_arguments(arm, kwargs, fragment):
    args = dict(samples=1_000, voxel=0.2, backend="cpu") | kwargs
    refused(lambda: sb.capability(arm, **args), fragment)


def test_the_studies_take_only_a_robot():
    refused(lambda: sb.workspace("panda", samples=100), r"^robot='panda': give a screwbatch.Robot")
    refused(lambda: sb.capability(None, samples=100), r"^robot=None")


def test_a_grid_too_large_for_memory_is_refused_by_name():
    """A millimetre grid around the Panda is some 10¹⁰ voxels: refused by the library's memory
    check, naming the voxel size, before anything is allocated. In a child process, under a
    limit on its address space, so that a grid allocated after all fails there and not here."""
    code = """
        import resource, screwbatch as sb
        resource.setrlimit(resource.RLIMIT_AS, (8 << 30, 8 << 30))
        try:
            sb.workspace(sb.Robot("panda"), samples=1000, voxel=1e-3, backend="cpu")
            print("ran")
        except (ValueError, MemoryError) as e:
            print(type(e).__name__, e)
    """
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.startswith(("ValueError", "MemoryError")) and "voxel" in out.stdout, out.stdout


# --- Ctrl-C ---------------------------------------------------------------------------------------


def far_targets():
    """Targets 5 m from the Panda: no seed converges, so every seed runs every iteration."""
    return "T = np.tile(arm.home, (20_000, 1, 1)); T[:, 0, 3] += 5.0"


# The CPU backends share each study's loop and IK's blocks; the reference's chunks are the
# slowest, the fast path's blocks the largest.
INTERRUPTED = {
    "workspace on the reference": "sb.workspace(arm, samples=10**8, backend='cpu-ref')",
    "capability on the fast path": "sb.capability(arm, samples=10**8, backend='cpu')",
    "ik on the fast path": f"{far_targets()}; arm.ik(T, seeds=64, backend='cpu')",
    # A few uniform samples, then rounds of refinement for minutes.
    "a refined workspace": "sb.workspace(arm, samples=4_000, backend='cpu-ref', max_samples=10**8, "
                           "tolerance=1e-9)",
    # The call raises what the signal's Python handler raised, whatever it is.
    "a handler of its own": "signal.signal(signal.SIGINT, stop); sb.workspace(arm, samples=10**8, backend='cpu')",
}
# Each after a small call of its own, that compiles its kernel: a software adapter's compiler
# takes seconds, and is not interrupted.
GPU = {
    "workspace on the GPU": "sb.workspace(arm, samples=10**8, backend=gpu)",
    "capability on the GPU": "sb.capability(arm, samples=10**8, backend=gpu)",
}
WARM_UP = {
    "workspace on the GPU": "sb.workspace(arm, samples=1000, voxel=0.2, backend=gpu, refine=False)",
    "capability on the GPU": "sb.capability(arm, samples=1000, max_samples=1000, voxel=0.2, backend=gpu)",
}

CHILD = """
import os, signal, sys, time
import numpy as np, screwbatch as sb
# A parent may have left SIGINT ignored (a background job), and Python then keeps it so.
signal.signal(signal.SIGINT, signal.default_int_handler)
arm = sb.Robot("panda")
gpu = sb.Gpu(fallback=not os.environ.get("SCREWBATCH_TEST_ADAPTER"),
             adapter=os.environ.get("SCREWBATCH_TEST_ADAPTER") or None) if {gpu} else None
{warm_up}
print("ready", flush=True)
sys.stdin.readline()
class Stop(Exception):
    pass
def stop(signum, frame):
    raise Stop(signum)
try:
    {call}
    print("finished", flush=True)
except KeyboardInterrupt:
    print("interrupted", flush=True)
except Stop as e:
    print("stopped by", e, flush=True)
"""


def test_ctrl_c_stops_long_calls_within_a_second_or_so():
    """Each long call in a child process of its own, all at once; SIGINT two seconds into the
    calls, and each must end by KeyboardInterrupt within a few seconds (a second or so, alone on
    a machine: the blocks of work and the signals' checks are a tenth of one; the children share
    this machine's cores here). The GPU's IK runs in the blocks of the CPU's."""
    cases = dict(INTERRUPTED)
    if gpu_or_none() is not None:
        cases.update(GPU)
    children = {}
    for name, call in cases.items():
        code = CHILD.format(call=call, gpu=name in GPU, warm_up=WARM_UP.get(name, ""))
        children[name] = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE,
                                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # Every child ready (imported, its kernel compiled) before any starts its long call.
        for name, p in children.items():
            line = p.stdout.readline().strip()
            assert line == "ready", f"{name}: {line!r} {p.stderr.read()[-2000:]}"
        for p in children.values():
            p.stdin.write("go\n")
            p.stdin.flush()
        started = time.monotonic()
        time.sleep(2.0)
        for p in children.values():
            p.send_signal(signal.SIGINT)
        late = {}
        for name, p in children.items():
            out, err = p.communicate(timeout=max(1.0, started + 2.0 + 8.0 - time.monotonic()))
            late[name] = time.monotonic() - started - 2.0
            want = f"stopped by {int(signal.SIGINT)}" if name == "a handler of its own" else "interrupted"
            assert out.strip() == want, f"{name}: {out!r} {err[-2000:]}"
        print({k: round(v, 2) for k, v in late.items()})
        assert max(late.values()) < 5.0, late
    finally:
        for p in children.values():
            if p.poll() is None:
                p.kill()
                p.wait()


# --- long batches in blocks -----------------------------------------------------------------------


def test_a_large_batch_in_blocks_is_the_batch_and_names_its_rows(arm):
    """A batch past the first block (16,384 rows) runs in blocks between which Ctrl-C is heard:
    the same results as its parts, and an error in a later block names the batch's row."""
    q = configurations(arm, 40_000, seed=3)
    T = arm.fk(q)
    parts = np.concatenate([arm.fk(q[k:k + 10_000]) for k in range(0, 40_000, 10_000)])
    assert np.array_equal(T, parts)
    t, j = arm.fk(q, jacobian="world-aligned")
    assert np.array_equal(t, T) and np.array_equal(j[30_000:], arm.fk(q[30_000:], jacobian="world-aligned")[1])
    tau = arm.rnea(q, 0.5 * q)
    assert np.array_equal(tau[25_000:], arm.rnea(q[25_000:], 0.5 * q[25_000:]))
    m = arm.crba(q[:20_000])
    assert m.shape == (20_000, 7, 7) and np.array_equal(m[-1], arm.crba(q[19_999]))
    bad = q.copy()
    bad[33_333, 2] = np.nan
    refused(lambda: arm.fk(bad), r"q: row 33333, joint 'panda_joint3'")
    refused(lambda: arm.rnea(q, bad), r"qd: row 33333, joint 'panda_joint3'")
    refused(lambda: arm.rnea(q, q[:-1]), r"qd: 39999 rows, but q has 40000")

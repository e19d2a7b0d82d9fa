"""Whole trees and floating bases from Python: against Pinocchio 4.1's numbers committed in
tests/data/trees/ (the Rust tests hold the same, in tests/trees.rs), and against the command
line's files for the same inputs.

Tolerance: both are f64 over the same tree, so they differ by rounding alone; 1e-9 relative to
each result's largest entry (and 1), as tests/trees.rs states.
"""

import json
import pathlib
import subprocess

import numpy as np
import pytest

import screwbatch as sb
from gpu import gpu_or_skip, has_f64

ROOT = pathlib.Path(__file__).resolve().parents[2]
FIXTURES = sorted((ROOT / "tests" / "data" / "trees").glob("*.json"))
SOLO = ROOT / "tests" / "data" / "urdf" / "solo12.urdf"


def close(got, want, what):
    got, want = np.asarray(got), np.asarray(want)
    assert got.shape == want.shape, (what, got.shape, want.shape)
    scale = max(1.0, float(np.abs(want).max()))
    assert float(np.abs(got - want).max()) <= 1e-9 * scale, what


def load(fixture):
    fx = json.loads(fixture.read_text())
    return fx, sb.Robot.from_urdf(ROOT / fx["urdf"], base=fx["base"])


def test_there_are_fixtures():
    assert len(FIXTURES) >= 6, FIXTURES


@pytest.mark.parametrize("fixture", FIXTURES, ids=lambda p: p.stem)
def test_frames_jacobians_and_dynamics_match_pinocchio(fixture):
    fx, robot = load(fixture)
    assert (robot.nq, robot.nv) == (fx["nq"], fx["nv"])
    assert robot.frames == [f["name"] for f in fx["frames"]]
    chosen = fx["jacobian_frames"]
    for s in fx["samples"]:
        q, v, a = (np.array(s[k]) for k in ("q", "v", "a"))
        poses = robot.fk(q, frames="all")
        close(poses.reshape(len(robot.frames), 16), s["poses"], "poses")
        for frame, key in (("space", "world"), ("body", "local"), ("world-aligned", "local_world_aligned")):
            j = robot.jacobian(q, frames=chosen, frame=frame)
            close(j.reshape(len(chosen), -1), s["jacobians"][key], f"{key} Jacobians")
        fext = np.zeros((len(robot.frames), 6))
        for f in s["fext"]:
            fext[robot.frames.index(f["link"])] = f["wrench"]
        # External wrenches run the whole tree, whatever the robot is loaded as.
        close(robot.rnea(q, v, a, fext=fext), s["rnea_fext"], "rnea with fext")
        close(robot.rnea(q, v, a, fext=np.zeros_like(fext)), s["rnea"], "rnea")
        want = s["aba"] if s["aba"] is not None else s["aba_via_crba"]
        close(robot.aba(q, v, np.array(s["aba_tau"]), fext=np.zeros_like(fext)), want, "aba")
        if robot.is_tree:
            close(robot.crba(q).reshape(-1), s["crba"], "crba")
            close(robot.rnea(q, v, a), s["rnea"], "rnea of a whole tree")


def test_a_free_base_and_its_configuration_space():
    robot = sb.Robot.from_urdf(SOLO, base="free")
    assert robot.is_tree and (robot.nq, robot.nv) == (19, 18)
    assert robot.q_names[:7] == [f"root_joint.{c}" for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]
    assert robot.v_names[3] == "root_joint.vx" and robot.tree_base == "free"
    assert robot.neutral()[:7].tolist() == [0, 0, 0, 1, 0, 0, 0]
    q0, q1 = robot.random(4, seed=3), robot.random(4, seed=4)
    assert np.array_equal(q0, robot.random(4, seed=3)) and not np.array_equal(q0, q1)
    back = robot.integrate(q0, robot.difference(q0, q1))
    close(robot.fk(back, frames="all"), robot.fk(q1, frames="all"), "integrate(q0, q1 ⊖ q0)")
    # The body Jacobian is the derivative of a frame's pose along integrate.
    v, eps = np.sin(np.arange(robot.nv)), 1e-6
    h = lambda q: robot.fk(q, frames="FL_FOOT")[0]
    ahead, behind = h(robot.integrate(q0[0], v, eps)), h(robot.integrate(q0[0], v, -eps))
    d = (ahead - behind) / (2 * eps)
    twist = np.linalg.inv(h(q0[0])) @ d
    j = robot.jacobian(q0[0], frames="FL_FOOT", frame="body")[0]
    w = j @ v
    assert np.allclose([twist[2, 1], twist[0, 2], twist[1, 0]], w[:3], atol=1e-6)
    assert np.allclose(twist[:3, 3], w[3:], atol=1e-6)


def test_bad_tree_inputs_are_named():
    robot = sb.Robot.from_urdf(SOLO, base="free")
    q = robot.random(3, seed=1)
    q[2, 3] *= 1.1
    with pytest.raises(ValueError, match=r"row 2, joint 'root_joint': its quaternion"):
        robot.fk(q, frames="all")
    with pytest.raises(ValueError, match="'FL_TOE' is not a link of 'solo'"):
        robot.fk(robot.neutral(), frames="FL_TOE")
    with pytest.raises(ValueError, match=r"fext: shape \(16, 6\), expected \(N, 17, 6\)"):
        robot.rnea(robot.neutral(), fext=np.zeros((16, 6)))
    with pytest.raises(ValueError, match="is a whole tree on a free base"):
        robot.fk(robot.neutral())
    with pytest.raises(ValueError, match="a tip names a chain on a fixed base"):
        sb.Robot("panda", tip="panda_hand", base="free")
    with pytest.raises(ValueError, match="base='floating'"):
        sb.Robot("panda", base="floating")
    with pytest.raises(ValueError, match="backend='gpus'"):
        robot.rnea(robot.neutral(), backend="gpus")


def test_float32_on_cpu_runs_the_fast_path():
    """A float32 batch (or precision='f32') on backend='cpu' runs the f32 SIMD kernels and comes
    back in float32, within the fast path's tolerances of the f64 reference (tests/trees.rs:
    1e-5 of each result's scale; ABA in torque space there, here within 1e-3 of its scale)."""
    robot = sb.Robot.from_urdf(SOLO, base="free")
    assert robot.backend("cpu", dtype=np.float32).startswith("cpu (f32")
    assert robot.backend("cpu").startswith("cpu-ref")
    q = robot.random(20, seed=6)
    for name, call in [
        ("fk", lambda q, **k: robot.fk(q, frames="all", **k)),
        ("jacobian", lambda q, **k: robot.jacobian(q, frames="all", frame="body", **k)),
        ("rnea", lambda q, **k: robot.rnea(q, np.ones((20, robot.nv), q.dtype), **k)),
        ("crba", lambda q, **k: robot.crba(q, **k)),
    ]:
        want = call(q)
        got = call(q.astype(np.float32))
        assert got.dtype == np.float32 and want.dtype == np.float64, name
        scale = max(1.0, float(np.abs(want).max()))
        assert float(np.abs(got - want).max()) <= 1e-5 * scale, name
        assert np.array_equal(call(q, precision="f32"), got), name


def test_the_package_matches_the_command_line(tmp_path):
    robot = sb.Robot.from_urdf(SOLO, base="free")
    q = robot.random(5, seed=2)
    np.save(tmp_path / "q.npy", q)
    bin_ = ROOT / "target" / "debug" / "screwbatch"
    if not bin_.exists():
        pytest.skip(f"SKIPPED: {bin_} is not built (cargo build)")
    subprocess.run([bin_, "fk", "--robot", SOLO, "--base", "free", "--q", tmp_path / "q.npy", "--frames", "all",
                    "--out", tmp_path / "p.npy"], check=True)
    subprocess.run([bin_, "dynamics", "--robot", SOLO, "--base", "free", "--q", tmp_path / "q.npy", "--algo", "crba",
                    "--out", tmp_path / "m.npy"], check=True)
    assert np.array_equal(np.load(tmp_path / "p.npy"), robot.fk(q, frames="all"))
    assert np.array_equal(np.load(tmp_path / "m.npy"), robot.crba(q))


def test_ik_of_several_frames_solves_them_together():
    robot = sb.Robot.from_urdf(SOLO, base="free")
    feet = ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]
    goal = robot.random(4, seed=8)
    targets = robot.fk(goal, frames=feet)
    q, status = robot.ik(targets, seeds=8, frames=feet, weights=[(1, 0)] * 4)
    assert q.shape == (4, robot.nq) and status["converged"].all()
    close(robot.fk(q, frames=feet)[..., :3, 3], targets[..., :3, 3], "the feet's positions")
    one, s1 = robot.ik(targets[2], seeds=8, frames=feet, weights=[(1, 0)] * 4)
    assert one.shape == (robot.nq,) and bool(s1["converged"])
    with pytest.raises(ValueError, match=r"targets: shape \[4, 4, 4, 4\], expected \(N, 2, 4, 4\)"):
        robot.ik(targets, frames=feet[:2])
    with pytest.raises(ValueError, match="is a whole tree: name the frames"):
        robot.ik(targets)


def test_the_trees_guide_example_runs_as_written():
    """docs/trees.md's Python example, executed: its names and arguments exist, and its
    comments' shapes hold."""
    text = (ROOT / "docs" / "trees.md").read_text()
    blocks = [b.split("```")[0] for b in text.split("```python\n")[1:]]
    assert len(blocks) == 1, "one Python example in docs/trees.md"
    ns = {}
    exec(blocks[0], ns)
    robot = ns["robot"]
    assert ns["q"].shape == (100, robot.nq)
    assert ns["poses"].shape == (100, len(robot.frames), 4, 4)
    assert ns["J"].shape == (100, 1, 6, robot.nv) and ns["tau"].shape == (100, robot.nv)


def test_the_gpu_runs_a_whole_tree():
    """backend=Gpu runs a whole tree's kernels on the GPU (lavapipe in CI), in f32 for float32
    input (or precision='f32'), and the result comes back in float32, within the f32 tolerances
    of the f64 reference (tests/common/trees.rs: 1e-5 of each result's scale); in f64 where the
    adapter has it, within 1e-9."""
    gpu = gpu_or_skip()
    robot = sb.Robot.from_urdf(SOLO, base="free")
    assert robot.backend(gpu, dtype=np.float32).startswith("gpu (f32")
    q = robot.random(70, seed=8)
    fext = np.sin(np.arange(70 * 17 * 6)).reshape(70, 17, 6)
    calls = [
        ("fk", lambda q, **k: robot.fk(q, frames="all", **k)),
        ("jacobian", lambda q, **k: robot.jacobian(q, frames="all", frame="world-aligned", **k)),
        ("rnea", lambda q, **k: robot.rnea(q, np.ones((70, robot.nv), q.dtype), fext=fext, **k)),
        ("crba", lambda q, **k: robot.crba(q, **k)),
    ]
    precisions = [("f32", 1e-5)] + ([("f64", 1e-9)] if has_f64(gpu) else [])
    for name, call in calls:
        want = call(q)
        scale = max(1.0, float(np.abs(want).max()))
        for precision, tol in precisions:
            got = call(q, backend=gpu, precision=precision)
            assert got.dtype == (np.float32 if precision == "f32" else np.float64), name
            assert float(np.abs(got - want).max()) <= tol * scale, (name, precision)
        assert call(q.astype(np.float32), backend=gpu).dtype == np.float32, name

"""Base placement from Python: ``sb.place`` on a map's folder and on ``sb.capability``'s dict
gives the command line's scores, the true base of tasks made by forward kinematics reaches them
all, and bad inputs are named."""

import json

import numpy as np
import pytest

import screwbatch as sb
from test_front_ends import screwbatch


@pytest.fixture(scope="module")
def ur5e_map(tmp_path_factory):
    """A small UR5e map written by the command line, and the same study run from Python."""
    folder = tmp_path_factory.mktemp("map") / "cap"
    args = ("--samples", 200_000, "--max-samples", 200_000, "--voxel", 0.1, "--orientations", "48x8")
    run = screwbatch("capability", "--robot", "ur5e", *args, "--backend", "cpu", "--quiet", "--out", folder)
    assert run.returncode == 0, run.stderr
    m = sb.capability(sb.Robot("ur5e"), samples=200_000, max_samples=200_000, voxel=0.1, orientations="48x8",
                      backend="cpu")
    return folder, m


def tasks_from(base, n=80, seed=3):
    arm = sb.Robot("ur5e")
    q = np.random.default_rng(seed).uniform(-3, 3, (n, 6))
    return base @ arm.fk(q)


def planar(x, y, yaw):
    b = np.eye(4)
    b[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
    b[:2, 3] = (x, y)
    return b


def test_python_places_as_the_command_line(ur5e_map, tmp_path):
    folder, m = ur5e_map
    tasks = tasks_from(planar(0.8, -0.3, 0.4))
    np.save(tmp_path / "T.npy", tasks)
    out = tmp_path / "placed"
    run = screwbatch("place", "--map", folder, "--tasks", tmp_path / "T.npy", "--yaws", 5, "--step", 0.15,
                     "--backend", "cpu", "--quiet", "--out", out)
    assert run.returncode == 0, run.stderr
    cli = np.load(out / "scores.npy")
    for source in (str(folder), folder, m):
        p = sb.place(source, tasks, yaws=5, step=0.15, backend="cpu")
        assert p["columns"] == ["x", "y", "yaw", "reachable", "mean_index", "min_index"]
        np.testing.assert_array_equal(p["scores"], cli)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["kind"] == "placement" and summary["robot"] == "ur5e"
    assert [b["candidate"] for b in summary["best"]] == p["best"]
    assert p["summary"]["best"] == summary["best"]
    nx, ny = summary["candidate_grid"]["dims"]
    assert p["best_over_yaw"].shape == (ny, nx)
    assert p["best_over_yaw"].max() == cli[:, 3].max()
    np.testing.assert_array_equal(p["candidates"], np.load(out / "candidates.npy"))


def test_the_true_base_reaches_every_task_and_the_backends_agree(ur5e_map):
    _, m = ur5e_map
    arm = sb.Robot("ur5e")
    # Tasks that the map's own samples reached: the tips of configurations whose cells are set,
    # as seen from the true base.
    q = np.random.default_rng(5).uniform(-3, 3, (400, 6))
    tips = arm.fk(q)
    true = planar(1.2, 0.7, -0.9)
    reached = sb.place(m, tips, candidates=np.eye(4)[None], backend="cpu-ref")
    assert reached["scores"][0, 3] > 0.5
    far = planar(11.2, 0.7, -0.9)
    candidates = np.stack([true, planar(1.7, 0.7, -0.9), far])
    scores = {b: sb.place(m, true @ tips, candidates=candidates, backend=b)["scores"] for b in ("cpu-ref", "cpu")}
    # From the true base the tasks are where the map was read from the origin: the same fraction.
    assert abs(scores["cpu-ref"][0, 3] - reached["scores"][0, 3]) < 1e-9
    assert scores["cpu-ref"][1, 3] < scores["cpu-ref"][0, 3]
    np.testing.assert_array_equal(scores["cpu-ref"][2, 3:], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(scores["cpu"], scores["cpu-ref"], atol=0.01)


def test_a_workspace_study_adds_the_manipulability_column(ur5e_map, tmp_path):
    folder, m = ur5e_map
    ws = tmp_path / "ws"
    run = screwbatch("workspace", "--robot", "ur5e", "--samples", 20_000, "--voxel", 0.1, "--no-refine",
                     "--backend", "cpu", "--quiet", "--out", ws)
    assert run.returncode == 0, run.stderr
    tasks = tasks_from(planar(0.8, -0.3, 0.4), n=20)
    np.save(tmp_path / "T.npy", tasks)
    run = screwbatch("place", "--map", folder, "--tasks", tmp_path / "T.npy", "--step", 0.3, "--yaws", 3,
                     "--backend", "cpu", "--workspace", ws, "--quiet", "--out", tmp_path / "placed")
    assert run.returncode == 0, run.stderr
    study = sb.workspace(sb.Robot("ur5e"), samples=20_000, voxel=0.1, refine=False, backend="cpu")
    for w in (ws, study):
        p = sb.place(folder, tasks, step=0.3, yaws=3, backend="cpu", workspace=w)
        assert p["columns"][-1] == "mean_manipulability" and p["scores"].shape[1] == 7
        np.testing.assert_array_equal(p["scores"], np.load(tmp_path / "placed" / "scores.npy"))


def test_verified_by_ik_as_on_the_command_line(ur5e_map, tmp_path):
    folder, m = ur5e_map
    tasks = tasks_from(planar(0.8, -0.3, 0.4), n=12)
    np.save(tmp_path / "T.npy", tasks)
    out = tmp_path / "verified"
    run = screwbatch("place", "--map", folder, "--tasks", tmp_path / "T.npy", "--yaws", 3, "--step", 0.3,
                     "--backend", "cpu", "--verify", 2, "--seeds", 8, "--quiet", "--out", out)
    assert run.returncode == 0, run.stderr
    p = sb.place(folder, tasks, yaws=3, step=0.3, backend="cpu", verify=2, seeds=8)
    assert p["summary"]["verified"] == json.loads((out / "summary.json").read_text())["verified"]
    np.testing.assert_array_equal(p["ik_solutions"], np.load(out / "ik_solutions.npy"))
    assert p["ik_solved"].shape == (2, 12)
    v = p["summary"]["verified"]
    assert v["both"] + v["map_only"] + v["ik_only"] + v["neither"] == 24
    # A solved task's solution reaches it from its candidate.
    arm = sb.Robot("ur5e")
    k, j = map(int, np.argwhere(p["ik_solved"] == 1)[0])
    reached = p["candidates"][p["best"][k]] @ arm.fk(p["ik_solutions"][k, j])
    assert np.abs(reached[:3, 3] - tasks[j][:3, 3]).max() < 1e-3


@pytest.mark.parametrize(
    "call, said",
    [
        (lambda m: sb.place(m, np.zeros((3, 4, 4))), "tasks: pose 0"),
        (lambda m: sb.place(m, np.eye(4)[None], candidates=np.zeros((0, 4, 4))), "no candidate bases"),
        (lambda m: sb.place(m, np.zeros((0, 4, 4))), "no task poses"),
        (lambda m: sb.place(m, np.eye(4)[None], area=(1, 0, 0, 1)), "area"),
        (lambda m: sb.place(m, np.eye(4)[None], yaws=0), "yaws"),
        (lambda m: sb.place({"summary": {}}, np.eye(4)[None]), "not the dict of capability()"),
        (lambda m: sb.place({**m, "summary": {"kind": "placement"}}, np.eye(4)[None]), "a base placement's summary"),
        (lambda m: sb.place(42, np.eye(4)[None]), "give a capability map's folder"),
        (lambda m: sb.place(m, np.eye(4)[None], verify=1, robot=sb.Robot("panda")), "the map is of ur5e"),
        (lambda m: sb.place(m, np.eye(4)[None], verify=1, tolerance=(0, 1)), "tolerance = 0"),
        (lambda m: sb.place(m, np.eye(4)[None], workspace={"summary": {}}), "not the dict of workspace"),
        (lambda m: sb.place(m, np.eye(4)[None], workspace=sb.workspace(sb.Robot("panda"), samples=2_000, voxel=0.3,
                                                                      refine=False, backend="cpu")),
         "a study of panda to panda_hand, and the map is of ur5e"),
    ],
)
def test_bad_placements_are_named(ur5e_map, call, said):
    _, m = ur5e_map
    with pytest.raises(ValueError, match=said):
        call(m)

"""The 3D view from Python: ``sb.view`` of a folder is the page that ``screwbatch view`` writes,
and of a study's result the same page as of its folder; Jupyter shows it inline. The page itself
is checked in a real browser by tests/view.rs."""

import numpy as np
import pytest

import screwbatch as sb
from test_front_ends import screwbatch


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    root = tmp_path_factory.mktemp("views")
    args = ("--robot", "ur5e", "--samples", 50_000, "--max-samples", 50_000, "--voxel", 0.1, "--orientations",
            "48x8", "--backend", "cpu", "--quiet")
    run = screwbatch("capability", *args, "--out", root / "map")
    assert run.returncode == 0, run.stderr
    return root


def test_the_page_of_a_folder_and_of_a_result_is_the_command_lines(folders):
    run = screwbatch("view", folders / "map")
    assert run.returncode == 0, run.stderr
    written = (folders / "map" / "view.html").read_text(encoding="utf-8")
    assert sb.view(folders / "map") == written
    m = sb.capability(sb.Robot("ur5e"), samples=50_000, max_samples=50_000, voxel=0.1, orientations="48x8",
                      backend="cpu")
    assert sb.view(m) == written
    page = sb.view(m)
    assert isinstance(page, sb.View) and "srcdoc=" in page._repr_html_()


def test_a_placement_result_and_its_folder_give_one_page(folders, tmp_path):
    arm = sb.Robot("ur5e")
    tasks = arm.fk(np.random.default_rng(2).uniform(-3, 3, (20, 6)))
    np.save(tmp_path / "T.npy", tasks)
    run = screwbatch("place", "--map", folders / "map", "--tasks", tmp_path / "T.npy", "--step", 0.3, "--yaws", 4,
                     "--backend", "cpu", "--quiet", "--out", tmp_path / "placed")
    assert run.returncode == 0, run.stderr
    p = sb.place(folders / "map", tasks, step=0.3, yaws=4, backend="cpu")
    assert sb.view(p) == sb.view(tmp_path / "placed")
    # With a workspace study's seventh column, the same page.
    ws = sb.workspace(sb.Robot("ur5e"), samples=5_000, voxel=0.2, refine=False, backend="cpu")
    assert sb.view(sb.place(folders / "map", tasks, step=0.3, yaws=4, backend="cpu", workspace=ws)) == sb.view(p)


def test_what_is_not_a_study_is_refused(tmp_path):
    with pytest.raises(ValueError, match="not a folder"):
        sb.view(tmp_path / "missing")
    with pytest.raises(ValueError, match="give a study's folder or the dict"):
        sb.view([1, 2])
    with pytest.raises(ValueError, match="not the dict of"):
        sb.view({"summary": {}})

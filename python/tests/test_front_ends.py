"""The package and the command line are two front ends of one library: a shard that one merge
refuses, the other refuses for the same reason (the library's one check of a merge), and the
package's defaults and names are the library's (which the command line takes too).

The command line is the one `cargo build` (or `cargo test`) left in target/debug, or the one
SCREWBATCH_BIN names."""

import ast
import inspect
import json
import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import screwbatch as sb
from screwbatch import _screwbatch

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cli():
    path = pathlib.Path(os.environ.get("SCREWBATCH_BIN") or ROOT / "target" / "debug" / "screwbatch")
    if not path.exists():
        if os.environ.get("CI") == "true":
            pytest.fail(f"CI=true and no {path}: cargo test builds it first", pytrace=False)
        pytest.skip(f"no {path}: build the command line (cargo build) or name it in SCREWBATCH_BIN")
    return str(path)


def screwbatch(*args):
    return subprocess.run([cli(), *map(str, args)], capture_output=True, text=True, timeout=600)


def read_part(folder):
    """A shard's folder, as the command line wrote it, as Python's dict of it."""
    part = {"summary": json.loads((folder / "summary.json").read_text())}
    for key, file in (("voxels", "voxels.npy"), ("voxel_sums", "voxel_sums.npy"), ("histogram", "histogram.npy")):
        part[key] = np.load(folder / file)
    return part


@pytest.fixture(scope="module")
def shards(tmp_path_factory):
    """Shards 1/2 and 2/2 of one uniform study, written by the command line."""
    out = tmp_path_factory.mktemp("shards")
    for k in (1, 2):
        run = screwbatch("workspace", "--robot", "ur5e", "--samples", 4000, "--voxel", 0.2, "--backend", "cpu",
                         "--no-refine", "--quiet", "--shard", f"{k}/2", "--out", out / f"shard{k}")
        assert run.returncode == 0, run.stderr
    return out


def test_the_command_lines_shards_merge_in_python_as_on_the_command_line(shards, tmp_path):
    parts = [read_part(shards / f"shard{k}") for k in (2, 1)]
    merged = sb.merge_workspace(parts)
    run = screwbatch("merge", "--out", tmp_path / "merged", shards / "shard2", shards / "shard1")
    assert run.returncode == 0, run.stderr
    for key, file in (("voxels", "voxels.npy"), ("voxel_sums", "voxel_sums.npy"), ("histogram", "histogram.npy")):
        assert np.array_equal(merged[key], np.load(tmp_path / "merged" / file), equal_nan=True), key
    written = json.loads((tmp_path / "merged" / "summary.json").read_text())
    for key, value in merged["summary"].items():
        if key != "merged_from":
            assert written[key] == value, key
    # The command line lists the folders too; the rest of each shard's entry is the same.
    listed = [{k: v for k, v in m.items() if k != "folder"} for m in written["merged_from"]]
    assert listed == merged["summary"]["merged_from"]


# Each edit of shard 2's summary makes it another study's shard, or one with another range.
EDITS = {
    "seed": lambda s: s.update(seed=s["seed"] + 1),
    "histogram_max": lambda s: s["manipulability"].update(histogram_max=2 * s["manipulability"]["histogram_max"]),
    "sigma_min_below": lambda s: s["near_singular"].update(sigma_min_below=0.5),
    "dof": lambda s: s.update(dof=5),
    "shard.end": lambda s: s["shard"].update(end=s["shard"]["end"] + 1),
    "shard.index": lambda s: s["shard"].update(index=1),
}


@pytest.mark.parametrize("edit", EDITS)
def test_the_command_line_and_python_refuse_the_same_shard_for_the_same_reason(shards, tmp_path, edit):
    first, other = shards / "shard1", tmp_path / "other"
    shutil.copytree(shards / "shard2", other)
    summary = json.loads((other / "summary.json").read_text())
    EDITS[edit](summary)
    (other / "summary.json").write_text(json.dumps(summary))
    with pytest.raises(ValueError) as refused:
        sb.merge_workspace([read_part(first), read_part(other)])
    said = str(refused.value)
    assert said.startswith("part 1: "), said
    run = screwbatch("merge", "--out", tmp_path / "merged", first, other)
    assert run.returncode != 0 and not (tmp_path / "merged").exists(), run.stdout
    # The same words, the parts named as each front end names them: Python by their place in the
    # list, the command line by their folders (where the shard is, its summary).
    want = said.replace("part 1: ", f"{other}/summary.json: ", 1).replace("part 0's", f"{first}'s")
    assert run.stderr.strip() == f"error: {want}", (run.stderr, said)


def test_the_packages_defaults_are_the_librarys():
    """The signatures take the library's defaults (`DEFAULTS`), and the type stub says the same."""
    d = _screwbatch.DEFAULTS
    defaults = lambda f: {k: p.default for k, p in inspect.signature(f).parameters.items()}  # noqa: E731
    ws, cap, ik = defaults(sb.workspace), defaults(sb.capability), defaults(sb.Robot.ik)
    for key in ("samples", "voxel", "seed", "sampler", "sigma_threshold", "tolerance"):
        assert ws[key] == d["workspace"][key], key
    for key in ("samples", "voxel", "orientations", "tolerance", "seed"):
        assert cap[key] == d["capability"][key], key
    assert (ik["seeds"], ik["seed"]) == (d["ik"]["seeds"], d["ik"]["seed"])
    assert defaults(sb.Robot.rnea)["gravity"] == tuple(d["gravity"]) == (0.0, 0.0, -9.81)
    # The stub restates them for type checkers, which read no module: they must agree.
    stub = ast.parse((ROOT / "python" / "screwbatch" / "__init__.pyi").read_text())
    stated = {}
    for node in ast.walk(stub):
        if isinstance(node, ast.FunctionDef):
            args = node.args.args + node.args.kwonlyargs
            values = [None] * (len(node.args.args) - len(node.args.defaults)) + node.args.defaults
            values += node.args.kw_defaults
            for a, v in zip(args, values):
                if v is not None:
                    try:
                        stated[(node.name, a.arg)] = ast.literal_eval(v)
                    except ValueError:
                        pass
    for name, given in (("workspace", ws), ("capability", cap), ("ik", ik), ("rnea", defaults(sb.Robot.rnea))):
        for key, value in given.items():
            if (name, key) in stated:
                assert stated[(name, key)] == value, (name, key)


@pytest.mark.parametrize("call, said", [
    (lambda arm: arm.fk(np.zeros(7), backend="cuda"), "backend='cuda': the backends are 'cpu-ref', 'cpu' and 'gpu'"),
    (lambda arm: arm.fk(np.zeros(7), jacobian="tool"),
     "jacobian='tool': the frames are 'space', 'body' and 'world-aligned'"),
    (lambda arm: arm.fk(np.zeros(7), precision="f16"),
     "precision='f16': the precisions are 'f32' and 'f64', or None (the input's dtype)"),
    (lambda arm: sb.workspace(arm, samples=10, sampler="grid"),
     "sampler='grid': the samplers are 'random' and 'sobol'"),
])
def test_names_are_refused_naming_the_argument_and_the_librarys_values(call, said):
    with pytest.raises(ValueError) as refused:
        call(sb.Robot("panda"))
    assert str(refused.value) == said


def test_the_command_line_lists_the_librarys_names():
    run = screwbatch("workspace", "--sampler", "grid")
    assert run.returncode != 0 and "[possible values: random, sobol]" in run.stderr, run.stderr
    run = screwbatch("fk", "--q", "q.npy", "--out", "o.npy", "--backend", "cuda")
    assert "[possible values: cpu-ref, cpu, gpu]" in run.stderr, run.stderr

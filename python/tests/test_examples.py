"""The programs of python/examples/, run as a reader runs them: each in its own interpreter (this
one), exiting 0 and printing what its docstring says. With ``--gpu`` each adds the GPU where an
adapter opens and says so where none does; under CI=true (lavapipe installed) it must open one.
"""

import os
import pathlib
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"

# What each example prints on the CPU backends: a line per check it makes.
EXPECTED = {
    "fk_jacobian.py": ["10000 configurations of the panda", "cpu-ref (f64 reference",
                       "the reference the others are held to", "poses within", "Jacobians within"],
    "dynamics.py": ["5000 states of the panda", "cpu-ref (f64 reference", "cpu (f32",
                    "M qdd + bias against RNEA's tau", "ABA(RNEA(qdd)) against qdd"],
    "workspace.py": ["20000 samples of the ur5e on cpu", "reachable volume: 3.539 m³ in 3539 voxels",
                     "manipulability: median", "near-singular", "voxel table: 3539 rows"],
}


def run(name, *args):
    done = subprocess.run([sys.executable, str(EXAMPLES / name), *args], capture_output=True, text=True,
                          timeout=300, cwd=EXAMPLES.parent)
    assert done.returncode == 0, f"{name} {' '.join(args)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    return done.stdout


def test_every_example_is_tested():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example_runs_on_the_cpu(name):
    out = run(name)
    for line in EXPECTED[name]:
        assert line in out, f"{name}: {line!r} not in its output:\n{out}"
    assert "gpu" not in out


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example_runs_with_a_gpu_or_says_why_not(name):
    out = run(name, "--gpu")
    opened = "gpu (" in out or " on gpu " in out
    if os.environ.get("CI") == "true":
        assert opened, f"{name} --gpu: no GPU under CI=true:\n{out}"
    # The workspace study falls back with a warning (on stderr); the others print why.
    assert opened or "no GPU" in out or " on cpu " in out, out

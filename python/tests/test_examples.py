"""The programs of python/examples/, run as a reader runs them: each in its own interpreter (this
one), exiting 0 and printing what its docstring says. With ``--gpu`` each adds the GPU where an
adapter opens (the GPU tests' rule of gpu.py: a missing adapter fails, unless
SCREWBATCH_TEST_SKIP_GPU=1), and says why not where none does.
"""

import os
import pathlib
import subprocess
import sys

import pytest

from gpu import gpu_or_skip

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


def run(name, *args, env=None):
    done = subprocess.run([sys.executable, str(EXAMPLES / name), *args], capture_output=True, text=True,
                          timeout=300, cwd=EXAMPLES.parent, env=env)
    assert done.returncode == 0, f"{name} {' '.join(args)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"
    return done


def test_every_example_is_tested():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example_runs_on_the_cpu(name):
    out = run(name).stdout
    for line in EXPECTED[name]:
        assert line in out, f"{name}: {line!r} not in its output:\n{out}"
    assert "gpu" not in out


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example_runs_on_the_gpu(name):
    gpu_or_skip()
    out = run(name, "--gpu").stdout
    assert "gpu (" in out, f"{name} --gpu did not run on the GPU:\n{out}"


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example_says_why_where_no_gpu_opens(name):
    done = run(name, "--gpu", env=dict(os.environ, WGPU_ADAPTER_NAME="no-such-adapter"))
    # fk_jacobian and dynamics print why and go on; the workspace study falls back with a warning.
    assert "no GPU: no GPU adapter found matching 'no-such-adapter'" in done.stdout or (
        " on cpu " in done.stdout and "no-such-adapter" in done.stderr), done.stdout + done.stderr
    assert "gpu (" not in done.stdout

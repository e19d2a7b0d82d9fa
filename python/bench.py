"""Times the Python package's fk and fk with a Jacobian on a batch, against what a user would
otherwise pick on this machine: Pinocchio's Python loop (``pip install pin``), and our command
line through NPY files. A script, not a test; build the extension with ``--release`` first:

    (cd python && maturin develop --release) && cargo build --release
    python python/bench.py --n 1000000 --backend cpu

Record the figures, with the machine and the date, in BENCHMARKS.md.
"""

import argparse
import json
import os
import pathlib
import shutil
import subprocess
import tempfile
import time

import numpy as np

import screwbatch as sb

ROOT = pathlib.Path(__file__).resolve().parents[1]


def timed(f, repeat=3):
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - start)
    return best


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=1_000_000)
    p.add_argument("--robot", default="panda")
    p.add_argument("--backend", default="cpu", help="cpu-ref, cpu or gpu")
    p.add_argument("--dtype", default="float32", choices=["float32", "float64"])
    p.add_argument("--precision", default=None, choices=["f32", "f64"],
                   help="as the package's precision=; f32 on float64 input is the Rust bench's end-to-end path")
    p.add_argument("--pinocchio-n", type=int, default=100_000, help="configurations for the Python loop")
    args = p.parse_args()

    arm = sb.Robot(args.robot)
    rng = np.random.default_rng(0)
    lo = np.where(np.isfinite(arm.lower), arm.lower, -np.pi)
    hi = np.where(np.isfinite(arm.upper), arm.upper, np.pi)
    q = (lo + (hi - lo) * rng.random((args.n, arm.dof))).astype(args.dtype)
    print(f"{args.robot}, {args.n} configurations ({args.dtype}), "
          f"{arm.backend(args.backend, precision=args.precision, dtype=q.dtype)}")
    rows = []
    t = timed(lambda: arm.fk(q, backend=args.backend, precision=args.precision))
    rows.append(("screwbatch fk", t))
    t = timed(lambda: arm.fk(q, jacobian="world-aligned", backend=args.backend, precision=args.precision))
    rows.append(("screwbatch fk + world-aligned Jacobian", t))

    exe = shutil.which("screwbatch") or ROOT / "target/release/screwbatch"
    if pathlib.Path(exe).exists():
        with tempfile.TemporaryDirectory() as d:
            # The Rust bench on the same batch, in the same run: the binding's overhead is
            # measured against its end-to-end figure.
            jpath = os.path.join(d, "bench.json")
            cmd = [str(exe), "bench", "--robot", args.robot, "--kernels", "fk,jacobian", "--sizes", str(args.n),
                   "--backends", args.backend, "--seconds", "2", "--json", jpath]
            subprocess.run(cmd, check=True, capture_output=True)
            for r in json.load(open(jpath)):
                what = "fk" if r["kernel"] == "fk" else "fk + world-aligned Jacobian"
                rows.append((f"Rust bench {what}, end to end", r["median_s"]))
                if r.get("kernel_median_s"):
                    rows.append((f"Rust bench {what}, kernel only", r["kernel_median_s"]))
            qpath = os.path.join(d, "q.npy")
            np.save(qpath, q)
            for extra, label in [([], "CLI fk via NPY"), (["--jacobian", "world-aligned", "--jacobian-out", os.path.join(d, "j.npy")], "CLI fk + Jacobian via NPY")]:
                cmd = [str(exe), "fk", "--robot", args.robot, "--q", qpath, "--out", os.path.join(d, "t.npy"), "--backend", args.backend, *extra]
                rows.append((label, timed(lambda: subprocess.run(cmd, check=True, capture_output=True), repeat=1)))
    else:
        print("(no release binary: cargo build --release for the CLI figures)")

    try:
        import pinocchio as pin

        model = pin.buildModelFromXML(open(ROOT / f"src/model/robots/{args.robot}.urdf").read())
        data = model.createData()
        frame = model.getFrameId(arm.tip)
        m = min(args.pinocchio_n, args.n)
        # Pinocchio's model holds every joint of the file (the fingers too): place ours in it.
        idx = [model.joints[model.getJointId(name)].idx_q for name in arm.joint_names]
        qs = np.zeros((m, model.nq))
        qs[:, idx] = q[:m]

        def loop(jacobian):
            for qi in qs:
                pin.forwardKinematics(model, data, qi)
                pin.updateFramePlacement(model, data, frame)
                if jacobian:
                    pin.computeFrameJacobian(model, data, qi, frame, pin.LOCAL_WORLD_ALIGNED)

        for jac, label in [(False, "Pinocchio Python loop fk"), (True, "Pinocchio Python loop fk + Jacobian")]:
            rows.append((f"{label} (scaled from {m})", timed(lambda: loop(jac), repeat=1) * args.n / m))
    except ImportError:
        print("(pinocchio not installed: pip install pin, for the Python-loop figures)")

    for label, t in rows:
        print(f"{label:<48} {t:8.3f} s   {args.n / t:12.3e} configurations/s")


if __name__ == "__main__":
    main()

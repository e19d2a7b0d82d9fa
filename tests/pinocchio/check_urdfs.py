#!/usr/bin/env python3
"""Outside check, by hand (not in CI): screwbatch's FK, world-aligned Jacobians, mass matrices
and inverse dynamics against Pinocchio's, with mimic joints, for every (URDF, leaf link) pair
of a folder.

    python3 -m venv /tmp/pin && /tmp/pin/bin/pip install pin numpy
    /tmp/pin/bin/python tests/pinocchio/check_urdfs.py DIR [--bin target/debug/screwbatch]

Per pair: random configurations within the limits, `screwbatch fk --backend cpu-ref`, and
Pinocchio's `buildModelFromUrdf(path, mimic=True)`, `framesForwardKinematics` and
`computeFrameJacobian(..., LOCAL_WORLD_ALIGNED)` (rows swapped to our (ω, v)); `crba` and
`rnea` with every joint off the chain at rest at zero, whose rows and columns of the chain's
coordinates are then the chain's own (the joints off the chain held, their links riding on the
chain's). Prints the worst differences, relative to the largest entry, and the pairs that either
side refuses.
"""
import argparse, glob, json, os, subprocess, sys, tempfile
import xml.etree.ElementTree as ET
import numpy as np
import pinocchio as pin

ap = argparse.ArgumentParser()
ap.add_argument("dir")
ap.add_argument("--bin", default="target/debug/screwbatch")
ap.add_argument("--samples", type=int, default=20)
args = ap.parse_args()
rng = np.random.default_rng(0)
tmp = tempfile.mkdtemp()
worst_pose = worst_jac = worst_m = worst_tau = 0.0
refused_ours, refused_pin, checked, mismatched = [], [], 0, set()

for path in sorted(glob.glob(os.path.join(args.dir, "*.urdf"))):
    root = ET.parse(path).getroot()
    parents = {j.find("parent").get("link") for j in root.findall("joint")}
    leaves = [l.get("name") for l in root.findall("link") if l.get("name") not in parents]
    try:
        model = pin.buildModelFromUrdf(path, mimic=True)
        data = model.createData()
    except Exception as e:  # noqa: BLE001
        refused_pin.append((path, str(e)[:100]))
        continue
    for tip in leaves:
        r = subprocess.run([args.bin, "info", "--robot", path, "--tip", tip, "--json"], capture_output=True, text=True)
        if r.returncode != 0:
            if "no moving joint" not in r.stderr:
                refused_ours.append((path, tip, r.stderr.strip()[-150:]))
            continue
        info = json.loads(r.stdout)
        joints = info["joints"]
        q = np.empty((args.samples, len(joints)))
        for k, j in enumerate(joints):
            lo, hi = (j["limits"]["lower"], j["limits"]["upper"]) if j["limits"] else (-np.pi, np.pi)
            if j["kind"] == "revolute" and hi - lo > 2 * np.pi:  # as screwbatch samples them
                lo = min(max(lo, -np.pi), hi - 2 * np.pi)
                hi = lo + 2 * np.pi
            q[:, k] = rng.uniform(lo, hi, args.samples)
        qf, pf, jf = (os.path.join(tmp, n) for n in ("q.npy", "p.npy", "j.npy"))
        np.save(qf, q)
        r = subprocess.run([args.bin, "fk", "--robot", path, "--tip", tip, "--q", qf, "--out", pf,
                            "--jacobian", "world-aligned", "--jacobian-out", jf, "--backend", "cpu-ref",
                            "--ignore-limits"],
                           capture_output=True, text=True)
        if r.returncode != 0:
            refused_ours.append((path, tip, r.stderr.strip()[-150:]))
            continue
        poses, jacs = np.load(pf), np.load(jf)
        qd, qdd = rng.uniform(-1, 1, q.shape), rng.uniform(-1, 1, q.shape)
        df, af, mf, tf = (os.path.join(tmp, n) for n in ("qd.npy", "qdd.npy", "m.npy", "t.npy"))
        np.save(df, qd)
        np.save(af, qdd)
        common = ["--robot", path, "--tip", tip, "--q", qf, "--backend", "cpu-ref", "--ignore-limits"]
        rm = subprocess.run([args.bin, "dynamics", "--algo", "crba", "--out", mf] + common, capture_output=True, text=True)
        rt = subprocess.run([args.bin, "dynamics", "--algo", "rnea", "--qd", df, "--qdd", af, "--out", tf] + common,
                            capture_output=True, text=True)
        dynamics = rm.returncode == 0 and rt.returncode == 0
        if dynamics:
            masses, taus = np.load(mf), np.load(tf)
        fid = model.getFrameId(tip)
        for i in range(args.samples):
            qp = pin.neutral(model)
            vp, ap = np.zeros(model.nv), np.zeros(model.nv)
            cols = []
            for k, j in enumerate(joints):
                jid = model.getJointId(j["name"])
                jm = model.joints[jid]
                if jm.nq == 2:  # continuous: (cos, sin)
                    qp[jm.idx_q:jm.idx_q + 2] = [np.cos(q[i, k]), np.sin(q[i, k])]
                else:
                    qp[jm.idx_q] = q[i, k]
                cols.append(jm.idx_v)
                vp[jm.idx_v], ap[jm.idx_v] = qd[i, k], qdd[i, k]
            pin.framesForwardKinematics(model, data, qp)
            h = data.oMf[fid].homogeneous
            J = pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED)
            J = np.vstack([J[3:], J[:3]])[:, cols]
            dp, dj = np.abs(poses[i] - h).max(), np.abs(jacs[i] - J).max()
            if dynamics:
                M = pin.crba(model, data, qp, pin.Convention.WORLD) if hasattr(pin, "Convention") else pin.crba(model, data, qp)
                M = np.triu(M) + np.triu(M, 1).T
                M = M[np.ix_(cols, cols)]
                tau = pin.rnea(model, data, qp, vp, ap)[cols]
                dm = np.abs(masses[i] - M).max() / max(1.0, np.abs(M).max())
                dt = np.abs(taus[i] - tau).max() / max(1.0, np.abs(tau).max())
                if max(dm, dt) > 1e-9:
                    mismatched.add((os.path.basename(path), tip, f"M {dm:.1e}", f"tau {dt:.1e}"))
                worst_m, worst_tau = max(worst_m, dm), max(worst_tau, dt)
            if max(dp, dj) > 1e-9:
                mismatched.add((os.path.basename(path), tip, f"{dp:.1e}", f"{dj:.1e}"))
            worst_pose, worst_jac = max(worst_pose, dp), max(worst_jac, dj)
        checked += 1

print(f"{checked} pairs checked: worst pose difference {worst_pose:.2e}, worst Jacobian difference {worst_jac:.2e}")
print(f"worst relative difference of M {worst_m:.2e}, of tau {worst_tau:.2e}")
for m in sorted(mismatched):
    print("differs (pose, Jacobian):", *m)
for p in refused_pin:
    print("Pinocchio refuses", *p)
for p in refused_ours:
    print("screwbatch refuses", *p)

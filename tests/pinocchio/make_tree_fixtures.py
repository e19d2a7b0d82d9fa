#!/usr/bin/env python3
"""Reference numbers for kinematic trees and floating bases, from Pinocchio 4.1, written as JSON
fixtures that the Rust tests read (the tests never run Pinocchio). By hand, not in CI:

    python3 -m venv /work/pinvenv && /work/pinvenv/bin/pip install pin==4.1.0 numpy
    /work/pinvenv/bin/python tests/pinocchio/make_tree_fixtures.py [--models solo12 pr2 ...]

run from the repository root. It reads the URDFs in tests/data/urdf/ (copied there unchanged, see
tests/data/urdf/README.md) and writes tests/data/trees/<model>.json, one per model of MODELS
below, deterministically (numpy default_rng(SEED + model index); same Pinocchio, same numbers).
Before writing, it checks Pinocchio against itself (M symmetric positive definite, forward
dynamics against rnea, the external forces against Jacobians, kinetic energy against M) and the
child-order rule below, and stops on any failure.

Models: solo12 (free base), g1_inspire (free base; a humanoid with mimic finger joints, instead of
talos, see below), allegro_right_hand (fixed), baxter (fixed), pr2 (planar base), double_pendulum
(fixed).

Conventions of the JSON (ours; converted from Pinocchio's here, at this boundary):
- Twists are (omega, v), angular first; wrenches (m, f), moment first. Pinocchio orders motions
  and forces (linear, angular): the 3-blocks are swapped, in Jacobian rows and in wrenches.
- Free base configuration: (x, y, z, qw, qx, qy, qz) (Pinocchio: x y z qx qy qz qw). Its velocity
  is the root's body twist (omega, v) in the root frame (Pinocchio's free-flyer v is (v, omega)
  LOCAL); the same swap for its acceleration and its 6 generalized forces (a wrench, (m, f)).
- Planar base configuration: (x, y, theta) (Pinocchio: x, y, cos theta, sin theta); velocity
  (omega_z, v_x, v_y) (Pinocchio: v_x, v_y, omega_z, in the joint's local frame).
- Continuous joints (Pinocchio's JointModelRUB*, whose q is (cos theta, sin theta)): one angle
  theta in our q, as screwbatch's own chains have it; same velocity.
- So every vector of size nv has the base joint's block in our order; the mass matrix's rows and
  columns and the Jacobians' columns are permuted the same way. Our nq is Pinocchio's nq minus one
  per planar or continuous joint; "pinocchio_nq" keeps Pinocchio's.
- nq and nv count independent coordinates: a mimic joint has none of its own.
- Jacobians are pin.computeFrameJacobian(model, data, q, frame, ref) for ref WORLD (spatial twist
  at the world origin, world axes), LOCAL (the link's frame) and LOCAL_WORLD_ALIGNED (at the link's
  origin, world axes), each 6 x nv, row-major, rows (omega, v).
- poses: data.oMf after framesForwardKinematics, 4x4 row-major, for every BODY frame (one per link,
  in Pinocchio's order), "parent_joint" the Pinocchio joint it rides on (null: the universe).
- rnea = pin.rnea(q, v, a); crba = full symmetric M, row-major; aba = pin.aba(q, v, aba_tau).
  "aba_via_crba" = M^-1 (aba_tau - rnea(q, v, 0)) from Pinocchio's crba and rnea, for every model,
  so that models where pin.aba refuses still have a forward-dynamics reference.
- fext: for 2-3 random links that move (not on the universe), a wrench [m(3), f(3)] expressed in
  that link's own frame. For Pinocchio each is moved into its parent joint's LOCAL frame through
  the frame placement (jMf.act), summed per joint, in Pinocchio's (f, m) order; rnea_fext/aba_fext
  are the same calls with those forces. Pinocchio's sign: tau = M a + h - sum J_link^T w_link (a
  force the world applies to the link).
- gravity (0, 0, -9.81) (Pinocchio's default).
- Samples: sample 0 at pin.neutral with random v, a; the others with each limited joint (finite
  limits, lower < upper) uniform within its limits, the others (continuous, or limits [0, 0] as in
  double_pendulum.urdf) uniform in [-pi, pi]; a free base at a uniform position in [-1, 1]^3 with a
  random unit quaternion (a normal 4-vector, normalised; it is written as used), a planar base at
  (x, y) in [-1, 1]^2 and theta in [-pi, pi]; v and a ~ normal(0, 1), tau ~ normal(0, 5).

Answers found with Pinocchio 4.1 on these files (checked again by each run, see check_order):
- Joint order. Pinocchio's URDF parser walks the link tree depth first, pre-order (a joint, then
  the whole subtree under its child link, then the next sibling), and visits the children of a link
  in the order of their <joint> NAMES, sorted byte-wise (std::string '<': 'B_j' < '_j' < 'a_j'), not
  in the file's order: urdfdom keeps joints in a std::map and builds each link's child list from it.
  Fixed joints are visited in the same walk (their links become BODY frames in that order, merged
  onto the parent joint). With a root joint, "root_joint" comes first (index 1).
  So, e.g., talos_full_v2.urdf and romeo.urdf do NOT load with mimic=True in 4.1 ("The parent joint
  of the mimic joint is not in the kinematic tree"): a mimic joint (gripper_left_inner_double_joint)
  sorts before its master (gripper_left_joint), a sibling under the same link, so it is met first.
  Every humanoid of example-robot-data with mimic joints fails so (talos_full_v2[_box], romeo,
  alex_psyonic_hands); g1_inspire, a BSD-3 humanoid with mimic fingers, loads and replaces talos.
- Mimic joints (mimic=True). A mimic joint is a JointModelMimic with nq = nv = 0 whose idx_q and
  idx_v are its master's (so it owns no coordinate: Pinocchio's q, v already hold only the
  independent coordinates), and idx_vExtended / nvExtended = 1 its own column in the "extended"
  velocity space; scaling and offset are URDF's multiplier and offset (q_mimic = multiplier *
  q_master + offset). The JSON gives nq = nv = 0, idx_q / idx_v the master's (in our q), and
  "mimic": {"joint", "multiplier", "offset", "idx_v_extended"}; the joint's "type" is
  "JointModelMimic" (its axis type, not exposed to Python, is "mimicking_type" from the URDF).
  rnea, crba, framesForwardKinematics, computeFrameJacobian and rnea with fext work on mimic
  models; pin.aba, computeMinverse, computeAllTerms and computeKineticEnergy raise "This algorithm
  does not support Joint Mimic type in the model." So for models with mimic joints "aba" and
  "aba_fext" are null, and "kinetic_energy" is 0.5 v^T M v from Pinocchio's crba
  ("kinetic_energy_from" says which).
"""
import argparse, json, math, os, sys, tempfile
import xml.etree.ElementTree as ET
import numpy as np
import pinocchio as pin

SEED = 20240611
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
URDF_DIR = os.path.join("tests", "data", "urdf")
OUT_DIR = os.path.join("tests", "data", "trees")

# name: (URDF file in tests/data/urdf, base, jacobian frames (None: every leaf link, when <= 6))
MODELS = {
    "solo12": ("solo12.urdf", "free", None),
    "g1_inspire": ("g1_29dof_rev_1_0_with_inspire_hand_DFQ.urdf", "free",
                   ["left_ankle_roll_link", "right_ankle_roll_link", "head_link",
                    "L_thumb_distal", "R_thumb_distal", "R_index_intermediate"]),
    "allegro_right_hand": ("allegro_right_hand.urdf", "fixed", None),
    "baxter": ("baxter.urdf", "fixed",
               ["left_gripper", "right_gripper", "l_gripper_r_finger_tip", "r_gripper_l_finger_tip",
                "head_camera_link", "right_hand_range_link"]),
    "pr2": ("pr2.urdf", "planar",
            ["l_gripper_tool_frame", "r_gripper_tool_frame", "l_gripper_l_finger_tip_link",
             "r_gripper_l_finger_tip_link", "high_def_optical_frame", "fl_caster_l_wheel_link"]),
    "double_pendulum": ("double_pendulum.urdf", "fixed", None),
}
N_SAMPLES = 4
REFS = {"world": pin.WORLD, "local": pin.LOCAL, "local_world_aligned": pin.LOCAL_WORLD_ALIGNED}


def fl(x):
    """A list of Python floats (json writes each with repr, round-trip exact)."""
    return [float(v) for v in np.asarray(x, dtype=float).ravel()]


def is_unbounded(jm):  # continuous joint: q = (cos, sin), v = 1
    return jm.shortname().startswith("JointModelRUB")


def load(path, base):
    root = {"free": pin.JointModelFreeFlyer(), "planar": pin.JointModelPlanar()}.get(base)
    if root is None:
        return pin.buildModelFromUrdf(path, mimic=True)
    return pin.buildModelFromUrdf(path, root, mimic=True)


# ---------- the child-order rule ----------

ORDER_URDF = """<robot name="order"><link name="base"/>
 <link name="z_link"/><link name="y_link"/><link name="x_link"/><link name="w_link"/>
 <link name="v_link"/><link name="u_link"/><link name="t_link"/>
 {}</robot>"""
ORDER_JOINTS = [("b_j", "revolute", "base", "z_link"), ("c_j", "revolute", "base", "x_link"),
                ("a_j", "fixed", "base", "y_link"), ("B_j", "revolute", "base", "v_link"),
                ("zz_sub", "revolute", "z_link", "w_link"), ("_j", "revolute", "base", "u_link"),
                ("a_sub", "revolute", "y_link", "t_link")]


def urdf_dfs_order(joints, root_link):
    """(moving joint names, link names) in the order of the rule: depth first, children by joint name."""
    kids = {}
    for name, kind, parent, child in joints:
        kids.setdefault(parent, []).append((name, kind, child))
    jn, ln = [], []

    def walk(link):
        ln.append(link)
        for name, kind, child in sorted(kids.get(link, [])):  # byte-wise, as std::string '<'
            if kind != "fixed":
                jn.append(name)
            walk(child)
    walk(root_link)
    return jn, ln


def check_order(model, joints, root_link, rooted):
    jn, ln = urdf_dfs_order(joints, root_link)
    got_j = list(model.names)[2 if rooted else 1:]
    got_l = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
    assert got_j == jn, f"joint order: Pinocchio {got_j} vs rule {jn}"
    assert got_l == ln, f"link order: Pinocchio {got_l} vs rule {ln}"


def check_order_synthetic():
    text = ORDER_URDF.format("\n".join(
        f'<joint name="{n}" type="{k}"><parent link="{p}"/><child link="{c}"/><axis xyz="0 0 1"/>'
        f'<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>' for n, k, p, c in ORDER_JOINTS))
    with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as f:
        f.write(text)
    try:
        m = pin.buildModelFromUrdf(f.name)
    finally:
        os.unlink(f.name)
    check_order(m, ORDER_JOINTS, "base", False)
    # and not the file's order, nor the child links' names
    assert list(m.names)[1:] == ["B_j", "_j", "a_sub", "b_j", "zz_sub", "c_j"], list(m.names)


def urdf_joints(path):
    r = ET.parse(path).getroot()
    js = [(j.get("name"), j.get("type"), j.find("parent").get("link"), j.find("child").get("link"))
          for j in r.findall("joint")]
    children = {c for _, _, _, c in js}
    roots = [l.get("name") for l in r.findall("link") if l.get("name") not in children]
    assert len(roots) == 1, roots
    parents = {p for _, _, p, _ in js}
    leaves = [l.get("name") for l in r.findall("link") if l.get("name") not in parents]
    types = {n: k for n, k, _, _ in js}
    return js, roots[0], leaves, types


# ---------- our coordinates <-> Pinocchio's ----------

class Coords:
    def __init__(self, model, base):
        self.model, self.base = model, base
        nv = model.nv
        perm = list(range(nv))  # ours[k] = pinocchio[perm[k]]
        if base == "free":
            perm[:6] = [3, 4, 5, 0, 1, 2]
        elif base == "planar":
            perm[:3] = [2, 0, 1]
        self.perm = np.array(perm)
        # pinocchio idx_q -> ours: minus one per planar/continuous joint before it
        self.shrink = sorted(model.joints[j].idx_q for j in range(1, model.njoints)
                             if model.joints[j].nq > 0 and
                             (is_unbounded(model.joints[j]) or model.joints[j].shortname() == "JointModelPlanar"))
        self.nq = model.nq - len(self.shrink)

    def idx_q(self, pin_idx):
        return pin_idx - sum(1 for s in self.shrink if s < pin_idx)

    def q_to_pin(self, q):
        m, out = self.model, np.zeros(self.model.nq)
        for j in range(1, m.njoints):
            jm = m.joints[j]
            if jm.nq == 0:
                continue
            i, o = jm.idx_q, self.idx_q(jm.idx_q)
            name = jm.shortname()
            if name == "JointModelFreeFlyer":
                out[i:i + 7] = [q[o], q[o + 1], q[o + 2], q[o + 4], q[o + 5], q[o + 6], q[o + 3]]
            elif name == "JointModelPlanar":
                out[i:i + 4] = [q[o], q[o + 1], math.cos(q[o + 2]), math.sin(q[o + 2])]
            elif is_unbounded(jm):
                out[i:i + 2] = [math.cos(q[o]), math.sin(q[o])]
            else:
                assert jm.nq == 1, name
                out[i] = q[o]
        return out

    def q_from_pin(self, qp):
        m, out = self.model, np.zeros(self.nq)
        for j in range(1, m.njoints):
            jm = m.joints[j]
            if jm.nq == 0:
                continue
            i, o = jm.idx_q, self.idx_q(jm.idx_q)
            name = jm.shortname()
            if name == "JointModelFreeFlyer":
                out[o:o + 7] = [qp[i], qp[i + 1], qp[i + 2], qp[i + 6], qp[i + 3], qp[i + 4], qp[i + 5]]
            elif name == "JointModelPlanar":
                out[o:o + 3] = [qp[i], qp[i + 1], math.atan2(qp[i + 3], qp[i + 2])]
            elif is_unbounded(jm):
                out[o] = math.atan2(qp[i + 1], qp[i])
            else:
                out[o] = qp[i]
        return out

    def vec(self, x):  # a v-sized Pinocchio vector (v, a, tau) -> ours
        return np.asarray(x)[self.perm]

    def vec_to_pin(self, x):
        out = np.empty(len(x))
        out[self.perm] = x
        return out

    def mat(self, M):
        return np.asarray(M)[np.ix_(self.perm, self.perm)]

    def jac(self, J):
        return np.vstack([J[3:6], J[0:3]])[:, self.perm]


# ---------- sampling ----------

def sample_q(rng, model, coords):
    q = np.zeros(coords.nq)
    for j in range(1, model.njoints):
        jm = model.joints[j]
        if jm.nq == 0:
            continue
        o, name = coords.idx_q(jm.idx_q), jm.shortname()
        if name == "JointModelFreeFlyer":
            quat = rng.normal(size=4)
            quat = quat / np.linalg.norm(quat)
            q[o:o + 3] = rng.uniform(-1, 1, 3)
            q[o + 3:o + 7] = quat  # (w, x, y, z)
        elif name == "JointModelPlanar":
            q[o:o + 2] = rng.uniform(-1, 1, 2)
            q[o + 2] = rng.uniform(-math.pi, math.pi)
        else:
            lo, hi = model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q]
            if is_unbounded(jm) or not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
                lo, hi = -math.pi, math.pi
            q[o] = rng.uniform(lo, hi)
    return q


# ---------- one model ----------

def make(name, index):
    file, base, jac_names = MODELS[name]
    path = os.path.join(URDF_DIR, file)
    model = load(path, base)
    data = model.createData()
    coords = Coords(model, base)
    ujoints, root_link, leaves, utypes = urdf_joints(path)
    check_order(model, ujoints, root_link, base != "fixed")
    rng = np.random.default_rng(SEED + index)
    nv = model.nv
    mimicking = {int(j): int(k) for j, k in zip(model.mimicking_joints, model.mimicked_joints)}
    has_mimic = bool(mimicking)

    joints = []
    for j in range(1, model.njoints):
        jm = model.joints[j]
        entry = {"name": model.names[j], "type": jm.shortname(), "nq": int(jm.nq), "nv": int(jm.nv),
                 "idx_q": int(coords.idx_q(jm.idx_q)), "idx_v": int(jm.idx_v),
                 "parent": model.names[model.parents[j]] if model.parents[j] > 0 else None, "mimic": None}
        if jm.shortname() == "JointModelFreeFlyer":
            entry["nq"] = 7
        elif jm.shortname() == "JointModelPlanar" or is_unbounded(jm):
            entry["nq"] = int(jm.nq) - 1
        if j in mimicking:
            mm = jm.extract()
            entry["mimic"] = {"joint": model.names[mimicking[j]], "multiplier": float(mm.scaling),
                              "offset": float(mm.offset), "idx_v_extended": int(jm.idx_vExtended),
                              "mimicking_type": utypes[model.names[j]]}
            assert jm.idx_q == model.joints[mimicking[j]].idx_q and jm.idx_v == model.joints[mimicking[j]].idx_v
        joints.append(entry)

    body = [(i, f) for i, f in enumerate(model.frames) if f.type == pin.FrameType.BODY]
    frames = [{"name": f.name, "parent_joint": model.names[f.parentJoint] if f.parentJoint > 0 else None}
              for _, f in body]
    fid = {f.name: i for i, f in body}
    if jac_names is None:
        assert len(leaves) <= 6, leaves
        jac_names = [f.name for _, f in body if f.name in leaves]
    moving = [f.name for _, f in body if f.parentJoint > 0]

    samples = []
    for s in range(N_SAMPLES):
        q = coords.q_from_pin(pin.neutral(model)) if s == 0 else sample_q(rng, model, coords)
        v, a, tau = rng.normal(size=nv), rng.normal(size=nv), rng.normal(0, 5, size=nv)
        links = [moving[k] for k in rng.choice(len(moving), size=min(3, len(moving)), replace=False)]
        wrenches = [rng.normal(size=6) for _ in links]
        qp = coords.q_to_pin(q)
        assert np.allclose(coords.q_from_pin(qp), q, atol=1e-15, rtol=0)
        vp, ap, taup = coords.vec_to_pin(v), coords.vec_to_pin(a), coords.vec_to_pin(tau)

        pin.framesForwardKinematics(model, data, qp)
        poses = [fl(data.oMf[i].homogeneous) for i, _ in body]
        jacs = {k: [fl(coords.jac(pin.computeFrameJacobian(model, data, qp, fid[n], ref))) for n in jac_names]
                for k, ref in REFS.items()}
        rnea = pin.rnea(model, data, qp, vp, ap).copy()
        M = pin.crba(model, data, qp).copy()  # 4.1 fills both triangles; kept as a check
        assert np.array_equal(M, np.triu(M) + np.triu(M, 1).T), "crba gave one triangle only"
        h = pin.rnea(model, data, qp, vp, np.zeros(nv)).copy()
        fd = np.linalg.solve(M, taup - h)
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        for n, w in zip(links, wrenches):
            f = model.frames[fid[n]]
            fext[f.parentJoint] += f.placement.act(pin.Force(w[3:6], w[0:3]))
        rnea_fext = pin.rnea(model, data, qp, vp, ap, fext).copy()
        if has_mimic:
            aba = aba_fext = None
            ke = 0.5 * vp @ M @ vp
        else:
            aba = pin.aba(model, data, qp, vp, taup).copy()
            aba_fext = pin.aba(model, data, qp, vp, taup, fext).copy()
            ke = pin.computeKineticEnergy(model, data, qp, vp)

        # sanity: Pinocchio against itself
        scale = max(1.0, np.abs(M).max())
        assert np.linalg.eigvalsh(M).min() > 0, f"{name}: M not positive definite"
        assert np.allclose(np.linalg.solve(M, rnea - h), ap, atol=1e-8 * scale), "M a + h != rnea"
        if aba is not None:
            assert np.allclose(aba, fd, atol=1e-8 * scale), "aba != M^-1 (tau - h)"
            assert np.allclose(pin.rnea(model, data, qp, vp, aba), taup, atol=1e-8 * scale), "rnea(aba) != tau"
            assert np.allclose(M @ aba_fext + h - (rnea - rnea_fext), taup, atol=1e-8 * scale), "aba_fext"
            assert abs(ke - 0.5 * vp @ M @ vp) < 1e-10 * max(1, ke), "kinetic energy"
        jt = np.zeros(nv)  # rnea_fext = rnea - sum J_link^T w_link (LOCAL, Pinocchio's order)
        for n, w in zip(links, wrenches):
            jt += pin.computeFrameJacobian(model, data, qp, fid[n], pin.LOCAL).T @ np.r_[w[3:6], w[0:3]]
        assert np.allclose(rnea_fext, rnea - jt, atol=1e-9 * scale), "fext conversion"

        samples.append({
            "q": fl(q), "v": fl(v), "a": fl(a), "poses": poses, "jacobians": jacs,
            "rnea": fl(coords.vec(rnea)), "crba": fl(coords.mat(M)),
            "aba_tau": fl(tau), "aba": None if aba is None else fl(coords.vec(aba)),
            "aba_via_crba": fl(coords.vec(fd)),
            "fext": [{"link": n, "wrench": fl(w)} for n, w in zip(links, wrenches)],
            "rnea_fext": fl(coords.vec(rnea_fext)),
            "aba_fext": None if aba_fext is None else fl(coords.vec(aba_fext)),
            "kinetic_energy": float(ke),
        })

    return {
        "model": name, "urdf": path.replace(os.sep, "/"), "base": base, "pinocchio": pin.__version__,
        "gravity": fl(model.gravity.linear), "nq": int(coords.nq), "nv": int(nv),
        "pinocchio_nq": int(model.nq), "nv_extended": int(model.nvExtended),
        "kinetic_energy_from": "0.5 v^T M v (crba): pin.computeKineticEnergy refuses mimic joints"
        if has_mimic else "pin.computeKineticEnergy",
        "joints": joints, "frames": frames, "jacobian_frames": jac_names, "samples": samples,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--models", nargs="*", default=list(MODELS))
    args = ap.parse_args()
    os.chdir(ROOT)
    assert pin.__version__.startswith("4.1"), pin.__version__
    check_order_synthetic()
    os.makedirs(OUT_DIR, exist_ok=True)
    names = list(MODELS)
    for name in args.models:
        doc = make(name, names.index(name))
        out = os.path.join(OUT_DIR, name + ".json")
        with open(out, "w") as f:
            # one sample per line keeps diffs readable and the files small
            head = {k: v for k, v in doc.items() if k != "samples"}
            text = json.dumps(head, separators=(",", ":"), allow_nan=False)[:-1]
            text += ',\n"samples":[\n' + ",\n".join(json.dumps(s, separators=(",", ":"), allow_nan=False) for s in doc["samples"]) + "\n]}\n"
            json.loads(text)
            f.write(text)
        print(f"{out}: nq {doc['nq']} nv {doc['nv']} joints {len(doc['joints'])} frames {len(doc['frames'])} "
              f"{os.path.getsize(out) // 1024} KiB")


if __name__ == "__main__":
    sys.exit(main())

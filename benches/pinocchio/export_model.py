"""Writes Pinocchio's model of a URDF, reduced to the chain that carries TIP, as plain numbers,
for `bench` built with `build.sh --native` (which cannot share the wheel's model type: see
README.md). Usage: python export_model.py URDF TIP OUT. Chains only: a whole tree (`--tree`) is
refused.

The reduction is `bench.cpp`'s: the joints that support TIP's frame, every other joint locked at
its neutral value. One line per joint, then one for the tip frame:

    joint KIND PARENT AXIS(3) R(9, row-major) T(3) MASS LEVER(3) I(9, about the centre of mass) LOWER UPPER
    tip NAME PARENT_JOINT R(9) T(3)
"""

import sys

import pinocchio as pin

KINDS = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned",
         "JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}


def numbers(values):
    return " ".join(repr(float(x)) for x in values)


def main(urdf, tip, out):
    try:
        full = pin.buildModelFromUrdf(urdf)
    except ValueError as e:
        sys.exit(f"error: Pinocchio cannot load {urdf}: {e}")
    if not full.existFrame(tip):
        sys.exit(f"error: {urdf} has no frame '{tip}'")
    support = list(full.supports[full.frames[full.getFrameId(tip)].parentJoint])
    locked = [j for j in range(1, full.njoints) if j not in support]
    model = pin.buildReducedModel(full, locked, pin.neutral(full))
    lines = []
    for j in range(1, model.njoints):
        joint = model.joints[j]
        kind = joint.shortname()
        if kind not in KINDS or joint.nq != 1:
            sys.exit(f"error: joint {model.names[j]} is a {kind}, which export_model.py does not write")
        concrete = joint.extract()
        axis = getattr(concrete, "axis", [0.0, 0.0, 0.0])
        placement, inertia = model.jointPlacements[j], model.inertias[j]
        q = joint.idx_q
        lines.append(" ".join([
            "joint", kind, str(model.parents[j]), numbers(axis),
            numbers(placement.rotation.flatten()), numbers(placement.translation),
            numbers([inertia.mass]), numbers(inertia.lever), numbers(inertia.inertia.flatten()),
            numbers([model.lowerPositionLimit[q], model.upperPositionLimit[q]]),
        ]))
    frame = model.frames[model.getFrameId(tip)]
    lines.append(" ".join(["tip", tip, str(frame.parentJoint), numbers(frame.placement.rotation.flatten()),
                           numbers(frame.placement.translation)]))
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit("usage: export_model.py URDF TIP OUT")
    if sys.argv[2] == "--tree":
        sys.exit("error: export_model.py writes a chain's reduced model only: the --native build times "
                 "chains; build.sh without --native times a whole tree (--tree)")
    main(*sys.argv[1:])

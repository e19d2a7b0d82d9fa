"""Whole trees from Python against hostile input: bases that are not names, frames that are not
links (a list names links exactly), external wrenches of the wrong shape, weights that are not
pairs of finite numbers, steps and differences that would not be finite, counts out of range, a
result too large for memory refused before it is allocated, and errors about the rows of a batch
of several blocks naming the batch's row.

Quick: every case is refused before any work, or computes a few rows.
"""

import pathlib
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

import screwbatch as sb

ROOT = pathlib.Path(__file__).resolve().parents[2]
SOLO = ROOT / "tests" / "data" / "urdf" / "solo12.urdf"
G1 = ROOT / "tests" / "data" / "urdf" / "g1_29dof_rev_1_0_with_inspire_hand_DFQ.urdf"
INERTIA = '<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>'


@pytest.fixture(scope="module")
def solo():
    return sb.Robot.from_urdf(SOLO, base="free")


def urdf(tmp_path, name, body):
    path = tmp_path / f"{name}.urdf"
    path.write_text(f'<robot name="{name}">{body}</robot>')
    return path


def link(name):
    return f'<link name="{name}">{INERTIA}</link>'


def joint(name, kind, parent, child, extra='<axis xyz="0 0 1"/><limit lower="-1" upper="1"/>'):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="0 0 0.1"/>{extra}</joint>')


@pytest.mark.parametrize("base, fragment", [
    ("FREE", "base='FREE': the bases are 'fixed', 'free' and 'planar'"),
    (None, "base=None: give a str"),
    (3, "base=3: give a str"),
    ("", "base='': the bases are"),
])
def test_a_base_that_is_not_a_base_is_refused_by_name(base, fragment):
    with pytest.raises(ValueError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
        sb.Robot.from_urdf(SOLO, base=base)


def test_a_single_link_moves_on_a_free_base_and_nothing_moves_on_a_fixed_one(tmp_path):
    single = urdf(tmp_path, "single", link("body"))
    star = urdf(tmp_path, "star", link("a") + link("b") + link("c")
                + joint("f1", "fixed", "a", "b", "") + joint("f2", "fixed", "a", "c", ""))
    with pytest.raises(ValueError, match="has no moving joint"):
        sb.Robot.from_urdf(single)
    # Its tree had nq = 0, and its dynamics divided by zero.
    with pytest.raises(ValueError, match="star.urdf: the tree of 'a' has no moving joint"):
        sb.Robot.from_urdf(star)
    free = sb.Robot.from_urdf(single, base="free")
    assert (free.nq, free.nv) == (7, 6)
    assert free.fk(free.neutral(), frames="all").shape == (1, 4, 4)
    assert free.rnea(free.neutral()).tolist() == [0, 0, 0, 0, 0, 9.81]


def test_files_a_tree_cannot_take_are_refused_by_joint(tmp_path):
    def three(name, kind, extra):
        return urdf(tmp_path, name, link("a") + link("b") + link("c")
                    + joint("j1", kind, "a", "b", extra) + joint("j2", "revolute", "b", "c"))
    floating = three("floating", "floating", "")
    # A floating joint inside the file is the tree's, on a fixed base too (without a tip).
    assert sb.Robot.from_urdf(floating).nq == 8
    with pytest.raises(ValueError, match="joint 'j1': a floating joint, which a chain to a tip"):
        sb.Robot.from_urdf(floating, tip="c")
    with pytest.raises(ValueError, match=r"joint 'j1': a planar joint with axis \[1.0, 0.0, 0.0\]"):
        sb.Robot.from_urdf(three("planar_x", "planar", '<axis xyz="1 0 0"/>'), base="free")
    assert sb.Robot.from_urdf(three("planar", "planar", ""), base="free").nq == 7 + 3 + 1
    with pytest.raises(ValueError, match="joint 'j1': a spherical joint, which the tree does not take"):
        sb.Robot.from_urdf(three("spherical", "spherical", ""), base="free")
    two = urdf(tmp_path, "two", link("s0") + link("s1") + joint("s", "revolute", "s0", "s1")
               + link("b0") + link("b1") + link("b2") + joint("b1", "revolute", "b0", "b1")
               + joint("b2", "revolute", "b0", "b2"))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = sb.Robot.from_urdf(two)
    assert robot.frames == ["b0", "b1", "b2"]
    assert any("the tree of 'b0' (3 links), and the trees of 's0' (2 links) are left out" in str(w.message)
               for w in caught), [str(w.message) for w in caught]


def test_frames_of_a_chain_robot_run_its_tree(solo):
    arm = sb.Robot("panda")
    q = np.zeros((2, arm.nq))
    assert arm.fk(q, frames="all").shape == (2, len(arm.frames), 4, 4)
    assert arm.jacobian(q[0], frames=["panda_hand"]).shape == (1, 6, arm.nv)
    for frames in ([], [1, 2], b"panda_hand", 3):
        with pytest.raises(ValueError, match="give 'all', a link's name or a list of them"):
            arm.fk(q, frames=frames)


@pytest.mark.parametrize("frames, fragment", [
    ("", "name at least one frame, or all"),
    (",", "name at least one frame, or all"),
    ("all,FL_FOOT", "'all' names every frame: it cannot be combined with link names"),
    ("FL FOOT", "'FL FOOT' is not a link of 'solo'"),
    ("FL_FOOT,FL_FOOT", "'FL_FOOT' is named twice"),
    # A list names links exactly: no 'all', no commas, nothing trimmed.
    (["all"], "'all' is not a link of 'solo'"),
    (["FL_FOOT,HR_FOOT"], "'FL_FOOT,HR_FOOT' is not a link of 'solo'"),
    ([" FL_FOOT"], "' FL_FOOT' is not a link of 'solo'"),
    (["FL_FOOT", "FL_FOOT"], "'FL_FOOT' is named twice"),
])
def test_frames_that_name_nothing_or_twice_are_refused(solo, frames, fragment):
    with pytest.raises(ValueError, match=fragment):
        solo.fk(solo.neutral(), frames=frames)


def test_configurations_are_checked_with_the_quaternions_tolerance(solo):
    q = np.tile(solo.neutral(), (3, 1))
    quaternion = "joint 'root_joint': its quaternion \\(qw qx qy qz\\) has"
    for value, fragment in [(0.0, f"{quaternion} norm 0, not 1"), (np.nan, "joint 'root_joint.qw': value is NaN, not finite"),
                            (1e300, f"{quaternion} norm inf"), (1 + 2e-6, f"{quaternion} norm 1.000002")]:
        bad = q.copy()
        bad[2, 3] = value
        if value == 0.0:
            bad[2, 3:7] = 0.0
        for call in (lambda: solo.fk(bad, frames="all"), lambda: solo.rnea(bad)):
            with pytest.raises(ValueError, match=f"q: row 2, {fragment}"):
                call()
    near = q.copy()
    near[2, 3] = 1 + 5e-7
    assert np.isfinite(solo.fk(near, frames="all")).all()
    assert solo.fk(near.astype(np.float32), frames="all").dtype == np.float32
    planar = sb.Robot.from_urdf(SOLO, base="planar")
    turned = np.zeros((2, planar.nq))
    turned[1, 2] = 1e10
    with pytest.raises(ValueError, match="row 1, joint 'root_joint.theta': 1e10 is beyond what the f32 kernels"):
        planar.fk(turned.astype(np.float32), frames="all")
    assert np.isfinite(planar.fk(turned, frames="all")).all()


def test_errors_in_a_later_block_name_the_batchs_row(solo):
    """The first block is 16384 rows: a row past it is named as the batch's row."""
    n, row = 20_000, 19_000
    q = np.tile(solo.neutral(), (n, 1))
    bad = q.copy()
    bad[row, 3] = 0.5
    with pytest.raises(ValueError, match=f"q: row {row}, joint 'root_joint': its quaternion"):
        solo.fk(bad, frames="all")
    fext = np.zeros((n, len(solo.frames), 6))
    fext[row, 3, 2] = np.nan
    with pytest.raises(ValueError, match=f"fext: row {row}, link 'FL_LOWER_LEG' \\(frame 3\\), mz: NaN is not finite"):
        solo.rnea(q, fext=fext)
    targets = np.tile(np.eye(4), (600, 2, 1, 1))
    targets[500, 1, :3, :3] *= 2
    with pytest.raises(ValueError, match="targets: row 500, frame 'HR_FOOT': the rotation block is not a rotation"):
        solo.ik(targets, frames=["FL_FOOT", "HR_FOOT"], seeds=1)


def test_external_wrenches_of_one_configuration_or_of_each(solo):
    links = len(solo.frames)
    q = solo.random(3)
    one = solo.rnea(q[0], fext=np.ones((links, 6)))
    assert one.shape == (solo.nv,)
    assert np.array_equal(solo.rnea(q[0], fext=np.ones((1, links, 6))), one)
    each = solo.rnea(q, fext=np.ones((3, links, 6)))
    assert np.array_equal(each[0], one)
    assert np.array_equal(solo.rnea(q, fext=np.asfortranarray(np.ones((3, links, 6)))), each)
    assert np.array_equal(solo.rnea(q, fext=np.broadcast_to(np.ones((links, 6)), (3, links, 6))), each)
    for fext, fragment in [
        (np.ones((links, 6)), rf"fext: shape \({links}, 6\) is one configuration's wrenches, but q has 3 rows"),
        (np.ones((2, links, 6)), "fext: 2 rows, but q has 3"),
        (np.ones((3, links, 5)), rf"fext: shape \(3, {links}, 5\), expected \(N, {links}, 6\)"),
        (np.ones((3, links * 6)), rf"fext: shape \(3, {links * 6}\), expected"),
        (np.ones(6), r"fext: shape \(6,\), expected"),
        (1.0, r"fext: shape \(\), expected"),
        (np.full((3, links, 6), np.nan), "fext: row 0, link 'base_link' \\(frame 0\\), mx: NaN is not finite"),
    ]:
        with pytest.raises(ValueError, match=fragment):
            solo.rnea(q, fext=fext)
        with pytest.raises(ValueError, match=fragment):
            solo.aba(q, fext=fext)


def test_integrate_and_difference_refuse_what_is_not_finite(solo):
    q = solo.random(3)
    v = np.zeros((3, solo.nv))
    for dt in (np.nan, np.inf):
        with pytest.raises(ValueError, match=f"dt={dt}: give a finite number"):
            solo.integrate(q, v, dt)
    with pytest.raises(ValueError, match="integrate.*row 0, 'root_joint.x'.*is not finite: v · dt overflows f64"):
        solo.integrate(q, np.full((3, solo.nv), 1e308), 1e308)
    with pytest.raises(ValueError, match="v: 2 rows, but q has 3"):
        solo.integrate(q, v[:2])
    with pytest.raises(ValueError, match="q1: 2 rows, but q has 3"):
        solo.difference(q, q[:2])
    with pytest.raises(ValueError, match="q1: row 0, joint 'root_joint': its quaternion"):
        solo.difference(q, np.zeros_like(q))


@pytest.mark.parametrize("n, fragment", [
    (-1, "n=-1: give a whole number from 0 to"),
    (1.5, "n=1.5: give a whole number"),
    (2**40, "n=1099511627776: at most 4294967295"),
])
def test_random_counts_out_of_range(solo, n, fragment):
    with pytest.raises(ValueError, match=fragment):
        solo.random(n)


def test_empty_batches(solo):
    q = np.zeros((0, solo.nq))
    assert solo.fk(q, frames="all").shape == (0, len(solo.frames), 4, 4)
    assert solo.jacobian(q, frames="all").shape == (0, len(solo.frames), 6, solo.nv)
    assert solo.rnea(q).shape == (0, solo.nv) and solo.crba(q).shape == (0, solo.nv, solo.nv)
    assert solo.random(0).shape == (0, solo.nq)
    found, status = solo.ik(np.zeros((0, 2, 4, 4)), frames=["FL_FOOT", "HR_FOOT"])
    assert found.shape == (0, solo.nq) and status["converged"].shape == (0,)


@pytest.mark.parametrize("weights, fragment", [
    ([(-1, 0), (1, 1)], "weights = -1: frame 'FL_FOOT': its position weight must be finite and ≥ 0"),
    ([(np.nan, 0), (1, 1)], r"weights\[0\]\[0\]=nan: give a finite number"),
    ([(1, 1, 1), (1, 1)], r"weights\[0\]=\(1, 1, 1\): give a \(position, orientation\) pair"),
    ([(0, 0), (0, 0)], "every weight is 0"),
    ([(1, 1)] * 3, "give one weight per frame"),
    ("1,1 1,1", "weights='1,1 1,1': give one"),
])
def test_weights_that_are_not_pairs_of_finite_numbers(solo, weights, fragment):
    for n in (1, 0):
        with pytest.raises(ValueError, match=fragment):
            solo.ik(np.tile(np.eye(4), (n, 2, 1, 1)), frames=["FL_FOOT", "HR_FOOT"], weights=weights, seeds=1)


def test_results_too_large_for_memory_are_refused_before_they_are_allocated():
    """Every frame's Jacobian of the G1 humanoid, 30000 rows: some 4 GiB, under a 4 GiB limit on
    the child's address space. It once aborted the process, gathering the blocks."""
    code = f"""
        import resource, numpy as np, screwbatch as sb
        robot = sb.Robot.from_urdf({str(G1)!r}, base="free")
        q = np.tile(robot.neutral(), (30_000, 1))
        resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
        try:
            robot.jacobian(q, frames="all")
            print("ran")
        except (ValueError, MemoryError) as e:
            print(type(e).__name__, e)
    """
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.startswith("ValueError q: the results of its 30000 rows need"), out.stdout

//! Robot models: URDF loading, its error cases, and the built-ins' published zero poses.

mod common;

use approx::assert_relative_eq;
use nalgebra::{Matrix3, Vector3};
use screwbatch::Error;
use screwbatch::model::{self, JointKind, builtin, urdf};
use std::f64::consts::PI;

const LINK: &str = r#"<inertial><origin xyz="0 0 0.1"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

/// A URDF of the links a, b, c, d that the given joints name (a massless, the rest 1 kg).
fn urdf_with(joints: &str) -> String {
    let links: String = ["a", "b", "c", "d"]
        .iter()
        .filter(|l| joints.contains(&format!("link=\"{l}\"")))
        .map(|l| {
            if *l == "a" {
                "<link name=\"a\"/>".to_string()
            } else {
                format!("<link name=\"{l}\">{LINK}</link>")
            }
        })
        .collect();
    format!("<robot name=\"t\">{links}{joints}</robot>")
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>{extra}</joint>"#
    )
}

fn load(text: &str, tip: Option<&str>) -> Result<screwbatch::Chain, Error> {
    urdf::chain_from_str(text, "test.urdf", tip)
}

fn chain3() -> String {
    urdf_with(
        &(joint("j1", "revolute", "a", "b", "")
            + &joint("j2", "continuous", "b", "c", "")
            + &joint("j3", "prismatic", "c", "d", "")),
    )
}

#[test]
fn loads_a_simple_chain() {
    let c = load(&chain3(), None).unwrap();
    assert_eq!(c.dof(), 3);
    assert_eq!(c.tip_link(), "d");
    assert_eq!(c.joints()[1].limits, None, "continuous joints have no limits");
    assert_eq!(c.joints()[2].kind, JointKind::Prismatic);
    // j2's axis is y through (0, 0, 0.4): (ω̂, q × ω̂) = ((0,1,0), (−0.4, 0, 0)).
    assert_relative_eq!(c.space_screws()[1].v, Vector3::new(-0.4, 0.0, 0.0), epsilon = 1e-15);
    assert_relative_eq!(c.home().p, Vector3::new(0.0, 0.0, 0.6), epsilon = 1e-15);
}

#[test]
fn fixed_joints_fold_and_inertia_follows() {
    let text = urdf_with(
        &(joint("j1", "revolute", "a", "b", "")
            + &joint("f", "fixed", "b", "c", "")
            + &joint("j3", "revolute", "c", "d", "")),
    );
    let c = load(&text, None).unwrap();
    assert_eq!(c.dof(), 2);
    // Link c rides on j1: b's and c's masses both belong to segment 0.
    assert_relative_eq!(c.link_inertias()[0].mass, 2.0);
    assert_relative_eq!(c.link_inertias()[0].com, Vector3::new(0.0, 0.0, 0.2), epsilon = 1e-15);
    assert_relative_eq!(c.link_inertias()[1].mass, 1.0);
}

#[test]
fn branches_need_a_tip_and_fold_into_their_link() {
    let text = urdf_with(
        &(joint("j1", "revolute", "a", "b", "")
            + &joint("j2", "revolute", "b", "c", "")
            + &joint("j3", "revolute", "b", "d", "")),
    );
    match load(&text, None) {
        Err(Error::AmbiguousTip { leaves, .. }) => assert_eq!(leaves, "c, d"),
        other => panic!("expected AmbiguousTip, got {other:?}"),
    }
    let c = load(&text, Some("c")).unwrap();
    assert_eq!(c.dof(), 2);
    // d hangs from b, off the chain: its mass is on j1's link.
    assert_relative_eq!(c.link_inertias()[0].mass, 2.0);
}

#[test]
fn each_error_names_its_joint_or_link() {
    let cases: Vec<(String, Option<&str>, &str)> = vec![
        (urdf_with(&joint("jf", "floating", "a", "b", "")), None, "jf"),
        (urdf_with(&joint("jp", "planar", "a", "b", "")), None, "jp"),
        (urdf_with(&joint("js", "spherical", "a", "b", "")), None, "js"),
        (urdf_with(&joint("jw", "weird", "a", "b", "")), None, "jw"),
        (
            urdf_with(
                &(joint("j1", "revolute", "a", "b", "")
                    + &joint("jm", "revolute", "b", "c", r#"<mimic joint="j1" multiplier="x"/>"#)),
            ),
            Some("c"),
            "jm",
        ),
        (urdf_with(&joint("j1", "revolute", "nowhere", "b", "")), Some("b"), "nowhere"),
        // A non-finite or malformed number in a used attribute names the joint, the element, the line.
        (urdf_with(&joint("jn", "revolute", "a", "b", "").replace("0 0 0.2", "nan 0 0")), None, "jn"),
        (urdf_with(&joint("ji", "revolute", "a", "b", "").replace("0 0 0.2", "0 inf 0")), None, "<origin"),
        (urdf_with(&joint("jx", "revolute", "a", "b", "").replace("0 1 0", "0 1")), None, "<axis"),
        (urdf_with(&joint("jz", "revolute", "a", "b", "").replace("0 1 0", "0 0 0")), None, "jz"),
        (
            urdf_with(&joint("jl", "revolute", "a", "b", "").replace(r#"lower="-1""#, r#"lower="one""#)),
            None,
            "line 1",
        ),
        (
            urdf_with(&(joint("j1", "revolute", "b", "c", "") + &joint("j2", "revolute", "c", "b", ""))),
            Some("c"),
            "cycle",
        ),
        (urdf_with(&joint("j1", "revolute", "a", "b", "")), Some("zz"), "zz"),
        ("<robot name='t'><link name='a'>".to_string(), None, "malformed"),
        ("<robot name='t'><link/></robot>".to_string(), None, "without a name"),
    ];
    for (text, tip, needle) in cases {
        let err = load(&text, tip).expect_err(needle).to_string();
        assert!(err.contains(needle), "error for {needle} does not name it: {err}");
        assert!(err.contains("test.urdf"), "error does not name the file: {err}");
    }
}

/// Inertias are taken as given, as Pinocchio takes them: a non-physical one is a warning that
/// names the link, a broken one an error only where the dynamics use it, and a link that no
/// joint of the chain moves is not looked at.
#[test]
fn inertias_are_used_as_given_and_checked_where_used() {
    let inertial = |mass: &str, ixx: &str| {
        format!(
            r#"<inertial><mass value="{mass}"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#
        )
    };
    let robot = |base: &str, moved: &str| {
        format!(
            r#"<robot name="t"><link name="a">{base}</link><link name="heavy">{moved}</link>{}</robot>"#,
            joint("j", "revolute", "a", "heavy", "")
        )
    };
    let good = inertial("1", "0.1");
    // Moments (1, 0.1, 0.1) break the triangle inequality: a warning, used as given.
    let c = load(&robot("", &inertial("1", "1")), None).unwrap();
    assert_eq!(c.inertia_notes().len(), 1);
    let note = &c.inertia_notes()[0];
    assert!(note.link == "heavy" && note.problem.contains("triangle") && !note.fatal, "{note:?}");
    assert_eq!(c.link_inertias()[0].inertia_com[(0, 0)], 1.0, "used as given");
    assert_eq!(c.check_inertias(false).unwrap().len(), 1);
    let err = c.check_inertias(true).unwrap_err().to_string();
    assert!(err.contains("heavy") && err.contains("strict"), "{err}");
    // Zero mass with inertia, and a zero moment: warnings too.
    for bad in [inertial("0", "0.1"), inertial("1", "0")] {
        let c = load(&robot("", &bad), None).unwrap();
        assert!(c.inertia_notes().len() == 1 && !c.inertia_notes()[0].fatal, "{:?}", c.inertia_notes());
    }
    // A negative mass, a non-finite number or a missing element: fine for kinematics, an error for
    // the dynamics, naming the link.
    for bad in
        [inertial("-1", "0.1"), inertial("1", "nan"), r#"<inertial><mass value="1"/></inertial>"#.into()]
    {
        let c = load(&robot("", &bad), None).unwrap();
        assert!(c.inertia_notes()[0].fatal, "{bad}: {:?}", c.inertia_notes());
        let err = c.check_inertias(false).unwrap_err().to_string();
        assert!(err.contains("heavy") && err.contains("cannot use"), "{err}");
    }
    // The base link's inertia is not used: not even looked at.
    let c = load(&robot(&inertial("-1", "nan"), &good), None).unwrap();
    assert!(c.inertia_notes().is_empty() && c.check_inertias(true).is_ok());
    // A broken origin on a joint off the chain is used only to place the inertia it carries.
    let text = urdf_with(
        &(joint("j1", "revolute", "a", "b", "")
            + &joint("j2", "revolute", "b", "c", "").replace("0 0 0.2", "0 nan 0")),
    );
    let c = load(&text.replace("</robot>", r#"<link name="d"/><joint name="j3" type="revolute"><parent link="a"/><child link="d"/></joint></robot>"#), Some("b"));
    let c = c.unwrap();
    assert!(
        c.inertia_notes().iter().any(|n| n.link == "c" && n.fatal && n.problem.contains("nan")),
        "{:?}",
        c.inertia_notes()
    );
}

/// Elements that are never read cannot make a file fail, whatever they hold.
#[test]
fn unused_elements_never_fail() {
    let junk = r#"<visual><geometry><mesh/></geometry><material name="m"><texture/><color rgba="x"/></material></visual>
        <collision><geometry><box size="what"/></geometry></collision><sensor name="s" type="camera"><nonsense/></sensor>"#;
    let text = urdf_with(&(joint("j1", "revolute", "a", "b", "") + &joint("j2", "revolute", "b", "c", "")))
        .replace("<link name=\"b\">", &format!("<link name=\"b\">{junk}"))
        .replace(
            "</robot>",
            r#"<material name="top"><texture/></material><gazebo reference="b"><mu1>lots</mu1></gazebo>
               <transmission name="t"><type>?</type><joint name="j1"/></transmission><unknown a="b"/></robot>"#,
        );
    let c = load(&text, Some("c")).unwrap();
    assert_eq!(c.dof(), 2);
    assert!(c.warnings().is_empty() && c.inertia_notes().is_empty());
}

/// Missing, empty or inverted limits leave a revolute joint unlimited, and say why; a prismatic
/// joint without limits is checked as unlimited, and cannot be sampled.
#[test]
fn missing_empty_or_inverted_limits_are_unlimited() {
    let no_limit = |j: String| j.replace(r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#, "");
    let text = urdf_with(
        &(no_limit(joint("j1", "revolute", "a", "b", ""))
            + &joint("j2", "revolute", "b", "c", "")
                .replace(r#"lower="-1" upper="1""#, r#"lower="0" upper="0""#)
            + &joint("j3", "revolute", "c", "d", "").replace(r#"lower="-1""#, r#"lower="2""#)),
    );
    let c = load(&text, None).unwrap();
    let why: Vec<&str> = c.joints().iter().map(|j| j.unlimited.as_deref().unwrap()).collect();
    assert_eq!(
        why,
        ["no <limit> element", "empty limits [0, 0] in the file", "inverted limits [2, 1] in the file"]
    );
    assert_eq!(c.joints()[2].file_limits, Some([2.0, 1.0]));
    assert!(c.joints().iter().all(|j| j.limits.is_none()));
    assert!(c.check_configuration(&[10.0, -10.0, 100.0], "q", 0, true).is_ok());
    assert!(c.sampling_limits().unwrap().iter().all(|l| l.upper - l.lower == 2.0 * PI));

    let slide = urdf_with(&no_limit(joint("slide", "prismatic", "a", "b", "")));
    let c = load(&slide, None).unwrap();
    assert!(c.check_configuration(&[5.0], "q", 0, true).is_ok());
    let err = c.sampling_limits().unwrap_err().to_string();
    assert!(err.contains("slide") && err.contains("prismatic"), "{err}");
}

/// A coordinate's bounds meet the limits of the mimic joints it drives (`lower ≤ a q + b ≤
/// upper`, for q, with a negative `a` turning them over), and a revolute range wider than a turn
/// is sampled over one turn that stays within it.
#[test]
fn bounds_meet_the_mimics_limits_and_a_sampled_turn_stays_within() {
    let limited = |j: String, lower: &str, upper: &str| {
        j.replace(r#"lower="-1" upper="1""#, &format!(r#"lower="{lower}" upper="{upper}""#))
    };
    let mimic = r#"<mimic joint="j1" multiplier="-0.5" offset="0.1"/>"#;
    let text = urdf_with(
        &(limited(joint("j1", "revolute", "a", "b", ""), "-2", "2")
            + &limited(joint("jm", "revolute", "b", "c", mimic), "-0.5", "0.6")
            + &limited(joint("j3", "revolute", "c", "d", ""), "-4", "3")),
    );
    let c = load(&text, None).unwrap();
    // jm = 0.1 − q1/2 in [−0.5, 0.6]: q1 in [−1, 1.2], inside j1's own [−2, 2].
    let b = c.bounds();
    assert_eq!(b.len(), 2);
    assert!((b[0].0 + 1.0).abs() < 1e-15 && (b[0].1 - 1.2).abs() < 1e-15, "{b:?}");
    assert_eq!(b[1], (-4.0, 3.0));
    // j3's 7 rad: the turn nearest [−π, π] that ends at its upper limit.
    let s = c.sampling_limits().unwrap();
    assert!((s[0].lower + 1.0).abs() < 1e-15 && (s[0].upper - 1.2).abs() < 1e-15);
    assert_eq!((s[1].lower, s[1].upper), (3.0 - 2.0 * PI, 3.0 - 2.0 * PI + 2.0 * PI));
}

/// Which coordinates live on a circle (`q` and `q + 2π` one state): unlimited revolute ones,
/// and only where every joint that follows them is revolute, unlimited and turns a whole multiple.
#[test]
fn only_unlimited_revolute_coordinates_are_periodic() {
    assert_eq!(load(&chain3(), None).unwrap().periodic(), [false, true, false]);
    let unlimited = |j: String| j.replace(r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#, "");
    let followed = |kind: &str, multiplier: &str, limited: bool| {
        let mimic = format!(r#"<mimic joint="j1" multiplier="{multiplier}"/>"#);
        let follower = joint("jm", kind, "b", "c", &mimic);
        let text = urdf_with(
            &(joint("j1", "continuous", "a", "b", "")
                + &if limited { follower } else { unlimited(follower) }
                + &unlimited(joint("j3", "prismatic", "c", "d", ""))),
        );
        load(&text, None).unwrap().periodic()
    };
    assert_eq!(followed("continuous", "2", false), [true, false]);
    assert_eq!(followed("continuous", "-1", false), [true, false]);
    assert_eq!(followed("continuous", "0.5", false), [false, false], "half a turn of jm per turn of j1");
    assert_eq!(followed("revolute", "1", true), [false, false], "jm's limits bound j1");
    assert_eq!(followed("prismatic", "1", false), [false, false], "j1 slides jm");
    // The only joint on the chain that its coordinate drives, from a joint off the chain (a
    // branch from a): a multiplier of ±1 folds into its screw, any other stays the coupling's.
    let lone = |multiplier: &str| {
        let mimic = format!(r#"<mimic joint="j1" multiplier="{multiplier}"/>"#);
        let text = urdf_with(
            &(unlimited(joint("j1", "continuous", "a", "b", ""))
                + &unlimited(joint("jm", "continuous", "a", "c", &mimic))
                + &unlimited(joint("j3", "prismatic", "c", "d", ""))),
        );
        let chain = load(&text, Some("d")).unwrap();
        assert_eq!(chain.joints()[0].name, "j1");
        chain.periodic()
    };
    assert_eq!(lone("-1"), [true, false]);
    assert_eq!(lone("2"), [true, false]);
    assert_eq!(lone("0.5"), [false, false], "half a turn of jm per turn of j1, off the chain");
}

/// A file of two trees (as some exports of a robot and its table are): the chain is cut from
/// the tip's tree, and a warning names the tree left out.
#[test]
fn a_second_tree_is_left_out_with_a_warning() {
    let text = urdf_with(&(joint("j1", "revolute", "a", "b", "") + &joint("j2", "revolute", "c", "d", "")));
    let c = load(&text, Some("b")).unwrap();
    assert_eq!((c.dof(), c.base_link()), (1, "a"));
    let w = c.warnings().join("\n");
    assert!(w.contains("2 trees") && w.contains("the trees of 'c' are left out"), "{w}");
    let single = load(&chain3(), None).unwrap();
    assert!(single.warnings().iter().all(|w| !w.contains("trees")), "{:?}", single.warnings());
}

#[test]
fn unknown_robot_lists_the_builtins() {
    let err = model::load("nosuchrobot", None).unwrap_err().to_string();
    assert!(err.contains("nosuchrobot") && err.contains("panda") && err.contains("iiwa14"), "{err}");
}

#[test]
fn wrong_joint_count_and_bad_values_name_row_and_joint() {
    let c = model::load("ur5e", None).unwrap();
    let err = c.check_configuration(&[0.0; 5], "Q.npy", 3, true).unwrap_err().to_string();
    assert!(err.contains("Q.npy") && err.contains("row 3") && err.contains('6'), "{err}");
    let err = c
        .check_configuration(&[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0], "Q.npy", 7, true)
        .unwrap_err()
        .to_string();
    assert!(err.contains("row 7") && err.contains("shoulder_lift_joint"), "{err}");
    let panda = model::load("panda", None).unwrap();
    let mut q = vec![0.0; 7];
    q[3] = 0.0; // joint 4's range is [−3.07, −0.07]: zero is outside
    let err = panda.check_configuration(&q, "Q.npy", 0, true).unwrap_err().to_string();
    assert!(err.contains("panda_joint4") && err.contains("outside the limits"), "{err}");
    assert!(panda.check_configuration(&q, "Q.npy", 0, false).is_ok());
}

#[test]
fn batch_checks_name_the_first_bad_row_and_pass_good_batches() {
    let panda = model::load("panda", None).unwrap();
    let mid: Vec<f64> = panda.sampling_limits().unwrap().iter().map(|l| 0.5 * (l.lower + l.upper)).collect();
    let mut rows: Vec<f64> = mid.iter().cycle().take(7 * 200).copied().collect();
    assert!(panda.check_rows(&rows, "Q.npy", true).is_ok());
    for (at, bad) in [(7 * 150 + 2, f64::NAN), (7 * 3 + 6, f64::INFINITY), (7 * 199, f64::NEG_INFINITY)] {
        let mut r = rows.clone();
        r[at] = bad;
        for limits in [false, true] {
            let err = panda.check_rows(&r, "Q.npy", limits).unwrap_err().to_string();
            let (row, joint) = (at / 7, at % 7 + 1);
            assert!(
                err.contains(&format!("row {row}")) && err.contains(&format!("panda_joint{joint}")),
                "{err}"
            );
        }
    }
    // Finite but outside joint 4's range: refused with limits, taken without.
    rows[7 * 42 + 3] = 0.0;
    let err = panda.check_rows(&rows, "Q.npy", true).unwrap_err().to_string();
    assert!(err.contains("row 42") && err.contains("panda_joint4"), "{err}");
    assert!(panda.check_rows(&rows, "Q.npy", false).is_ok());
}

/// The makers' published zero-configuration poses.
#[test]
fn builtin_zero_poses() {
    let panda = model::load("panda", Some("panda_link8")).unwrap();
    assert_relative_eq!(panda.home().p, Vector3::new(0.088, 0.0, 0.926), epsilon = 1e-12);
    assert_relative_eq!(
        panda.home().r,
        Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)),
        epsilon = 1e-12
    );
    let hand = model::load("panda", None).unwrap();
    assert_eq!(hand.tip_link(), "panda_hand");
    let rz = screwbatch::lie::so3::exp(&Vector3::new(0.0, 0.0, -PI / 4.0));
    assert_relative_eq!(hand.home().r, panda.home().r * rz, epsilon = 1e-12);

    let ur = model::load("ur5e", None).unwrap();
    assert_eq!(ur.dof(), 6);
    // UR's DH at zero: x = a2 + a3, y = −(d4 + d6), z = d1 − d5.
    assert_relative_eq!(
        ur.home().p,
        Vector3::new(-0.425 - 0.3922, -(0.1333 + 0.0996), 0.1625 - 0.0997),
        epsilon = 1e-12
    );
    assert_relative_eq!(
        ur.home().r,
        Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0),
        epsilon = 1e-12
    );

    let iiwa = model::load("iiwa14", None).unwrap();
    assert_relative_eq!(iiwa.home().p, Vector3::new(0.0, 0.0, 1.306), epsilon = 1e-12);
    assert_relative_eq!(iiwa.home().r, Matrix3::identity(), epsilon = 1e-12);
    // KUKA's axes at zero: z, y, z, −y, z, y, z.
    let axes =
        [Vector3::z(), Vector3::y(), Vector3::z(), -Vector3::y(), Vector3::z(), Vector3::y(), Vector3::z()];
    for (s, a) in iiwa.space_screws().iter().zip(axes) {
        assert_relative_eq!(s.w, a, epsilon = 1e-12);
    }
}

#[test]
fn builtins_and_shared_urdfs_load() {
    for name in builtin::NAMES {
        let c = model::load(name, None).unwrap();
        assert!(c.dof() >= 6, "{name}");
        assert!(c.link_inertias().iter().all(|i| i.mass > 0.0), "{name}: every link has mass");
    }
    let panda = urdf::chain_from_file(&common::shared("robots/panda.urdf"), Some("panda_hand")).unwrap();
    assert_eq!(panda.dof(), 7);
    // The fingers (2 × 0.015 kg) and the hand (0.73 kg) ride on link 7.
    assert_relative_eq!(panda.link_inertias()[6].mass, 0.735522 + 0.73 + 0.03, epsilon = 1e-12);
    let err = urdf::chain_from_file(&common::shared("robots/panda.urdf"), None).unwrap_err().to_string();
    assert!(err.contains("panda_leftfinger") && err.contains("panda_rightfinger"), "{err}");
    let ur5 = urdf::chain_from_file(&common::shared("robots/ur5_robot.urdf"), Some("tool0")).unwrap();
    assert_eq!(ur5.dof(), 6);
}

/// The f32 kernels' check of a chain names the joint or link and the element each number comes
/// from: an origin, a mimic's multiplier or offset, an inertia (for the dynamics alone); f64
/// holds them all.
#[test]
fn numbers_beyond_f32_are_named_by_joint_link_and_element() {
    use screwbatch::layout::Precision;
    let mimic = r#"<mimic joint="j1" multiplier="MULT" offset="OFFSET"/>"#;
    let file = |origin: &str, mult: &str, offset: &str, mass: &str| {
        let j2 = joint("j2", "revolute", "b", "c", &mimic.replace("MULT", mult).replace("OFFSET", offset));
        urdf_with(&format!("{}{j2}", joint("j1", "revolute", "a", "b", "")))
            .replacen(r#"<origin xyz="0 0 0.2"/>"#, &format!(r#"<origin xyz="{origin}"/>"#), 1)
            .replacen(r#"<mass value="1"/>"#, &format!(r#"<mass value="{mass}"/>"#), 1)
    };
    let fine = load(&file("0 0 0.2", "1", "0", "1"), Some("c")).unwrap();
    assert!(fine.check_precision(Precision::F32, true).is_ok());
    for (text, dynamics, fragment) in [
        (file("1e300 0 0", "1", "0", "1"), false, "'t': joint 'j1': its frame at zero (the <origin xyz>"),
        (file("0 0 0.2", "-1e39", "0", "1"), false, "'t': joint 'j2': its <mimic multiplier> is -1e39"),
        (file("0 0 0.2", "2", "1e300", "1"), false, "'t': joint 'j2': its <mimic offset> is 1e300"),
        (file("0 0 0.2", "1", "0", "1e300"), true, "'t': link 'b': its <inertial> <mass value> is 1e300"),
        (
            file("0 0 0.2", "1", "0", "1e30").replacen(
                r#"<origin xyz="0 0 0.1"/>"#,
                r#"<origin xyz="0 0 1e5"/>"#,
                1,
            ),
            true,
            "link 'b': its <inertial> mass times the square of its <origin xyz> is 1e40",
        ),
    ] {
        let chain = load(&text, Some("c")).unwrap();
        assert!(chain.check_precision(Precision::F64, true).is_ok());
        let e = chain.check_precision(Precision::F32, dynamics).unwrap_err().to_string();
        assert!(e.contains(fragment) && e.contains("beyond what f32 holds"), "{e}");
        if dynamics {
            assert!(chain.check_precision(Precision::F32, false).is_ok(), "kinematics take no inertia");
        }
    }
}

/// A URDF in ISO-8859-1 that declares it is read; bytes that are not UTF-8 in a file that
/// declares nothing (or UTF-8, or another encoding) name their line and offset; UTF-16 says so.
#[test]
fn urdf_files_in_latin1_are_decoded_and_others_named() {
    let dir = tempfile::tempdir().unwrap();
    let body = |decl: &str| {
        let mut bytes = decl.as_bytes().to_vec();
        bytes.extend(b"\n<robot name=\"caf\xe9\">\n");
        bytes.extend(
            urdf_with(&joint("j1", "revolute", "a", "b", ""))
                .trim_start_matches("<robot name=\"t\">")
                .as_bytes(),
        );
        bytes
    };
    let latin1 = dir.path().join("latin1.urdf");
    std::fs::write(&latin1, body(r#"<?xml version="1.0" encoding="ISO-8859-1"?>"#)).unwrap();
    assert_eq!(model::load(latin1.to_str().unwrap(), None).unwrap().name(), "caf\u{e9}");
    for (decl, hint) in [
        ("", "declare its encoding (encoding=\"ISO-8859-1\")"),
        (r#"<?xml version="1.0" encoding="UTF-8"?>"#, "declare its encoding"),
        (
            r#"<?xml version='1.0' encoding='EUC-JP'?>"#,
            "declares encoding \"EUC-JP\", which is not read here",
        ),
    ] {
        let path = dir.path().join("bad.urdf");
        let bytes = body(decl);
        std::fs::write(&path, &bytes).unwrap();
        let at = bytes.iter().position(|&b| b == 0xe9).unwrap();
        let e = model::load(path.to_str().unwrap(), None).unwrap_err().to_string();
        assert!(e.contains(&format!("line 2, byte {at} (0xe9): not UTF-8")) && e.contains(hint), "{e}");
    }
    let e = urdf::decode(&[0xff, 0xfe, b'<', 0]).unwrap_err();
    assert!(e.contains("line 1, byte 0 (0xff)") && e.contains("UTF-16"), "{e}");
}

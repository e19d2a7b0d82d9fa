//! Real robot files (`tests/data/urdf`, see its README): every leaf link as the tip.
//!
//! - FK against an independent product of the URDF's own transforms (`common::urdf_product`);
//! - the three Jacobians against central differences of that product;
//! - mimic chains against the same file with the `<mimic>` elements taken out and the mimic
//!   written out as an explicit function of its master;
//! - the dynamics' identities in the independent coordinates;
//! - the fast path and the GPU against the reference.
//!
//! Tolerances: the reference is f64, 1e-12 on poses (a few roundings per joint on ~1 m); central
//! differences with h = 1e-6 have a truncation error of h²/6 |H'''| ≈ 1e-12 and a rounding
//! error of ε/h ≈ 1e-10 per entry: 1e-7. The fast path and the GPU in f32 are held to the
//! tolerances of `gpu_kernels.rs` (poses 5e-6, Jacobians 1e-5), the dynamics to those of
//! `fast.rs` and `gpu_dynamics.rs` (relative 2e-4 of the largest entry).

mod common;

use std::collections::HashMap;

use common::urdf_product;
use nalgebra::{DMatrix, DVector, Matrix4, Vector3};
use screwbatch::Chain;
use screwbatch::batch::{Backend, Joints, Poses, Robot};
use screwbatch::dynamics::{self, Algorithm, Batch, Model};
use screwbatch::kinematics::{Frame, fk_space, jacobian};
use screwbatch::layout::Precision;
use screwbatch::lie::{Pose, Twist};
use screwbatch::model::urdf;

fn corpus() -> Vec<(&'static str, String)> {
    ["pr2", "baxter", "romeo_laas_small", "quadruped", "double_pendulum"]
        .into_iter()
        .map(|n| {
            let path = format!("{}/tests/data/urdf/{n}.urdf", env!("CARGO_MANIFEST_DIR"));
            (n, std::fs::read_to_string(path).unwrap())
        })
        .collect()
}

/// The leaf links, read from the XML apart from the loader.
fn leaves(text: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(text).unwrap();
    let tags = |t: &'static str| doc.root_element().children().filter(move |n| n.has_tag_name(t));
    let parents: Vec<&str> = tags("joint")
        .map(|j| j.children().find(|c| c.has_tag_name("parent")).unwrap().attribute("link").unwrap())
        .collect();
    tags("link")
        .map(|l| l.attribute("name").unwrap())
        .filter(|l| !parents.contains(l))
        .map(String::from)
        .collect()
}

/// Every (file, leaf) pair whose chain has a moving joint, loaded.
fn chains() -> Vec<(&'static str, String, Chain)> {
    let mut out = Vec::new();
    for (name, text) in corpus() {
        for tip in leaves(&text) {
            match urdf::chain_from_str(&text, name, Some(&tip)) {
                Ok(c) => out.push((name, text.clone(), c)),
                Err(screwbatch::Error::NoJoints { .. }) => {}
                Err(e) => panic!("{name}, tip {tip}: {e}"),
            }
        }
    }
    out
}

#[test]
fn every_leaf_with_a_moving_joint_loads() {
    let all = chains();
    let per_file = |f: &str| all.iter().filter(|c| c.0 == f).count();
    // Counted by hand from the files: the leaves not fixed to the root.
    assert_eq!(per_file("double_pendulum"), 1);
    assert_eq!(per_file("quadruped"), 4);
    assert!(per_file("pr2") > 20 && per_file("baxter") > 20 && per_file("romeo_laas_small") > 40);
    // What each file is here for.
    let find = |f: &str, tip: &str| &all.iter().find(|c| c.0 == f && c.2.tip_link() == tip).unwrap().2;
    let pendulum = find("double_pendulum", "link2");
    assert!(pendulum.joints().iter().all(|j| j.limits.is_none() && j.file_limits == Some([0.0, 0.0])));
    assert!(find("quadruped", "FL_contact").joints().iter().any(|j| j.unlimited.is_some()));
    let pr2 = find("pr2", "r_gripper_l_finger_tip_link");
    assert!(pr2.is_coupled() && pr2.chain_joints().len() == pr2.dof() + 1);
    assert!(pr2.joints().iter().any(|j| j.kind == screwbatch::model::JointKind::Prismatic));
    assert!(pr2.joints().iter().any(|j| j.unlimited.as_deref() == Some("continuous")));
    assert!(!pr2.inertia_notes().is_empty() && pr2.inertia_notes().iter().all(|n| !n.fatal));
    // Baxter's right finger mirrors the left (multiplier −1): folded into the screw, uncoupled.
    let baxter = find("baxter", "l_gripper_r_finger_tip");
    assert!(!baxter.is_coupled() && baxter.chain_joints()[7].mimic.is_some());
    assert!(baxter.inertia_notes().iter().any(|n| n.link == "left_gripper"));
    // Romeo's materials hold <texture/> without a file.
    assert!(corpus()[2].1.contains("<texture />"));
}

/// Central differences of `f` at `q`, as the twist of `frame`: `Ḣ H⁻¹`, `H⁻¹ Ḣ`, or the tool
/// origin's `(ω, ṗ)` in base axes.
fn fd_jacobian(f: impl Fn(&[f64]) -> Matrix4<f64>, q: &[f64], frame: Frame) -> DMatrix<f64> {
    let h = 1e-6;
    let pose = Pose::from_matrix(&f(q));
    DMatrix::from_fn(6, q.len(), |r, c| {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[c] += h;
        qm[c] -= h;
        let dh = (f(&qp) - f(&qm)) / (2.0 * h);
        let (dr, dp) = (dh.fixed_view::<3, 3>(0, 0).into_owned(), dh.fixed_view::<3, 1>(0, 3).into_owned());
        let (w, v) = match frame {
            Frame::Space => {
                let w = dr * pose.r.transpose();
                (w, dp - w * pose.p)
            }
            Frame::Body => (pose.r.transpose() * dr, pose.r.transpose() * dp),
            Frame::WorldAligned => (dr * pose.r.transpose(), dp),
        };
        Twist::new(Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]), v).to_vector()[r]
    })
}

#[test]
fn fk_and_jacobians_against_the_urdfs_own_product() {
    let mut rng = common::Rng::fresh("urdf_corpus_fk");
    let products: HashMap<&str, urdf_product::Product> =
        corpus().iter().map(|(n, t)| (*n, urdf_product::Product::new(t))).collect();
    for (file, _, chain) in chains() {
        let tip = chain.tip_link().to_string();
        let product = |q: &[f64]| products[file].fk(&tip, &urdf_product::values(&chain, q));
        for _ in 0..3 {
            let q = rng.configuration(&chain);
            let err = common::amax(&(fk_space(&chain, &q).to_matrix() - product(&q)));
            assert!(err < 1e-12, "{file} {tip}: FK {err:e}");
            for frame in Frame::ALL {
                let err = common::amax(&(jacobian(&chain, &q, frame) - fd_jacobian(product, &q, frame)));
                assert!(err < 1e-7, "{file} {tip}: {} Jacobian vs differences {err:e}", frame.name());
            }
        }
    }
}

/// The file with its `<mimic>` elements taken out: every joint then moves on its own.
fn without_mimics(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(at) = rest.find("<mimic") {
        out.push_str(&rest[..at]);
        rest = &rest[at + rest[at..].find("/>").unwrap() + 2..];
    }
    out + rest
}

/// The links of the chain's branches ([`Chain::branches`]): each branch's last link and every
/// link below it, read from the XML apart from the loader.
fn moved_off_the_chain(text: &str, chain: &Chain) -> Vec<String> {
    let doc = roxmltree::Document::parse(text).unwrap();
    let edges: Vec<(&str, &str)> = doc
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("joint"))
        .map(|j| {
            let link = |t: &str| j.children().find(|c| c.has_tag_name(t)).unwrap().attribute("link").unwrap();
            (link("parent"), link("child"))
        })
        .collect();
    let mut out: Vec<String> = chain.branches().iter().map(|b| b.tip_link().to_string()).collect();
    let mut i = 0;
    while i < out.len() {
        let below: Vec<String> = edges
            .iter()
            .filter(|e| e.0 == out[i])
            .map(|e| e.1.to_string())
            .filter(|l| !out.contains(l))
            .collect();
        out.extend(below);
        i += 1;
    }
    out
}

/// The file with the `<inertial>` elements of `links` taken out.
fn without_inertials(text: &str, links: &[String]) -> String {
    let doc = roxmltree::Document::parse(text).unwrap();
    let mut cuts: Vec<std::ops::Range<usize>> = doc
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("link") && links.iter().any(|l| Some(l.as_str()) == n.attribute("name")))
        .filter_map(|l| l.children().find(|c| c.has_tag_name("inertial")).map(|i| i.range()))
        .collect();
    cuts.sort_by_key(|r| std::cmp::Reverse(r.start));
    let mut out = text.to_string();
    for r in cuts {
        out.replace_range(r, "");
    }
    out
}

/// A chain with a mimic that scales and offsets: j2 follows j1 as 0.5 q + 0.3, both on the
/// chain, and j4 follows j1 too, off the chain's order.
fn scaled_mimic() -> String {
    let link = |n: &str| {
        format!(
            r#"<link name="{n}"><inertial><origin xyz="0.05 0 0.1"/><mass value="1"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial></link>"#
        )
    };
    let joint = |n: &str, kind: &str, p: &str, c: &str, axis: &str, extra: &str| {
        format!(
            r#"<joint name="{n}" type="{kind}"><parent link="{p}"/><child link="{c}"/><origin xyz="0.1 0 0.2" rpy="0.3 0 0"/><axis xyz="{axis}"/><limit lower="-2" upper="2"/>{extra}</joint>"#
        )
    };
    format!(
        r#"<robot name="scaled"><link name="base"/>{}{}{}{}{}{}{}{}</robot>"#,
        link("l1"),
        link("l2"),
        link("l3"),
        link("l4"),
        joint("j1", "revolute", "base", "l1", "0 0 1", ""),
        joint("j2", "revolute", "l1", "l2", "0 1 0", r#"<mimic joint="j1" multiplier="0.5" offset="0.3"/>"#),
        joint("j3", "prismatic", "l2", "l3", "1 0 0", ""),
        joint("j4", "revolute", "l3", "l4", "1 0 1", r#"<mimic joint="j3" multiplier="-2" offset="0.1"/>"#),
    )
}

#[test]
fn mimics_equal_the_chain_with_the_mimic_written_out() {
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    let mut rng = common::Rng::fresh("urdf_corpus_mimic");
    let cases = [
        ("pr2", "r_gripper_l_finger_tip_link"),
        ("pr2", "l_gripper_r_finger_tip_link"),
        ("baxter", "r_gripper_r_finger_tip"),
        ("scaled", "l4"),
    ];
    let files: HashMap<&str, String> = corpus().into_iter().chain([("scaled", scaled_mimic())]).collect();
    for (file, tip) in cases {
        let text = &files[file];
        let coupled = urdf::chain_from_str(text, file, Some(tip)).unwrap();
        let free = without_mimics(&without_inertials(text, &moved_off_the_chain(text, &coupled)));
        let free = urdf::chain_from_str(&free, file, Some(tip)).unwrap();
        assert!(coupled.dof() < free.dof() || file == "baxter", "{file} {tip}");
        let (model, free_model) = (Model::new(&coupled), Model::new(&free));
        let branches: Vec<Model> = coupled.branches().iter().map(Model::new).collect();
        for _ in 0..5 {
            let q = rng.configuration(&coupled);
            let qd = rng.configuration(&coupled);
            let qdd = rng.configuration(&coupled);
            // The mimic as an explicit function of its master, by name.
            let explicit = |q: &[f64], rate: bool| -> Vec<f64> {
                free.joints()
                    .iter()
                    .map(|f| {
                        let at =
                            |name: &str| q[coupled.joints().iter().position(|c| c.name == name).unwrap()];
                        match coupled
                            .chain_joints()
                            .iter()
                            .find(|j| j.name == f.name)
                            .and_then(|j| j.mimic.as_ref())
                        {
                            Some(m) => m.multiplier * at(&m.joint) + if rate { 0.0 } else { m.offset },
                            None => at(&f.name),
                        }
                    })
                    .collect()
            };
            let (qf, qdf, qddf) = (explicit(&q, false), explicit(&qd, true), explicit(&qdd, true));
            let err = common::amax(&(fk_space(&coupled, &q).to_matrix() - fk_space(&free, &qf).to_matrix()));
            assert!(err < 1e-12, "{file} {tip}: FK {err:e}");
            // J_q = J_θ G, M = Gᵀ M_θ G, τ = Gᵀ τ_θ, with G = ∂θ/∂q by differences of `explicit`.
            let g = DMatrix::from_fn(free.dof(), coupled.dof(), |r, c| {
                let mut e = vec![0.0; coupled.dof()];
                e[c] = 1.0;
                explicit(&e, true)[r]
            });
            for frame in Frame::ALL {
                let err = common::amax(&(jacobian(&coupled, &q, frame) - jacobian(&free, &qf, frame) * &g));
                assert!(err < 1e-12, "{file} {tip}: {} Jacobian {err:e}", frame.name());
            }
            // The chain's own links: less its branches, which the free file holds without mass
            // (`branches_off_the_chain_move_with_their_coordinates` checks them).
            let m = branches.iter().fold(dynamics::crba(&model, &q), |m, b| m - dynamics::crba(b, &q));
            let m_free = g.transpose() * dynamics::crba(&free_model, &qf) * &g;
            assert!(common::amax(&(&m - m_free)) < 1e-12 * m.abs().max().max(1.0), "{file} {tip}: M");
            let tau = branches.iter().fold(dynamics::rnea(&model, &q, &qd, &qdd, &gravity), |t, b| {
                t - dynamics::rnea(b, &q, &qd, &qdd, &gravity)
            });
            let tau_free = g.transpose() * dynamics::rnea(&free_model, &qf, &qdf, &qddf, &gravity);
            assert!(common::amax(&(&tau - tau_free)) < 1e-10 * tau.abs().max().max(1.0), "{file} {tip}: τ");
        }
    }
}

/// The chains of (file, tip) pairs of the corpus, of [`scaled_mimic`] ("scaled"), or of the
/// built-in Panda's file ("panda").
fn load(pairs: &[(&str, &str)]) -> Vec<Chain> {
    let panda = screwbatch::model::builtin::urdf_source("panda").unwrap().to_string();
    let files: HashMap<&str, String> =
        corpus().into_iter().chain([("scaled", scaled_mimic()), ("panda", panda)]).collect();
    pairs.iter().map(|(file, tip)| urdf::chain_from_str(&files[file], file, Some(tip)).unwrap()).collect()
}

#[test]
fn dynamics_identities_in_the_independent_coordinates() {
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    let mut rng = common::Rng::fresh("urdf_corpus_dynamics");
    let cases = load(&[
        ("scaled", "l4"),
        ("pr2", "r_gripper_l_finger_tip_link"),
        ("baxter", "l_gripper_r_finger_tip"),
        ("double_pendulum", "link2"),
        ("panda", "panda_rightfinger"),
    ]);
    for chain in &cases {
        let model = Model::new(chain);
        for _ in 0..5 {
            let (q, qd, qdd) = (rng.configuration(chain), rng.configuration(chain), rng.configuration(chain));
            let m = dynamics::crba(&model, &q);
            let qdv = DVector::from_column_slice(&qd);
            let scale = m.abs().max().max(1.0);
            // ½ q̇ᵀ M q̇ is the kinetic energy of the links' twists.
            let ke = dynamics::kinetic_energy(&model, &q, &qd);
            assert!(
                (0.5 * qdv.dot(&(&m * &qdv)) - ke).abs() < 1e-10 * ke.max(1.0),
                "{}: energy",
                chain.name()
            );
            // τ = M q̈ + h, and ABA inverts RNEA.
            let tau = dynamics::rnea(&model, &q, &qd, &qdd, &gravity);
            let h = dynamics::rnea(&model, &q, &qd, &vec![0.0; chain.dof()], &gravity);
            let err = common::amax(&(&tau - (&m * DVector::from_column_slice(&qdd) + &h)));
            assert!(err < 1e-9 * scale, "{}: M q̈ + h vs RNEA {err:e}", chain.name());
            let back = dynamics::aba(&model, &q, &qd, tau.as_slice(), &gravity).unwrap();
            let err = common::amax(&(back - DVector::from_column_slice(&qdd)));
            assert!(err < 1e-6, "{}: ABA after RNEA {err:e}", chain.name());
            // Power: d/dt (T + V) = q̇ᵀ τ along (q, q̇, q̈), by central differences in time.
            let energy = |t: f64| {
                let qt: Vec<f64> = (0..q.len()).map(|i| q[i] + t * qd[i] + 0.5 * t * t * qdd[i]).collect();
                let vt: Vec<f64> = (0..q.len()).map(|i| qd[i] + t * qdd[i]).collect();
                dynamics::kinetic_energy(&model, &qt, &vt) + dynamics::potential_energy(&model, &qt, &gravity)
            };
            let dt = 1e-5;
            let power = (energy(dt) - energy(-dt)) / (2.0 * dt);
            let err = (power - qdv.dot(&tau)).abs();
            assert!(
                err < 1e-5 * qdv.dot(&tau).abs().max(1.0),
                "{}: power {power} vs {}",
                chain.name(),
                qdv.dot(&tau)
            );
        }
    }
}

/// The kinetic and potential energy of every link of the file at `(q, q̇)`, from the file's own
/// poses (`urdf_product`, joints off the chain moving as their `<mimic>` says, or held at zero)
/// and its own `<inertial>`s: `½ m |ċ|² + ½ ωᵀ R I Rᵀ ω` and `−m gᵀ c`, with the centre's
/// velocity `ċ` and `ω` (from `Ṙ Rᵀ`) by central differences in time.
fn tree_energy(
    product: &urdf_product::Product,
    chain: &Chain,
    q: &[f64],
    qd: &[f64],
    gravity: &Vector3<f64>,
) -> (f64, f64) {
    let h = 1e-6;
    let at = |t: f64| -> HashMap<String, f64> {
        let qt: Vec<f64> = q.iter().zip(qd).map(|(x, v)| x + t * v).collect();
        product.all_values(chain, &qt)
    };
    let (now, plus, minus) = (at(0.0), at(h), at(-h));
    let (mut kinetic, mut potential) = (0.0, 0.0);
    for b in &product.inertials {
        let [h0, hp, hm] = [&now, &plus, &minus].map(|v| product.fk(&b.link, v));
        let centre = |m: &Matrix4<f64>| (m * b.com.push(1.0)).xyz();
        let rot = |m: &Matrix4<f64>| m.fixed_view::<3, 3>(0, 0).into_owned();
        let cdot = (centre(&hp) - centre(&hm)) / (2.0 * h);
        let w = (rot(&hp) - rot(&hm)) / (2.0 * h) * rot(&h0).transpose();
        let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
        let r = rot(&h0);
        kinetic +=
            0.5 * b.mass * cdot.norm_squared() + 0.5 * omega.dot(&(r * b.inertia * r.transpose() * omega));
        potential -= b.mass * gravity.dot(&centre(&h0));
    }
    (kinetic, potential)
}

/// Tree dynamics: where a joint off the chain follows a coordinate (the other finger of a
/// mimic gripper), its links move with `q`, and the chain's `M` and `τ` hold them, as
/// Pinocchio's do. Against the file's own energies (`tree_energy`), apart from the chain code:
/// `½ q̇ᵀ M q̇ = T`, and the gravity torques `rnea(q, 0, 0) = ∂V/∂q`; then the reference's
/// power identity `q̇ᵀ τ = d(T + V)/dt` along a motion, with the file's energies. A chain whose
/// fingers no coordinate drives (the Panda's hand) and one without branches hold the same.
///
/// Tolerances: the energies' differences in time (h = 1e-6) err by ~ε/h ≈ 2e-10 of the speeds,
/// so 1e-7 of the energy; the gravity torques by differences of V (h = 1e-6), 1e-6 of the
/// largest; the power by differences of the energy in time (dt = 1e-4, itself from differences):
/// 1e-4 of the largest of |q̇ᵀτ| and 1.
#[test]
fn branches_off_the_chain_move_with_their_coordinates() {
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    let mut rng = common::Rng::fresh("urdf_corpus_branches");
    let panda = screwbatch::model::builtin::urdf_source("panda").unwrap().to_string();
    let files: HashMap<&str, String> = corpus().into_iter().chain([("panda", panda)]).collect();
    let cases = [
        ("panda", "panda_leftfinger", 1),
        ("panda", "panda_rightfinger", 1),
        ("panda", "panda_hand", 0),
        ("pr2", "r_gripper_l_finger_tip_link", 4),
        ("baxter", "l_gripper_r_finger_tip", 1),
        ("double_pendulum", "link2", 0),
    ];
    for (file, tip, branches) in cases {
        let text = &files[file];
        let chain = urdf::chain_from_str(text, file, Some(tip)).unwrap();
        assert_eq!(chain.branches().len(), branches, "{file} {tip}: branches");
        let (product, model) = (urdf_product::Product::new(text), Model::new(&chain));
        for _ in 0..4 {
            let (q, qd, qdd) =
                (rng.configuration(&chain), rng.configuration(&chain), rng.configuration(&chain));
            let (kinetic, _) = tree_energy(&product, &chain, &q, &qd, &gravity);
            let m = dynamics::crba(&model, &q);
            let qdv = DVector::from_column_slice(&qd);
            let quadratic = 0.5 * qdv.dot(&(&m * &qdv));
            assert!(
                (quadratic - kinetic).abs() < 1e-7 * kinetic.max(1e-3),
                "{file} {tip}: ½ q̇ᵀ M q̇ = {quadratic}, the file's links' kinetic energy {kinetic}"
            );
            let zero = vec![0.0; chain.dof()];
            let g = dynamics::rnea(&model, &q, &zero, &zero, &gravity);
            let dv = DVector::from_fn(chain.dof(), |i, _| {
                let h = 1e-6;
                let mut e = vec![0.0; chain.dof()];
                e[i] = 1.0;
                let v = |s: f64| {
                    let qs: Vec<f64> = q.iter().zip(&e).map(|(x, d)| x + s * d).collect();
                    tree_energy(&product, &chain, &qs, &zero, &gravity).1
                };
                (v(h) - v(-h)) / (2.0 * h)
            });
            let scale = g.abs().max().max(1.0);
            assert!(
                common::amax(&(&g - &dv)) < 1e-6 * scale,
                "{file} {tip}: gravity torques {g} vs ∂V/∂q {dv}"
            );
            // The power identity, the energies the file's own.
            let tau = dynamics::rnea(&model, &q, &qd, &qdd, &gravity);
            let energy = |t: f64| {
                let qt: Vec<f64> = (0..q.len()).map(|i| q[i] + t * qd[i] + 0.5 * t * t * qdd[i]).collect();
                let vt: Vec<f64> = (0..q.len()).map(|i| qd[i] + t * qdd[i]).collect();
                let (k, v) = tree_energy(&product, &chain, &qt, &vt, &gravity);
                k + v
            };
            let dt = 1e-4;
            let power = (energy(dt) - energy(-dt)) / (2.0 * dt);
            let expected = qdv.dot(&tau);
            assert!(
                (power - expected).abs() < 1e-4 * expected.abs().max(1.0),
                "{file} {tip}: d(T + V)/dt = {power}, q̇ᵀτ = {expected}"
            );
        }
    }
}

/// The largest entry of `a − b` over the largest of `b` (and 1).
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    common::max_abs_diff(a, b) / scale
}

/// The largest `|M (q̈ − q̈_ref)|` over `1 + max(|τ|, |b|)` per configuration, `b = rnea(q, q̇, 0)`.
fn torque_space_error(
    chain: &Chain,
    (q, qd): (&[f64], &[f64]),
    qdd: &[f64],
    reference: &[f64],
    tau: &[f64],
    gravity: &Vector3<f64>,
) -> f64 {
    let n = chain.dof();
    let model = Model::new(chain);
    common::worst((0..q.len() / n).map(|i| {
        let r = i * n..(i + 1) * n;
        let m = dynamics::crba(&model, &q[r.clone()]);
        let delta =
            DVector::from_iterator(n, qdd[r.clone()].iter().zip(&reference[r.clone()]).map(|(a, b)| a - b));
        let b = dynamics::rnea(&model, &q[r.clone()], &qd[r.clone()], &vec![0.0; n], gravity);
        let scale = 1.0 + tau[r].iter().chain(b.iter()).fold(0.0f64, |m, x| m.max(x.abs()));
        common::amax(&(m * delta)) / scale
    }))
}

#[test]
fn every_backend_agrees_with_the_reference_on_real_files() {
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    let mut rng = common::Rng::fresh("urdf_corpus_backends");
    let cases = load(&[
        ("scaled", "l4"),
        ("pr2", "r_gripper_l_finger_tip_link"),
        ("baxter", "l_gripper_r_finger_tip"),
        ("quadruped", "FL_contact"),
        ("romeo_laas_small", "l_gripper"),
        ("panda", "panda_leftfinger"),
    ]);
    let ctx = common::gpu::shared();
    for chain in &cases {
        let n = 37; // not a multiple of a workgroup or of the lanes
        let q: Vec<f64> = (0..n).flat_map(|_| rng.configuration(chain)).collect();
        let qd: Vec<f64> = (0..n).flat_map(|_| rng.configuration(chain)).collect();
        let qdd: Vec<f64> = (0..n).flat_map(|_| rng.configuration(chain)).collect();
        let joints = Joints::borrowed(&q, chain.dof()).unwrap();
        let fast = Robot::new(chain, &Backend::Fast).unwrap();
        let gpus: Vec<(Precision, Robot)> = match ctx {
            Some(ctx) => [Precision::F32, Precision::F64]
                .into_iter()
                .filter(|&p| p == Precision::F32 || common::gpu::has_f64(ctx))
                .map(|p| {
                    (p, Robot::new(chain, &Backend::Gpu { context: ctx.clone(), precision: p }).unwrap())
                })
                .collect(),
            None => Vec::new(),
        };
        for frame in Frame::ALL {
            // Per configuration the pose (a row-major 4x4), then the Jacobian (row-major 6 × dof),
            // as the batched API lays them out; compared relative to the largest entry.
            let reference: Vec<f64> = q
                .chunks_exact(chain.dof())
                .flat_map(|qi| {
                    let pose = Poses::from_poses(&[fk_space(chain, qi)]).into_vec();
                    let j = jacobian(chain, qi, frame).transpose();
                    pose.into_iter().chain(j.as_slice().to_vec())
                })
                .collect();
            let items = |robot: &Robot| {
                let (poses, jacobians) = robot.jacobian(&joints, frame).unwrap();
                let (p, j) = (poses.as_slice(), jacobians.as_slice());
                let k = 6 * chain.dof();
                (0..n)
                    .flat_map(|i| p[16 * i..16 * i + 16].iter().chain(&j[k * i..k * i + k]).copied())
                    .collect::<Vec<_>>()
            };
            let err = relative(&items(&fast), &reference);
            assert!(err < 1e-5, "{}: fast {} Jacobian {err:e}", chain.name(), frame.name());
            for (precision, gpu) in &gpus {
                let tol = if *precision == Precision::F32 { 1e-5 } else { 1e-12 };
                let err = relative(&items(gpu), &reference);
                assert!(
                    err < tol,
                    "{}: GPU {} {} Jacobian {err:e}",
                    chain.name(),
                    precision.name(),
                    frame.name()
                );
            }
        }
        for algo in [Algorithm::Rnea, Algorithm::Crba, Algorithm::Aba] {
            let x = if algo == Algorithm::Aba {
                dynamics::run_cpu(
                    chain,
                    Algorithm::Rnea,
                    &Batch { q: &q, qd: &qd, qdd_or_tau: &qdd },
                    &gravity,
                )
                .unwrap()
            } else {
                qdd.clone()
            };
            let batch = Batch { q: &q, qd: &qd, qdd_or_tau: &x };
            let on_joints = |run: &dyn Fn(&Chain, Algorithm, &Batch) -> screwbatch::Result<Vec<f64>>| {
                dynamics::batch::run_coupled(chain, algo, &batch, run)
            };
            let fast = on_joints(&|part, a, b| {
                screwbatch::fast::dynamics::run(
                    &screwbatch::fast::dynamics::FastModel::new(part, &gravity),
                    a,
                    b,
                )
            });
            let reference = match dynamics::run_cpu(chain, algo, &batch, &gravity) {
                Ok(r) => r,
                Err(e) => {
                    // Romeo's gripper link has no mass: no backend has a forward dynamics there.
                    assert!(fast.is_err() && e.to_string().contains("mass"), "{}: {e}", chain.name());
                    continue;
                }
            };
            let fast = fast.unwrap();
            // ABA's q̈ errs by up to cond(M) times its torque-space error (a light finger on a heavy
            // arm): it is held in torque space, |M Δq̈| against the torques in play, as in
            // tests/common/dynamics.rs; RNEA and CRBA relative to their largest entry.
            let error = |out: &[f64]| match algo {
                Algorithm::Aba => torque_space_error(chain, (&q, &qd), out, &reference, &x, &gravity),
                _ => relative(out, &reference),
            };
            let tol = if algo == Algorithm::Aba { 3e-5 * (chain.dof() as f64 / 7.0).max(1.0) } else { 2e-4 };
            let err = error(&fast);
            assert!(err < tol, "{}: fast {} {err:e}", chain.name(), algo.name());
            // The GPU in f32, and in f64 where the adapter has it (1e-9: the reference's own
            // arithmetic, with `tests/common/dynamics.rs`'s margin for the host's reduction).
            for precision in [screwbatch::gpu::Precision::F32, screwbatch::gpu::Precision::F64] {
                let Some(ctx) = ctx else { break };
                if precision == screwbatch::gpu::Precision::F64 && !common::gpu::has_f64(ctx) {
                    continue;
                }
                let out = on_joints(&|part, a, b| {
                    let gd = screwbatch::gpu::GpuDynamics::new(ctx, part, &gravity, precision)?;
                    screwbatch::gpu::dynamics::run(ctx, &gd, a, b)
                })
                .unwrap();
                let tol = if precision == screwbatch::gpu::Precision::F64 { 1e-9 } else { tol };
                let err = error(&out);
                assert!(err < tol, "{}: GPU {} {} {err:e}", chain.name(), precision.name(), algo.name());
            }
        }
    }
}

/// Inverse kinematics in the independent coordinates of coupled chains: the fast path's and the
/// GPU's solutions reach their targets as the reference measures them, within the limits of the
/// coordinates and of the mimics.
#[test]
fn ik_on_coupled_chains() {
    use screwbatch::gpu::ik::GpuIkOptions;
    use screwbatch::kinematics::ik::{IkOptions, pose_error};
    let mut rng = common::Rng::fresh("urdf_corpus_ik");
    let ctx = common::gpu::context();
    for (chain, backend) in load(&[("scaled", "l4"), ("pr2", "r_gripper_l_finger_tip_link")])
        .into_iter()
        .flat_map(|c| [(c.clone(), "cpu"), (c, "gpu")])
        .filter(|(_, b)| *b == "cpu" || ctx.is_some())
    {
        assert!(chain.is_coupled());
        let targets: Vec<Pose> = (0..61).map(|_| fk_space(&chain, &rng.configuration(&chain))).collect();
        let seed = rng.next_u64();
        let found = match (backend, ctx) {
            ("gpu", Some(ctx)) => {
                let gc =
                    screwbatch::gpu::GpuChain::new(ctx, &chain, screwbatch::gpu::Precision::F32).unwrap();
                let options = GpuIkOptions::for_precision(screwbatch::gpu::Precision::F32);
                screwbatch::gpu::ik::solve_batch(ctx, &gc, &targets, 16, seed, &options).unwrap()
            }
            _ => screwbatch::fast::ik::solve_batch(&chain, &targets, 16, seed, &IkOptions::f32()).unwrap(),
        };
        let mut converged = 0;
        for (s, t) in found.iter().zip(&targets) {
            chain.check_configuration(&s.q, "solution", 0, true).unwrap();
            let e = pose_error(&fk_space(&chain, &s.q), t);
            let (p, o) = (e.fixed_rows::<3>(3).norm(), e.fixed_rows::<3>(0).norm());
            assert!(
                (p - s.position_error).abs() <= 2e-6 && (o - s.orientation_error).abs() <= 2e-5,
                "{} {backend}",
                chain.name()
            );
            if s.converged {
                converged += 1;
                assert!(p <= 1e-5 && o <= 1e-4, "{} {backend}: {p:e} m, {o:e} rad", chain.name());
            }
        }
        let rate = converged as f64 / targets.len() as f64;
        assert!(rate >= 0.9, "{} {backend}: {converged}/{} reached", chain.name(), targets.len());
    }
}

//! Forward kinematics three ways, and the Jacobians against finite differences.

mod common;

use common::{Rng, random_chain};
use nalgebra::{DMatrix, Vector3};
use screwbatch::kinematics::{Frame, fk_body, fk_links, fk_links_body, fk_space, jacobian};
use screwbatch::lie::Twist;
use screwbatch::model::{self, urdf};

fn urdf_product_fk(text: &str, tip: &str, chain: &screwbatch::Chain, q: &[f64]) -> nalgebra::Matrix4<f64> {
    common::urdf_product::fk(text, tip, &common::urdf_product::values(chain, q))
}

#[test]
fn fk_space_body_and_urdf_product_agree() {
    let mut rng = Rng::fresh("fk_three_ways");
    let shared_panda = std::fs::read_to_string(common::shared("robots/panda.urdf")).unwrap();
    let shared_ur5 = std::fs::read_to_string(common::shared("robots/ur5_robot.urdf")).unwrap();
    let cases: Vec<(String, &str)> = vec![
        (model::builtin::urdf_source("panda").unwrap().into(), "panda_hand"),
        (model::builtin::urdf_source("ur5e").unwrap().into(), "tool0"),
        (model::builtin::urdf_source("iiwa14").unwrap().into(), "iiwa_link_ee"),
        (shared_panda, "panda_link8"),
        (shared_ur5, "tool0"),
    ];
    for (text, tip) in &cases {
        let chain = urdf::chain_from_str(text, tip, Some(tip)).unwrap();
        for _ in 0..200 {
            let q = rng.configuration(&chain);
            let space = fk_space(&chain, &q).to_matrix();
            let body = fk_body(&chain, &q).to_matrix();
            let plain = urdf_product_fk(text, tip, &chain, &q);
            assert!((space - body).abs().max() < 1e-12, "{tip}: space vs body at {q:?}");
            assert!((space - plain).abs().max() < 1e-12, "{tip}: space vs URDF product at {q:?}");
            let links = fk_links(&chain, &q);
            assert!((links.last().unwrap().to_matrix() - space).abs().max() < 1e-15);
            for (a, b) in links.iter().zip(fk_links_body(&chain, &q)) {
                assert!(
                    (a.to_matrix() - b.to_matrix()).abs().max() < 1e-12,
                    "{tip}: link frames, space vs body form"
                );
            }
        }
    }
}

/// The factored product of exponentials of the batched kernels (identity 2 of section 1.7) is
/// the space product, to rounding, at every joint frame and the tip: on random chains (revolute and prismatic, random axes), on
/// axes along ±x and ±z (the other branch of the frame construction), and on a helical joint.
#[test]
fn z_factors_reproduce_the_space_product() {
    let mut rng = Rng::fresh("z_factors");
    let mut chains: Vec<screwbatch::Chain> = (1..=9).map(|n| random_chain(&mut rng, n)).collect();
    let mut aligned = random_chain(&mut rng, 4);
    let helical = Twist::new(Vector3::new(0.0, 0.6, 0.8), Vector3::new(0.1, 0.2, -0.3));
    let axes = [
        Twist::revolute(&Vector3::x(), &Vector3::new(0.0, 0.2, 0.3)),
        Twist::revolute(&-Vector3::x(), &Vector3::new(0.1, 0.0, 0.3)),
        Twist::prismatic(&Vector3::x()),
        helical,
    ];
    aligned = screwbatch::Chain::new(
        "aligned".into(),
        "base".into(),
        "tip".into(),
        aligned.joints().to_vec(),
        axes.to_vec(),
        aligned.link_homes().to_vec(),
        *aligned.home(),
        aligned.link_inertias().to_vec(),
    );
    chains.push(aligned);
    for name in ["panda", "ur5e", "iiwa14"] {
        chains.push(model::load(name, None).unwrap());
    }
    for chain in &chains {
        let factors = screwbatch::kinematics::ZFactors::new(chain);
        for _ in 0..100 {
            let q = rng.configuration(chain);
            for (a, b) in factors.links(&q).iter().zip(fk_links(chain, &q)) {
                let err = (a.to_matrix() - b.to_matrix()).abs().max();
                assert!(err < 1e-12, "{}: factored vs space product, {err:e} at {q:?}", chain.name());
            }
        }
    }
}

#[test]
fn link_frames_follow_the_urdf() {
    let mut rng = Rng::fresh("link_frames");
    let text = model::builtin::urdf_source("panda").unwrap();
    let chain = model::load("panda", None).unwrap();
    let q = rng.configuration(&chain);
    let links = fk_links(&chain, &q);
    for (i, joint) in chain.joints().iter().enumerate() {
        let expected = urdf_product_fk(text, &joint.child_link, &chain, &q);
        assert!((links[i].to_matrix() - expected).abs().max() < 1e-12, "{}", joint.child_link);
    }
}

/// Central differences of FK, turned into the twist of each frame.
fn finite_difference_jacobian(chain: &screwbatch::Chain, q: &[f64], frame: Frame) -> DMatrix<f64> {
    let h = 1e-6;
    let pose = fk_space(chain, q);
    DMatrix::from_fn(6, chain.dof(), |r, c| {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[c] += h;
        qm[c] -= h;
        let dh = (fk_space(chain, &qp).to_matrix() - fk_space(chain, &qm).to_matrix()) / (2.0 * h);
        let twist = match frame {
            Frame::Space => Twist::vee(&(dh * pose.inverse().to_matrix())),
            Frame::Body => Twist::vee(&(pose.inverse().to_matrix() * dh)),
            Frame::WorldAligned => {
                let s = Twist::vee(&(dh * pose.inverse().to_matrix()));
                Twist::new(s.w, dh.fixed_view::<3, 1>(0, 3).into())
            }
        };
        twist.to_vector()[r]
    })
}

#[test]
fn jacobians_match_finite_differences() {
    let mut rng = Rng::fresh("jacobian_fd");
    let mut chains: Vec<_> =
        ["panda", "ur5e", "iiwa14"].iter().map(|n| model::load(n, None).unwrap()).collect();
    for n in [1, 2, 7, 12, 32] {
        chains.push(random_chain(&mut rng, n));
    }
    for chain in &chains {
        for _ in 0..20 {
            let q = rng.configuration(chain);
            for frame in Frame::ALL {
                let j = jacobian(chain, &q, frame);
                let fd = finite_difference_jacobian(chain, &q, frame);
                let err = (&j - &fd).abs().max();
                assert!(err < 1e-7, "{} {:?}: |J − FD| = {err:e}", chain.name(), frame);
            }
        }
    }
}

#[test]
fn space_jacobian_is_adjoint_of_body() {
    let mut rng = Rng::fresh("js_ad_jb");
    for chain in [model::load("panda", None).unwrap(), random_chain(&mut rng, 9)] {
        for _ in 0..50 {
            let q = rng.configuration(&chain);
            let h = fk_space(&chain, &q);
            let js = jacobian(&chain, &q, Frame::Space);
            let jb = jacobian(&chain, &q, Frame::Body);
            assert!((&js - h.adjoint() * &jb).abs().max() < 1e-12);
            // The world-aligned linear rows are v_s + ω_s × p.
            let jwa = jacobian(&chain, &q, Frame::WorldAligned);
            for c in 0..chain.dof() {
                let s = Twist::from_vector(&js.column(c).fixed_rows::<6>(0).into());
                let lin: Vector3<f64> = s.v + s.w.cross(&h.p);
                assert!((jwa.fixed_view::<3, 1>(3, c) - lin).abs().max() < 1e-12);
            }
        }
    }
}

/// The text's planar 2R arm, by hand: tip at (l1 c1 + l2 c12, l1 s1 + l2 s12).
#[test]
fn planar_two_link_golden() {
    let (l1, l2) = (0.7, 0.4);
    let urdf = format!(
        r#"<robot name="2r"><link name="a"/><link name="b"/><link name="c"/><link name="t"/>
        <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
        <joint name="j2" type="continuous"><parent link="b"/><child link="c"/><origin xyz="{l1} 0 0"/><axis xyz="0 0 1"/></joint>
        <joint name="f" type="fixed"><parent link="c"/><child link="t"/><origin xyz="{l2} 0 0"/></joint></robot>"#
    );
    let chain = urdf::chain_from_str(&urdf, "2r", None).unwrap();
    let (a, b) = (0.3_f64, -1.1_f64);
    let p = fk_space(&chain, &[a, b]).p;
    approx::assert_relative_eq!(
        p,
        Vector3::new(l1 * a.cos() + l2 * (a + b).cos(), l1 * a.sin() + l2 * (a + b).sin(), 0.0),
        epsilon = 1e-15
    );
    let j = jacobian(&chain, &[a, b], Frame::WorldAligned);
    // ∂p/∂θ2 = l2 (−s12, c12).
    approx::assert_relative_eq!(j[(3, 1)], -l2 * (a + b).sin(), epsilon = 1e-15);
    approx::assert_relative_eq!(j[(4, 1)], l2 * (a + b).cos(), epsilon = 1e-15);
}

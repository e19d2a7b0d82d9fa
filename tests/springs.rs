//! Chapter 3's spatial spring and damper on the f64 reference: eq. (3.15) against the energy's
//! differential, the analytic cases the text names, and the power at every port.

mod common;

use common::Rng;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use screwbatch::batch::Poses;
use screwbatch::lie::damper::DamperError;
use screwbatch::lie::spring::SpringError;
use screwbatch::lie::{Damper, Pose, Spring, Twist};

/// A random symmetric positive-definite 3x3 of eigenvalues in [lo, hi], rotated.
fn spd(rng: &mut Rng, lo: f64, hi: f64) -> Matrix3<f64> {
    let q = rng.pose(0.0).r;
    let d =
        Matrix3::from_diagonal(&Vector3::new(rng.uniform(lo, hi), rng.uniform(lo, hi), rng.uniform(lo, hi)));
    let k = q * d * q.transpose();
    (k + k.transpose()) * 0.5
}

fn symmetric(rng: &mut Rng, scale: f64) -> Matrix3<f64> {
    let a = Matrix3::from_fn(|_, _| rng.uniform(-scale, scale));
    (a + a.transpose()) * 0.5
}

/// A spring with every term present: K_o, K_t positive definite, K_c symmetric of either sign.
fn spring(rng: &mut Rng) -> Spring {
    Spring::new(spd(rng, 0.5, 20.0), spd(rng, 10.0, 500.0), symmetric(rng, 5.0)).unwrap()
}

/// Body i moved by `e` along its own twist: `H exp(ẽ)`.
fn moved(h: &Pose, e: &Vector6<f64>) -> Pose {
    *h * Pose::exp(&Twist::from_vector(e))
}

/// `−dV` along each unit twist of body i, by central differences through the exponential.
fn minus_dv(s: &Spring, h: &Pose) -> Vector6<f64> {
    let eps = 1e-5;
    Vector6::from_fn(|k, _| {
        let e = Vector6::from_fn(|j, _| if j == k { eps } else { 0.0 });
        -(s.energy(&moved(h, &e)) - s.energy(&moved(h, &-e))) / (2.0 * eps)
    })
}

#[test]
fn the_wrench_is_minus_the_energy_differential_along_each_twist() {
    let mut rng = Rng::fresh("spring_wrench_is_minus_dv");
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let s = spring(&mut rng);
        let h = rng.pose(0.5);
        let (want, got) = (minus_dv(&s, &h), s.wrench(&h).to_vector());
        // Central differences at ε = 1e-5: truncation ε²·V‴ (V‴ ~ the stiffnesses, 500 at most,
        // times the 0.5 m offsets) ~ 1e-7, rounding 1e-16·V/ε ~ 1e-9.
        let err = (want - got).amax() / (1.0 + got.amax());
        worst = worst.max(err);
        assert!(err < 1e-6, "at {h:?}: −dV {want:?}, eq. (3.15) {got:?}");
    }
    eprintln!("worst relative difference {worst:e}");
}

#[test]
fn the_energy_is_zero_at_rest_and_positive_elsewhere() {
    let mut rng = Rng::fresh("spring_energy_positive");
    for _ in 0..500 {
        // Without coupling, V = ¼ pᵀ(K_t + R K_t Rᵀ) p + (1 − cos θ) uᵀ K_o u > 0 away from rest.
        let s = Spring::new(spd(&mut rng, 0.1, 10.0), spd(&mut rng, 0.1, 10.0), Matrix3::zeros()).unwrap();
        assert_eq!(s.energy(&Pose::identity()), 0.0);
        let h = rng.pose(1.0);
        assert!(s.energy(&h) > 0.0, "V = {} at {h:?}", s.energy(&h));
        assert!(s.wrench(&Pose::identity()).to_vector().amax() == 0.0);
    }
    for _ in 0..200 {
        // With coupling, where the 6x6 stiffness [[K_o, K_c], [K_c, K_t]] is positive definite:
        // positive near rest, where the quadratic form rules.
        let (k_o, k_t) = (spd(&mut rng, 5.0, 10.0), spd(&mut rng, 5.0, 10.0));
        let s = Spring::new(k_o, k_t, symmetric(&mut rng, 1.0)).unwrap();
        let h = Pose::exp(&Twist::new(rng.vector(0.01), rng.vector(0.01)));
        assert!(s.energy(&h) > 0.0, "V = {} at {h:?}", s.energy(&h));
    }
}

#[test]
fn near_rest_the_energy_is_the_quadratic_form_of_the_three_stiffnesses() {
    let mut rng = Rng::fresh("spring_quadratic_form");
    for _ in 0..100 {
        let s = spring(&mut rng);
        let mut k = Matrix6::zeros();
        k.fixed_view_mut::<3, 3>(0, 0).copy_from(&s.k_o);
        k.fixed_view_mut::<3, 3>(0, 3).copy_from(&s.k_c);
        k.fixed_view_mut::<3, 3>(3, 0).copy_from(&s.k_c);
        k.fixed_view_mut::<3, 3>(3, 3).copy_from(&s.k_t);
        let x = Vector6::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let eps = 1e-4;
        let v = s.energy(&Pose::exp(&Twist::from_vector(&(x * eps))));
        let quadratic = 0.5 * eps * eps * x.dot(&(k * x));
        // The cubic terms are a relative ε = 1e-4 of the quadratic one.
        assert!((v - quadratic).abs() <= 1e-3 * quadratic.abs() + 1e-14, "V {v:e}, ½ xᵀKx {quadratic:e}");
    }
}

#[test]
fn a_translational_spring_is_hookes_law_and_a_rotational_one_stores_k_one_minus_cos() {
    let mut rng = Rng::fresh("spring_hooke");
    for _ in 0..100 {
        let k = rng.uniform(1.0, 1000.0);
        // Hooke's ½ k |p|², whatever the relative rotation, with K_o = 0.
        let hooke = Spring::new(Matrix3::zeros(), Matrix3::identity() * k, Matrix3::zeros()).unwrap();
        let h = rng.pose(1.0);
        let want = 0.5 * k * h.p.norm_squared();
        assert!((hooke.energy(&h) - want).abs() <= 1e-12 * want.max(1.0), "{} vs {want}", hooke.energy(&h));
        // Its force is −k p in j's axes, which is −k Rᵀ p in i's.
        let f = hooke.wrench(&h).f;
        assert!((f + h.r.transpose() * h.p * k).amax() <= 1e-12 * k, "{f:?}");
        // k (1 − cos θ) for K_o = k 1, about any axis, at any angle up to π.
        let rot = Spring::new(Matrix3::identity() * k, Matrix3::zeros(), Matrix3::zeros()).unwrap();
        let theta = rng.uniform(0.0, std::f64::consts::PI);
        let turn = Pose::exp(&Twist::new(rng.unit_vector() * theta, Vector3::zeros()));
        let want = k * (1.0 - theta.cos());
        assert!((rot.energy(&turn) - want).abs() <= 1e-12 * k, "{} vs {want}", rot.energy(&turn));
        // and its moment k sin θ, back about the axis.
        let m = rot.wrench(&turn).m;
        assert!((m.norm() - k * theta.sin()).abs() <= 1e-12 * k, "{m:?}");
    }
}

#[test]
fn the_coupling_term_vanishes_with_k_c_and_only_with_it() {
    let mut rng = Rng::fresh("spring_coupling");
    for _ in 0..100 {
        let (k_o, k_t) = (spd(&mut rng, 0.5, 20.0), spd(&mut rng, 10.0, 500.0));
        let turn = Pose::exp(&Twist::new(rng.unit_vector() * rng.uniform(0.1, 3.0), Vector3::zeros()));
        // A pure rotation stretches nothing: without coupling, no force.
        let plain = Spring::new(k_o, k_t, Matrix3::zeros()).unwrap();
        assert!(plain.wrench(&turn).f.amax() <= 1e-12 * 500.0);
        // With coupling it pushes: −2 as(G_c R).
        let coupled = Spring::new(k_o, k_t, symmetric(&mut rng, 5.0) + Matrix3::identity() * 6.0).unwrap();
        assert!(coupled.wrench(&turn).f.amax() > 1e-3, "{:?}", coupled.wrench(&turn));
        let no_coupling = coupled.energy(&turn) - plain.energy(&turn);
        assert!(no_coupling.abs() <= 1e-12 * 500.0, "p = 0 leaves tr(G_c Rᵀ p̃) = 0, not {no_coupling:e}");
    }
}

#[test]
fn the_spring_pushes_body_j_with_the_opposite_wrench() {
    // Body j moved by its own twist e: H_i^j → exp(−ẽ) H_i^j. Its wrench is −dV along e, and
    // equals −(W_i^i in frame j): the spring stores what one end gives and the other takes.
    let mut rng = Rng::fresh("spring_reaction");
    let eps = 1e-5;
    for _ in 0..100 {
        let s = spring(&mut rng);
        let h = rng.pose(0.5);
        let on_j = Vector6::from_fn(|k, _| {
            let e = Vector6::from_fn(|j, _| if j == k { eps } else { 0.0 });
            let at = |e: Vector6<f64>| s.energy(&(Pose::exp(&Twist::from_vector(&-e)) * h));
            -(at(e) - at(-e)) / (2.0 * eps)
        });
        let want = -h.act_wrench(&s.wrench(&h)).to_vector();
        assert!((on_j - want).amax() <= 1e-6 * (1.0 + want.amax()), "{on_j:?} vs {want:?}");
    }
}

#[test]
fn a_variable_springs_power_is_its_two_ports() {
    // Along a path of body b against j and of the port moving i on b, dV/dt by central
    // differences equals W_{b,j}^j · T_b^{j,j} + W_{i,b}^b · T_i^{b,b} (eqs. 3.18–3.19).
    let mut rng = Rng::fresh("variable_spring_power");
    let dt = 1e-5;
    for _ in 0..100 {
        let s = spring(&mut rng);
        let (h_b_j, h_i_b) = (rng.pose(0.3), rng.pose(0.3));
        // Spatial twists of b in j and of i in b: H(t) = exp(t T̃) H(0).
        let (t_b, t_var) =
            (Twist::new(rng.vector(1.0), rng.vector(1.0)), Twist::new(rng.vector(1.0), rng.vector(1.0)));
        let at = |t: f64| {
            let b = Pose::exp(&Twist::new(t_b.w * t, t_b.v * t)) * h_b_j;
            let i = Pose::exp(&Twist::new(t_var.w * t, t_var.v * t)) * h_i_b;
            s.energy(&(b * i))
        };
        let v_dot = (at(dt) - at(-dt)) / (2.0 * dt);
        let (w_b, w_var) = s.variable_port_wrenches(&h_b_j, &h_i_b);
        let power = w_b.power(&t_b) + w_var.power(&t_var);
        assert!((v_dot - power).abs() <= 1e-6 * (1.0 + power.abs()), "dV/dt {v_dot}, ports {power}");
        // The twist of i in j that the spring sees is eq. (3.18)'s.
        let t = Spring::variable_twist(&h_b_j, &t_b, &t_var);
        let w_j = h_b_j.act_wrench(&h_i_b.act_wrench(&-s.wrench(&(h_b_j * h_i_b))));
        assert!((w_j.power(&t) - power).abs() <= 1e-9 * (1.0 + power.abs()));
    }
}

#[test]
fn a_damper_dissipates_what_its_wrench_takes() {
    let mut rng = Rng::fresh("damper_power");
    for _ in 0..100 {
        let a = Matrix6::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let d = Damper::new(a * a.transpose()).unwrap();
        let t = Twist::new(rng.vector(2.0), rng.vector(2.0));
        assert!(d.dissipation(&t) >= 0.0);
        assert!((d.wrench(&t).power(&t) + d.dissipation(&t)).abs() <= 1e-12 * (1.0 + d.dissipation(&t)));
    }
}

#[test]
fn bad_stiffnesses_and_tensors_are_refused_by_name() {
    let k = Matrix3::identity();
    let mut skew = Matrix3::zeros();
    skew[(0, 1)] = 1.0;
    assert_eq!(Spring::new(k, k * f64::NAN, k).unwrap_err(), SpringError::NonFinite("K_t"));
    assert!(matches!(Spring::new(skew, k, k).unwrap_err(), SpringError::NotSymmetric("K_o", _)));
    assert!(matches!(Spring::new(k, k, k + skew).unwrap_err(), SpringError::NotSymmetric("K_c", _)));
    assert_eq!(Damper::new(Matrix6::identity() * f64::INFINITY).unwrap_err(), DamperError::NonFinite);
    let mut r = Matrix6::identity();
    r[(0, 5)] = 1.0;
    assert!(matches!(Damper::new(r).unwrap_err(), DamperError::NotSymmetric(_)));
    r[(5, 0)] = 1.0;
    r[(5, 5)] = 0.5; // det of [[1, 1], [1, 0.5]] < 0
    assert!(matches!(Damper::new(r).unwrap_err(), DamperError::Indefinite(_)));
}

/// Relative poses a spring meets: random ones, rest, a hair from rest, a hair from a half turn,
/// pure translations and pure turns.
fn poses(rng: &mut Rng, n: usize) -> Vec<Pose> {
    let axis = Vector3::new(1.0, 2.0, -0.5).normalize();
    let edges = [
        Pose::identity(),
        Pose::exp(&Twist::new(axis * 1e-7, Vector3::new(1e-7, 0.0, 0.0))),
        Pose::exp(&Twist::new(axis * (std::f64::consts::PI - 1e-7), Vector3::new(0.1, -0.2, 0.3))),
        Pose::exp(&Twist::new(axis * std::f64::consts::PI, Vector3::zeros())),
        Pose::from_translation(Vector3::new(0.3, -0.1, 0.4)),
        Pose::exp(&Twist::new(axis * 2.0, Vector3::zeros())),
    ];
    (0..n).map(|i| if i < edges.len() { edges[i] } else { rng.pose(0.5) }).collect()
}

/// The largest |V| and |W| entry a spring reaches over poses within `reach` m: the scale of its
/// f32 rounding. `V` sums terms of K_o, K_t |p|² and K_c |p|, each rounded to a relative 6e-8,
/// and the rotational energy ½ tr K_o − tr(G_o R) is a difference of two such terms.
fn scale(s: &Spring, reach: f64) -> f64 {
    s.k_o.amax() + s.k_t.amax() * (1.0 + reach).powi(2) + s.k_c.amax() * (1.0 + reach)
}

/// Each backend's energies and wrenches against the reference's, item by item.
fn check_backend(backend: &screwbatch::Backend, tolerance: f64, label: &str) {
    let mut rng = Rng::fresh(&format!("spring_backend_{label}"));
    // Sizes that divide neither the 16 lanes, nor the 1024 poses of a rayon task, nor the
    // GPU's workgroups of 64.
    for n in [1, 7, 16 * 64 + 17] {
        let s = spring(&mut rng);
        let hs = poses(&mut rng, n);
        let batch = Poses::from_poses(&hs);
        let (energy, wrench) = backend.spring(&s, &batch).unwrap();
        assert_eq!((energy.len(), wrench.shape()), (n, [n, 6]));
        let tol = tolerance * scale(&s, 0.9);
        let mut worst: f64 = 0.0;
        for (i, h) in hs.iter().enumerate() {
            let (v, w) = (s.energy(h), s.wrench(h).to_vector());
            let err = (energy[i] - v).abs().max((Vector6::from_column_slice(wrench.row(i)) - w).amax());
            worst = worst.max(err);
            assert!(
                err <= tol,
                "{label}, n = {n}, pose {i}: V {} vs {v}, W {:?} vs {w:?}",
                energy[i],
                wrench.row(i)
            );
        }
        eprintln!("{label}, n = {n}: worst {worst:e} (tolerance {tol:e})");
    }
}

#[test]
fn the_fast_path_matches_the_reference() {
    // f32: a few roundings of 6e-8 on each term, relative to the spring's scale. Measured 2.5e-8
    // of it.
    check_backend(&screwbatch::Backend::Fast, 5e-7, "fast");
}

#[test]
fn the_fast_path_writes_every_item() {
    // Poisoned with NaN first: every energy and wrench the kernel owes is written, at a size
    // that leaves a partial block and a partial task.
    let mut rng = Rng::fresh("spring_fast_poisoned");
    let s = spring(&mut rng);
    let n = 16 * 64 + 5;
    let flat: Vec<f32> = Poses::from_poses(&poses(&mut rng, n)).convert::<f32>().into_vec();
    let (mut energy, mut wrench) = (vec![f32::NAN; n], vec![f32::NAN; 6 * n]);
    screwbatch::fast::springs::evaluate(&s, &flat, &mut energy, &mut wrench);
    assert!(energy.iter().chain(&wrench).all(|x| x.is_finite()));
}

#[cfg(feature = "gpu")]
#[test]
fn the_gpu_matches_the_reference() {
    let Some(ctx) = common::gpu::shared() else { return };
    let backend = |precision| screwbatch::Backend::Gpu { context: ctx.clone(), precision };
    check_backend(&backend(screwbatch::layout::Precision::F32), 5e-7, "gpu f32");
    if common::gpu::has_f64(ctx) {
        // f64: products and sums only (no sine), so within a few roundings of 1.1e-16 of the
        // scale. Measured 7e-17 of it.
        check_backend(&backend(screwbatch::layout::Precision::F64), 1e-15, "gpu f64");
    }
}

#[test]
fn bad_poses_and_overflows_are_refused_by_index() {
    let s = Spring::isotropic(1.0, 10.0);
    let mut hs = vec![Pose::identity(); 5];
    hs[3].r[(0, 0)] = 2.0;
    let err = screwbatch::Backend::Fast.spring(&s, &Poses::from_poses(&hs)).unwrap_err().to_string();
    assert!(err.contains("poses") && err.contains("pose 3") && err.contains("not a rotation"), "{err}");
    let mut far = vec![Pose::identity(); 5];
    far[2] = Pose::from_translation(Vector3::new(1e20, 0.0, 0.0)); // 10 · 1e40 / 2 past f32
    let err = screwbatch::Backend::Fast.spring(&s, &Poses::from_poses(&far)).unwrap_err().to_string();
    assert!(err.contains("pose 2") && err.contains("overflows f32"), "{err}");
    far[2] = Pose::from_translation(Vector3::new(1e160, 0.0, 0.0));
    let err = screwbatch::Backend::Reference.spring(&s, &Poses::from_poses(&far)).unwrap_err().to_string();
    assert!(err.contains("pose 2") && err.contains("overflows f64"), "{err}");
    // The empty batch is empty.
    let (energy, wrench) = screwbatch::Backend::Reference.spring(&s, &Poses::from_poses(&[])).unwrap();
    assert!(energy.is_empty() && wrench.is_empty());
}

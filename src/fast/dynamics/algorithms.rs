//! The three algorithms over the lanes: inverse dynamics by RNEA, the mass matrix by CRBA and
//! forward dynamics by ABA, with the outward pass they share.

use super::spatial::{Inertia, LinkTurn, cross_z};
use super::{FastModel, Scratch};
use crate::fast::lanes::{F, V3, add, array, cross, scale, splat_all};

/// The outward pass shared by the three algorithms, as [`crate::dynamics`]'s: per link its
/// placement, body twist `T_j = X_j T_{j−1} + Z_j q̇_j` and `c_j = ad_{T_j} Z_j q̇_j`.
#[inline(always)]
fn outward(model: &FastModel, s: &mut Scratch) {
    let (mut w, mut v) = ([F::ZERO; 3], [F::ZERO; 3]);
    for (j, link) in model.links.iter().enumerate() {
        let at = link.placement(s.q[j]);
        let qd = s.qd[j];
        (w, v) = link.twist_to_child(&at, &w, &v);
        w[2] = w[2] + qd * link.turn;
        v[2] = v[2] + qd * link.slide;
        // ad_T (t ẑ, s ẑ) q̇ = (ω × ẑ t q̇, v × ẑ t q̇ + ω × ẑ s q̇).
        let (qt, qs) = (qd * link.turn, qd * link.slide);
        s.bias_acceleration[j] = (cross_z(&w, qt), add(&cross_z(&v, qt), &cross_z(&w, qs)));
        s.twist[j] = (w, v);
        s.placement[j] = at;
    }
}

/// `−ad_Tᵀ I T = (ω × L + v × P, ω × P)` with `(L, P) = I T` (1.40).
#[inline(always)]
fn gyroscopic(inertia: &impl Inertia, w: &V3, v: &V3) -> (V3, V3) {
    let (l, p) = inertia.apply(w, v);
    (add(&cross(w, &l), &cross(v, &p)), cross(w, &p))
}

/// The base's acceleration, `(0, −g)`: gravity as a fictitious upward acceleration.
#[inline(always)]
fn base_acceleration(model: &FastModel) -> (V3, V3) {
    ([F::ZERO; 3], splat_all(&model.gravity.map(|g| -g)))
}

/// Inverse dynamics, as [`crate::dynamics::rnea`]: `τ = M q̈ + C q̇ + g` into `s.out`.
#[inline(always)]
pub(super) fn rnea(model: &FastModel, s: &mut Scratch) {
    outward(model, s);
    let (mut dw, mut dv) = base_acceleration(model);
    for (j, link) in model.links.iter().enumerate() {
        // Ṫ_j = X_j Ṫ_{j−1} + Z_j q̈_j + c_j.
        (dw, dv) = link.twist_to_child(&s.placement[j], &dw, &dv);
        let (cw, cv) = s.bias_acceleration[j];
        (dw, dv) = (add(&dw, &cw), add(&dv, &cv));
        dw[2] = dw[2] + s.x[j] * link.turn;
        dv[2] = dv[2] + s.x[j] * link.slide;
        // W_j = I Ṫ − ad_Tᵀ I T.
        let body = link.body.splat();
        let (im, if_) = body.apply(&dw, &dv);
        let (gm, gf) = gyroscopic(&body, &s.twist[j].0, &s.twist[j].1);
        s.wrench[j] = (add(&im, &gm), add(&if_, &gf));
    }
    for j in (0..model.links.len()).rev() {
        let link = &model.links[j];
        let (m, f) = s.wrench[j];
        s.out[j] = link.project(&m, &f);
        if j > 0 {
            let (pm, pf) = link.wrench_to_parent(&s.placement[j], &m, &f);
            s.wrench[j - 1] = (add(&s.wrench[j - 1].0, &pm), add(&s.wrench[j - 1].1, &pf));
        }
    }
}

/// The mass matrix, as [`crate::dynamics::crba`], into `s.out` (row-major).
#[inline(always)]
pub(super) fn crba(model: &FastModel, s: &mut Scratch) {
    let n = model.links.len();
    for (j, link) in model.links.iter().enumerate() {
        s.placement[j] = link.placement(s.q[j]);
        s.composite[j] = link.body.splat();
    }
    // I^c_{j−1} += X_jᵀ I^c_j X_j.
    for j in (1..n).rev() {
        let (sin, cos, p) = &s.placement[j];
        let moved = s.composite[j].moved_to_parent(&LinkTurn { link: &model.links[j], s: *sin, c: *cos }, p);
        s.composite[j - 1].add(&moved);
    }
    // M_ij = Z_jᵀ X_{j+1}ᵀ ··· X_iᵀ I^c_i Z_i, j ≤ i.
    for i in 0..n {
        let link = &model.links[i];
        let (mut m, mut f) = s.composite[i].apply_z(link);
        s.out[i * n + i] = link.project(&m, &f);
        for j in (0..i).rev() {
            (m, f) = model.links[j + 1].wrench_to_parent(&s.placement[j + 1], &m, &f);
            let mij = model.links[j].project(&m, &f);
            s.out[i * n + j] = mij;
            s.out[j * n + i] = mij;
        }
    }
}

/// Forward dynamics, as [`crate::dynamics::aba`]: q̈ into `s.out`. Inward, the articulated
/// inertias `I^A_{j−1} += X_jᵀ (I^A_j − U Uᵀ / D) X_j` of (2.16)–(2.19) and the bias wrenches;
/// outward, the accelerations. `false` if an active lane has `D ≤ 0` (no inertia about a joint).
#[inline(always)]
pub(super) fn aba(model: &FastModel, s: &mut Scratch, count: usize) -> bool {
    let n = model.links.len();
    outward(model, s);
    for (j, link) in model.links.iter().enumerate() {
        let body = link.body.splat();
        s.wrench[j] = gyroscopic(&body, &s.twist[j].0, &s.twist[j].1);
        s.inertia[j] = body.spatial();
    }
    let mut ok = true;
    for j in (0..n).rev() {
        let link = &model.links[j];
        let (um, uf) = s.inertia[j].apply_z(link);
        let d = link.project(&um, &uf);
        for l in 0..count {
            ok &= d.0[l] > 0.0;
        }
        // Inactive lanes (zero state) and failed ones: keep the arithmetic finite.
        let d = d.map(|x| if x > 0.0 { x } else { 1.0 });
        let torque = s.x[j] - link.project(&s.wrench[j].0, &s.wrench[j].1);
        s.u[j] = (um, uf);
        s.d[j] = d;
        s.out[j] = torque;
        if j > 0 {
            let inv = d.map(|x| 1.0 / x);
            // I^a = I^A − U Uᵀ / D (the projector of (2.16)–(2.17) applied), and the wrench it
            // shows its parent: p^A + I^a c + U u / D.
            let mut ia = s.inertia[j];
            // `scale`, not `um.map(..)` (as [`splat_all`] says).
            let (uw, uv) = (scale(&um, inv), scale(&uf, inv));
            for r in 0..3 {
                for k in 0..3 {
                    ia.a[r][k] = ia.a[r][k] - um[r] * uw[k];
                    ia.b[r][k] = ia.b[r][k] - um[r] * uv[k];
                    ia.c[r][k] = ia.c[r][k] - uf[r] * uv[k];
                }
            }
            let (cw, cv) = s.bias_acceleration[j];
            let (am, af) = ia.apply(&cw, &cv);
            let ud = torque * inv;
            let pm: V3 = array(
                #[inline(always)]
                |a| s.wrench[j].0[a] + am[a] + um[a] * ud,
            );
            let pf: V3 = array(
                #[inline(always)]
                |a| s.wrench[j].1[a] + af[a] + uf[a] * ud,
            );
            let (sin, cos, p) = &s.placement[j];
            let moved = ia.moved_to_parent(&LinkTurn { link, s: *sin, c: *cos }, p);
            s.inertia[j - 1].add(&moved);
            let (wm, wf) = link.wrench_to_parent(&s.placement[j], &pm, &pf);
            s.wrench[j - 1] = (add(&s.wrench[j - 1].0, &wm), add(&s.wrench[j - 1].1, &wf));
        }
    }
    let (mut aw, mut av) = base_acceleration(model);
    for (j, link) in model.links.iter().enumerate() {
        (aw, av) = link.twist_to_child(&s.placement[j], &aw, &av);
        let (cw, cv) = s.bias_acceleration[j];
        (aw, av) = (add(&aw, &cw), add(&av, &cv));
        let (um, uf) = s.u[j];
        let ua =
            um[0] * aw[0] + um[1] * aw[1] + um[2] * aw[2] + uf[0] * av[0] + uf[1] * av[1] + uf[2] * av[2];
        let qdd = (s.out[j] - ua) * s.d[j].map(|x| 1.0 / x);
        s.out[j] = qdd;
        aw[2] = aw[2] + qdd * link.turn;
        av[2] = av[2] + qdd * link.slide;
    }
    ok
}

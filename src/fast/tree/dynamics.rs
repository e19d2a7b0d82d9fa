//! A tree's dynamics on the fast path, f32 across [`LANES`] configurations: RNEA (with external
//! wrenches), CRBA and ABA, the formulas of [`crate::dynamics::tree`] in each joint's axis frame
//! ([`super`]), where a revolute or prismatic joint's motion subspace is `ẑ` and a free or planar
//! joint's its constant columns. The spatial algebra over the lanes is the chain dynamics'
//! ([`crate::fast::dynamics::spatial`]: `Rigid`, `Spatial`, their moves to a parent through any
//! rotation).
//!
//! ABA runs the articulated-body algorithm on trees without mimic joints; on one with mimic
//! joints it is `M v̇ = τ − h`, which the caller solves from this CRBA and RNEA
//! ([`crate::dynamics::tree::aba_by_blocks`]).

use nalgebra::Vector3;
use rayon::prelude::*;

use super::{FastTree, Move};
use crate::dynamics::Algorithm;
use crate::fast::dynamics::spatial::{Inertia, Matrix, Rigid, Spatial};
use crate::fast::lanes::{F, LANES, Poses, V3, add, cross, gather_rows, store_rows, with_best_simd};
use crate::layout::Real;

/// Rows per rayon task.
const TASK: usize = 8 * LANES;

/// A joint's velocity columns in its axis frame: `(ω, v)` per column (constants).
pub(super) fn columns(motion: Move) -> &'static [[f32; 6]] {
    const E: [[f32; 6]; 6] = [
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
    ];
    const PLANAR: [[f32; 6]; 3] = [E[2], E[3], E[4]];
    match motion {
        Move::Turn => std::slice::from_ref(&E[2]),
        Move::Slide => std::slice::from_ref(&E[5]),
        Move::Free => &E,
        Move::Planar => &PLANAR,
    }
}

/// `(ω, v)` of `Σ_k col_k x_k`.
#[inline(always)]
fn combine(cols: &[[f32; 6]], x: &[F]) -> (V3, V3) {
    let mut t = [F::ZERO; 6];
    for (c, x) in cols.iter().zip(x) {
        for r in 0..6 {
            if c[r] != 0.0 {
                t[r] = x.mul_add(F::splat(c[r]), t[r]);
            }
        }
    }
    ([t[0], t[1], t[2]], [t[3], t[4], t[5]])
}

/// `colᵀ (m, f)`.
#[inline(always)]
fn project(c: &[f32; 6], m: &V3, f: &V3) -> F {
    let mut out = F::ZERO;
    for r in 0..3 {
        if c[r] != 0.0 {
            out = m[r].mul_add(F::splat(c[r]), out);
        }
        if c[3 + r] != 0.0 {
            out = f[r].mul_add(F::splat(c[3 + r]), out);
        }
    }
    out
}

/// `Ad_{H⁻¹} (ω, v) = (Rᵀ ω, Rᵀ (v − p × ω))`: a parent's twist in the child's frame.
#[inline(always)]
fn twist_to_child(h: &Poses, w: &V3, v: &V3) -> (V3, V3) {
    (h.rotate_back(w), h.rotate_back(&crate::fast::lanes::sub(v, &cross(&h.p, w))))
}

/// `Ad_{H⁻¹}ᵀ (m, f) = (R m + p × R f, R f)`: a child's wrench in the parent's frame.
#[inline(always)]
fn wrench_to_parent(h: &Poses, m: &V3, f: &V3) -> (V3, V3) {
    let turn = Matrix(&h.r);
    let rf = crate::fast::dynamics::spatial::Turn::to_parent(&turn, f);
    (add(&crate::fast::dynamics::spatial::Turn::to_parent(&turn, m), &cross(&h.p, &rf)), rf)
}

/// `−ad_Tᵀ I T = (ω × L + v × P, ω × P)` with `(L, P) = I T` (1.40).
#[inline(always)]
fn gyroscopic(inertia: &impl Inertia, w: &V3, v: &V3) -> (V3, V3) {
    let (l, p) = inertia.apply(w, v);
    (add(&cross(w, &l), &cross(v, &p)), cross(w, &p))
}

/// `ad_T x = (ω × x_ω, v × x_ω + ω × x_v)`.
#[inline(always)]
fn ad(w: &V3, v: &V3, x: &(V3, V3)) -> (V3, V3) {
    (cross(w, &x.0), add(&cross(v, &x.0), &cross(w, &x.1)))
}

/// Per block: the joints' local poses, twists, `S v̇`-free accelerations and wrenches.
struct Scratch {
    q: Vec<F>,
    v: Vec<F>,
    x: Vec<F>,
    fext: Vec<F>,
    local: Vec<Poses>,
    twist: Vec<(V3, V3)>,
    joint_twist: Vec<(V3, V3)>,
    acc: Vec<(V3, V3)>,
    wrench: Vec<(V3, V3)>,
    composite: Vec<Rigid<F>>,
    articulated: Vec<Spatial>,
    /// ABA's per joint: `U = I^A S` (k rows of 6), the Cholesky factor of `D`, and `u`.
    solved: Vec<([[F; 6]; 6], [[F; 6]; 6], [F; 6])>,
    out: Vec<F>,
}

impl Scratch {
    /// What `algo` uses: CRBA's composite inertias, ABA's articulated ones and factors (some
    /// 100 KB on a tree of 13 joints, whose zeroing was a tenth of CRBA's time), each only for
    /// its algorithm.
    fn new(tree: &FastTree, links: usize, algo: Algorithm) -> Self {
        let n = tree.joints.len();
        let zero = ([F::ZERO; 3], [F::ZERO; 3]);
        let rigid = Rigid { m: F::ZERO, mc: [F::ZERO; 3], j: [F::ZERO; 6] };
        let identity = Poses::splat(&super::IDENTITY_FLAT);
        Self {
            q: vec![F::ZERO; tree.nq],
            v: vec![F::ZERO; tree.nv],
            x: vec![F::ZERO; tree.nv],
            fext: vec![F::ZERO; 6 * links],
            local: vec![identity; n],
            twist: vec![zero; n],
            joint_twist: vec![zero; n],
            acc: vec![zero; n],
            wrench: vec![zero; n],
            composite: vec![rigid; if algo == Algorithm::Crba { n } else { 0 }],
            articulated: vec![rigid.spatial(); if algo == Algorithm::Aba { n } else { 0 }],
            solved: vec![
                ([[F::ZERO; 6]; 6], [[F::ZERO; 6]; 6], [F::ZERO; 6]);
                if algo == Algorithm::Aba { n } else { 0 }
            ],
            out: vec![F::ZERO; algo.out_len(tree.nv)],
        }
    }
}

impl FastTree {
    /// Joint `i`'s axis frame in its parent's at the block's `q`.
    #[inline(always)]
    fn local(&self, i: usize, q: &[F]) -> Poses {
        let j = &self.joints[i];
        let mut h = Poses::splat(&j.constant);
        super::then_motion(&mut h, j, q);
        h
    }

    /// The velocities of joint `i` (its entries of `v`, times a mimic's multiplier).
    #[inline(always)]
    fn velocities<'a>(&self, i: usize, v: &'a [F], buf: &'a mut [F; 6]) -> &'a [F] {
        let j = &self.joints[i];
        let k = columns(j.motion).len();
        if j.a == 1.0 {
            return &v[j.v..j.v + k];
        }
        buf[0] = v[j.v] * j.a;
        &buf[..1]
    }
}

/// The outward pass: local poses, twists `T_i = X_i T_parent + S v_i`, and `S v_i`.
#[inline(always)]
fn outward(tree: &FastTree, s: &mut Scratch) {
    for i in 0..tree.joints.len() {
        s.local[i] = tree.local(i, &s.q);
        let (w, v) = match tree.joints[i].parent {
            Some(p) => twist_to_child(&s.local[i], &s.twist[p].0, &s.twist[p].1),
            None => ([F::ZERO; 3], [F::ZERO; 3]),
        };
        let mut buf = [F::ZERO; 6];
        let sv = combine(columns(tree.joints[i].motion), tree.velocities(i, &s.v, &mut buf));
        s.twist[i] = (add(&w, &sv.0), add(&v, &sv.1));
        s.joint_twist[i] = sv;
    }
}

fn world_acceleration(gravity: &[f32; 3]) -> (V3, V3) {
    ([F::ZERO; 3], gravity.map(|g| F::splat(-g)))
}

/// The external wrenches of the block's links, `(m, f)` in each link's frame, gathered into
/// their joints' axis frames and added to `wrench` with the sign of a load (`− W_ext`).
#[inline(always)]
fn subtract_external(tree: &FastTree, s: &mut Scratch) {
    for (k, (body, pose)) in tree.frames.iter().enumerate() {
        let Some(b) = body else { continue };
        let f = &s.fext[6 * k..6 * k + 6];
        let h = Poses::splat(pose);
        let (m, f) = wrench_to_parent(&h, &[f[0], f[1], f[2]], &[f[3], f[4], f[5]]);
        let w = &mut s.wrench[*b];
        *w = (crate::fast::lanes::sub(&w.0, &m), crate::fast::lanes::sub(&w.1, &f));
    }
}

/// Inverse dynamics into `s.out` (`nv` rows): [`crate::dynamics::tree::rnea`].
#[inline(always)]
fn rnea(tree: &FastTree, s: &mut Scratch, gravity: &[f32; 3], external: bool) {
    outward(tree, s);
    for i in 0..tree.joints.len() {
        let parent = match tree.joints[i].parent {
            Some(p) => s.acc[p],
            None => world_acceleration(gravity),
        };
        let (dw, dv) = twist_to_child(&s.local[i], &parent.0, &parent.1);
        let mut buf = [F::ZERO; 6];
        let sa = combine(columns(tree.joints[i].motion), tree.velocities(i, &s.x, &mut buf));
        let (tw, tv) = s.twist[i];
        let c = ad(&tw, &tv, &s.joint_twist[i]);
        let acc = (add(&add(&dw, &sa.0), &c.0), add(&add(&dv, &sa.1), &c.1));
        let body = tree.bodies[i].splat();
        let (im, if_) = body.apply(&acc.0, &acc.1);
        let (gm, gf) = gyroscopic(&body, &tw, &tv);
        s.wrench[i] = (add(&im, &gm), add(&if_, &gf));
        s.acc[i] = acc;
    }
    if external {
        subtract_external(tree, s);
    }
    s.out[..tree.nv].iter_mut().for_each(|x| *x = F::ZERO);
    for i in (0..tree.joints.len()).rev() {
        let j = &tree.joints[i];
        let (m, f) = s.wrench[i];
        for (k, c) in columns(j.motion).iter().enumerate() {
            let at = if j.a == 1.0 { j.v + k } else { j.v };
            s.out[at] = project(c, &m, &f).mul_add(F::splat(j.a), s.out[at]);
        }
        if let Some(p) = j.parent {
            let (pm, pf) = wrench_to_parent(&s.local[i], &m, &f);
            s.wrench[p] = (add(&s.wrench[p].0, &pm), add(&s.wrench[p].1, &pf));
        }
    }
}

/// The mass matrix into `s.out` (`nv × nv`, row-major): [`crate::dynamics::tree::crba`].
#[inline(always)]
fn crba(tree: &FastTree, s: &mut Scratch) {
    let n = tree.joints.len();
    for i in 0..n {
        s.local[i] = tree.local(i, &s.q);
        s.composite[i] = tree.bodies[i].splat();
    }
    for i in (0..n).rev() {
        if let Some(p) = tree.joints[i].parent {
            let moved = s.composite[i].moved_to_parent(&Matrix(&s.local[i].r), &s.local[i].p);
            s.composite[p].add(&moved);
        }
    }
    let nv = tree.nv;
    s.out[..nv * nv].iter_mut().for_each(|x| *x = F::ZERO);
    for i in 0..n {
        let ji = &tree.joints[i];
        for (k, c) in columns(ji.motion).iter().enumerate() {
            let at = if ji.a == 1.0 { ji.v + k } else { ji.v };
            let (mut fm, mut ff) = column_force(&s.composite[i], ji.motion, c, F::splat(ji.a));
            for (k2, c2) in columns(ji.motion).iter().enumerate() {
                let at2 = if ji.a == 1.0 { ji.v + k2 } else { ji.v };
                let value = project(c2, &fm, &ff) * ji.a;
                s.out[at2 * nv + at] = s.out[at2 * nv + at] + value;
            }
            let (mut child, mut up) = (i, ji.parent);
            while let Some(j) = up {
                (fm, ff) = wrench_to_parent(&s.local[child], &fm, &ff);
                let jj = &tree.joints[j];
                for (k2, c2) in columns(jj.motion).iter().enumerate() {
                    let at2 = if jj.a == 1.0 { jj.v + k2 } else { jj.v };
                    let value = project(c2, &fm, &ff) * jj.a;
                    s.out[at2 * nv + at] = s.out[at2 * nv + at] + value;
                    s.out[at * nv + at2] = s.out[at * nv + at2] + value;
                }
                (child, up) = (j, jj.parent);
            }
        }
    }
}

/// `F = I^c S a`, the composite inertia on one of a joint's velocity columns `c` (times a mimic's
/// multiplier `a`): for a revolute joint `(J ẑ, −m c × ẑ) a`, a prismatic one `(m c × ẑ, m ẑ) a`
/// (the third columns of the inertia's blocks, without multiplying the zeros of `ẑ`), else
/// `I c a`.
#[inline(always)]
fn column_force(inertia: &Rigid<F>, motion: Move, c: &[f32; 6], a: F) -> (V3, V3) {
    let (j, mc, z) = (&inertia.j, &inertia.mc, F::ZERO);
    match motion {
        Move::Turn => ([j[4] * a, j[5] * a, j[2] * a], [-(mc[1] * a), mc[0] * a, z]),
        Move::Slide => ([mc[1] * a, -(mc[0] * a), z], [z, z, inertia.m * a]),
        Move::Free | Move::Planar => {
            let (cw, cv) = combine(std::slice::from_ref(c), &[a]);
            inertia.apply(&cw, &cv)
        }
    }
}

/// Forward dynamics into `s.out` (`nv` rows), by the articulated-body algorithm
/// ([`crate::dynamics::tree::aba`]); the tree has no mimic joints. A joint of `k` velocities
/// solves its `k × k` `D = Sᵀ I^A S` by Cholesky, lane by lane (a singular one gives non-finite
/// values, which the caller reports).
#[inline(always)]
fn aba(tree: &FastTree, s: &mut Scratch, gravity: &[f32; 3], external: bool) {
    outward(tree, s);
    let n = tree.joints.len();
    for i in 0..n {
        let body = tree.bodies[i].splat();
        s.articulated[i] = body.spatial();
        let (tw, tv) = s.twist[i];
        s.wrench[i] = gyroscopic(&body, &tw, &tv); // the bias p^A = −ad_Tᵀ I T (− W_ext)
        s.acc[i] = ad(&tw, &tv, &s.joint_twist[i]); // c_i, until the pass outward
    }
    if external {
        subtract_external(tree, s);
    }
    for i in (0..n).rev() {
        let j = &tree.joints[i];
        let cols = columns(j.motion);
        let k = cols.len();
        let ia = s.articulated[i];
        if k == 1 {
            one_column(s, i, j, &cols[0], &ia);
            continue;
        }
        // U = I^A S, D = Sᵀ U = L Lᵀ, u = τ − Sᵀ p^A.
        let mut u = [[F::ZERO; 6]; 6];
        for (c, u) in cols.iter().zip(u.iter_mut()) {
            let (w, v) = ia.apply(
                &[F::splat(c[0]), F::splat(c[1]), F::splat(c[2])],
                &[F::splat(c[3]), F::splat(c[4]), F::splat(c[5])],
            );
            *u = [w[0], w[1], w[2], v[0], v[1], v[2]];
        }
        let (pm, pf) = s.wrench[i];
        let mut d = [[F::ZERO; 6]; 6];
        let mut small = [F::ZERO; 6];
        for a in 0..k {
            for b in 0..k {
                d[a][b] = project(&cols[a], &[u[b][0], u[b][1], u[b][2]], &[u[b][3], u[b][4], u[b][5]]);
            }
            small[a] = s.x[j.v + a] - project(&cols[a], &pm, &pf);
        }
        let l = cholesky(&d, k);
        s.solved[i] = (u, l, small);
        let Some(p) = j.parent else { continue };
        // Y = L⁻¹ Uᵀ, so that U D⁻¹ Uᵀ = Yᵀ Y and U D⁻¹ u = Yᵀ (L⁻¹ u).
        let y = forward_rows(&l, &u, k);
        let z = forward(&l, &small, k);
        let mut reduced = ia;
        let yy = |r: usize, c: usize| (0..k).fold(F::ZERO, |sum, a| y[a][r].mul_add(y[a][c], sum));
        for r in 0..3 {
            for c in 0..3 {
                reduced.a[r][c] = reduced.a[r][c] - yy(r, c);
                reduced.b[r][c] = reduced.b[r][c] - yy(r, 3 + c);
                reduced.c[r][c] = reduced.c[r][c] - yy(3 + r, 3 + c);
            }
        }
        let yz: [F; 6] = std::array::from_fn(|r| (0..k).fold(F::ZERO, |sum, a| y[a][r].mul_add(z[a], sum)));
        // p^a = p^A + I^a c + U D⁻¹ u, moved to the parent with I^a.
        let (rw, rv) = reduced.apply(&s.acc[i].0, &s.acc[i].1);
        let pa = (add(&add(&pm, &rw), &[yz[0], yz[1], yz[2]]), add(&add(&pf, &rv), &[yz[3], yz[4], yz[5]]));
        let moved = reduced.moved_to_parent(&Matrix(&s.local[i].r), &s.local[i].p);
        s.articulated[p].add(&moved);
        let (mm, mf) = wrench_to_parent(&s.local[i], &pa.0, &pa.1);
        s.wrench[p] = (add(&s.wrench[p].0, &mm), add(&s.wrench[p].1, &mf));
    }
    for i in 0..n {
        let j = &tree.joints[i];
        let cols = columns(j.motion);
        let k = cols.len();
        // Parents come first: s.acc[parent] is its acceleration by now, s.acc[i] still c_i.
        let parent = match j.parent {
            Some(p) => s.acc[p],
            None => world_acceleration(gravity),
        };
        let (aw, av) = twist_to_child(&s.local[i], &parent.0, &parent.1);
        let a_prime = (add(&aw, &s.acc[i].0), add(&av, &s.acc[i].1));
        let (u, l, small) = &s.solved[i];
        let mut rhs = [F::ZERO; 6];
        for a in 0..k {
            let ua = &u[a];
            let ut_a = ua[0].mul_add(a_prime.0[0], ua[1].mul_add(a_prime.0[1], ua[2] * a_prime.0[2]))
                + ua[3].mul_add(a_prime.1[0], ua[4].mul_add(a_prime.1[1], ua[5] * a_prime.1[2]));
            rhs[a] = small[a] - ut_a;
        }
        let qdd = backward(l, &forward(l, &rhs, k), k);
        let sa = combine(cols, &qdd[..k]);
        s.out[j.v..j.v + k].copy_from_slice(&qdd[..k]);
        s.acc[i] = (add(&a_prime.0, &sa.0), add(&a_prime.1, &sa.1));
    }
}

/// ABA's inward step at a joint of one velocity (a revolute or prismatic one): the general step
/// with `k = 1`, `D = d` a scalar, written without the `6 × 6` scratch of the general one (whose
/// zeroing and copying took most of ABA's time on a tree of such joints). It leaves in
/// `s.solved[i]` what the outward pass reads: `U`'s row, `√d` and `u`.
#[inline(always)]
fn one_column(s: &mut Scratch, i: usize, j: &super::Joint, c: &[f32; 6], ia: &Spatial) {
    let (w, v) = ia.apply(
        &[F::splat(c[0]), F::splat(c[1]), F::splat(c[2])],
        &[F::splat(c[3]), F::splat(c[4]), F::splat(c[5])],
    );
    let u = [w[0], w[1], w[2], v[0], v[1], v[2]];
    let (pm, pf) = s.wrench[i];
    let d = project(c, &w, &v);
    let small = s.x[j.v] - project(c, &pm, &pf);
    let root = d.map(f32::sqrt);
    {
        let solved = &mut s.solved[i];
        solved.0[0] = u;
        solved.1[0][0] = root;
        solved.2[0] = small;
    }
    let Some(p) = j.parent else { return };
    // I^a = I^A − U Uᵀ / d, p^a = p^A + I^a c + U u / d.
    let inv = F::splat(1.0) / d;
    let y: [F; 6] = std::array::from_fn(|r| u[r] * inv);
    let mut reduced = *ia;
    for r in 0..3 {
        for k in 0..3 {
            reduced.a[r][k] = reduced.a[r][k] - y[r] * u[k];
            reduced.b[r][k] = reduced.b[r][k] - y[r] * u[3 + k];
            reduced.c[r][k] = reduced.c[r][k] - y[3 + r] * u[3 + k];
        }
    }
    let (rw, rv) = reduced.apply(&s.acc[i].0, &s.acc[i].1);
    let pa = (
        std::array::from_fn(|r| y[r].mul_add(small, pm[r] + rw[r])),
        std::array::from_fn(|r| y[3 + r].mul_add(small, pf[r] + rv[r])),
    );
    let moved = reduced.moved_to_parent(&Matrix(&s.local[i].r), &s.local[i].p);
    s.articulated[p].add(&moved);
    let (mm, mf) = wrench_to_parent(&s.local[i], &pa.0, &pa.1);
    s.wrench[p] = (add(&s.wrench[p].0, &mm), add(&s.wrench[p].1, &mf));
}

/// The lower Cholesky factor of the leading `k × k` of `d`, lane by lane.
#[inline(always)]
fn cholesky(d: &[[F; 6]; 6], k: usize) -> [[F; 6]; 6] {
    let mut l = [[F::ZERO; 6]; 6];
    for a in 0..k {
        for b in 0..=a {
            let mut sum = d[a][b];
            for c in 0..b {
                sum = sum - l[a][c] * l[b][c];
            }
            l[a][b] = if a == b { sum.map(f32::sqrt) } else { sum / l[b][b] };
        }
    }
    l
}

/// `L⁻¹ b`.
#[inline(always)]
fn forward(l: &[[F; 6]; 6], b: &[F; 6], k: usize) -> [F; 6] {
    let mut x = [F::ZERO; 6];
    for a in 0..k {
        let mut sum = b[a];
        for c in 0..a {
            sum = sum - l[a][c] * x[c];
        }
        x[a] = sum / l[a][a];
    }
    x
}

/// `L⁻ᵀ b`.
#[inline(always)]
fn backward(l: &[[F; 6]; 6], b: &[F; 6], k: usize) -> [F; 6] {
    let mut x = [F::ZERO; 6];
    for a in (0..k).rev() {
        let mut sum = b[a];
        for c in a + 1..k {
            sum = sum - l[c][a] * x[c];
        }
        x[a] = sum / l[a][a];
    }
    x
}

/// `L⁻¹ M` for the `k` rows of `m` (6 entries each).
#[inline(always)]
fn forward_rows(l: &[[F; 6]; 6], m: &[[F; 6]; 6], k: usize) -> [[F; 6]; 6] {
    let mut y = [[F::ZERO; 6]; 6];
    for a in 0..k {
        for r in 0..6 {
            let mut sum = m[a][r];
            for c in 0..a {
                sum = sum - l[a][c] * y[c][r];
            }
            y[a][r] = sum / l[a][a];
        }
    }
    y
}

/// `algo` on every row of `q` (and `v`, `x`, `fext`: `nv`, `nv` and `6 × links` per row), into
/// `out`: `algo.out_len(nv)` per row. `fext` empty for none. The first row whose results are not
/// all finite, checked in the lanes before they are stored (a scan of `out` afterwards took a
/// sixth of CRBA's time).
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_into<T: Real>(
    tree: &FastTree,
    algo: Algorithm,
    q: &[T],
    v: &[T],
    x: &[T],
    fext: &[T],
    gravity: &Vector3<f64>,
    out: &mut [T],
) -> Option<usize> {
    let (nq, nv, links) = (tree.nq.max(1), tree.nv, tree.frames.len());
    let width = algo.out_len(nv);
    let n = q.len() / nq;
    assert_eq!(out.len(), n * width, "output buffer size");
    let g = [gravity.x as f32, gravity.y as f32, gravity.z as f32];
    let external = !fext.is_empty();
    fn rows<T>(x: &[T], w: usize, tasks: usize) -> Vec<&[T]> {
        if x.is_empty() { vec![&[][..]; tasks] } else { x.chunks(TASK * w).collect() }
    }
    let tasks = n.div_ceil(TASK);
    let (vs, xs, fs) = (rows(v, nv, tasks), rows(x, nv, tasks), rows(fext, 6 * links, tasks));
    // One scratch per rayon job, not per task: a tree's scratch (its joints' poses, twists,
    // inertias and ABA's factors) is tens of kilobytes to allocate and zero.
    q.par_chunks(TASK * nq)
        .zip(out.par_chunks_mut((TASK * width).max(1)))
        .enumerate()
        .map_init(
            || Scratch::new(tree, links, algo),
            |s, (t, (q, out))| {
                let mut bad = None;
                for (b, (qb, ob)) in q.chunks(LANES * nq).zip(out.chunks_mut(LANES * width)).enumerate() {
                    let count = qb.len() / nq;
                    fn part<T>(x: &[T], w: usize, b: usize, count: usize) -> &[T] {
                        if x.is_empty() { x } else { &x[b * LANES * w..(b * LANES + count) * w] }
                    }
                    with_best_simd(
                        #[inline(always)]
                        || {
                            gather_rows(qb, nq, count, &mut s.q);
                            if algo != Algorithm::Crba {
                                gather_rows(part(vs[t], nv, b, count), nv, count, &mut s.v);
                                gather_rows(part(xs[t], nv, b, count), nv, count, &mut s.x);
                                if external {
                                    gather_rows(
                                        part(fs[t], 6 * links, b, count),
                                        6 * links,
                                        count,
                                        &mut s.fext,
                                    );
                                }
                            }
                            match algo {
                                Algorithm::Rnea => rnea(tree, s, &g, external),
                                Algorithm::Crba => crba(tree, s),
                                Algorithm::Aba => aba(tree, s, &g, external),
                            }
                            // x · 0 is NaN where x is not finite: one lane's sum says for its row.
                            let sum = s.out[..width].iter().fold(F::ZERO, |sum, x| x.mul_add(F::ZERO, sum));
                            if bad.is_none()
                                && let Some(l) = (0..count).find(|&l| !sum.0[l].is_finite())
                            {
                                bad = Some(t * TASK + b * LANES + l);
                            }
                            // A whole block by 4x4 transposes ([`store_rows`]), the last one lane by lane.
                            if count == LANES {
                                store_rows(
                                    width,
                                    #[inline(always)]
                                    |m| &s.out[m],
                                    ob,
                                    width,
                                );
                            } else {
                                for l in 0..count {
                                    for (o, x) in ob[l * width..(l + 1) * width].iter_mut().zip(&s.out) {
                                        *o = T::from_f32(x.0[l]);
                                    }
                                }
                            }
                        },
                    )
                }
                bad
            },
        )
        .flatten()
        .min()
}

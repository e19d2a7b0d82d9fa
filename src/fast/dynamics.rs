//! The chain dynamics on the fast path, f32 across [`LANES`] configurations: inverse dynamics by
//! the recursive Newton–Euler algorithm, the mass matrix by the composite-rigid-body algorithm,
//! forward dynamics by the articulated-body algorithm.
//!
//! The formulas are those of [`crate::dynamics`], in the frames of the chain's modified
//! Denavit–Hartenberg steps (`kinematics::steps`, whose constants the GPU's kernels share): each
//! link's joint twist is the constant `Z_j = (turn ẑ, slide ẑ)`, and a vector goes between
//! neighbours by two plane turns. Spatial inertias are kept as their three 3x3 blocks
//! (`Spatial`).

use nalgebra::Vector3;
use rayon::prelude::*;

use super::lanes::{
    F, LANES, M3, Simd, V3, add, array, cross, dot, gather_rows, mat_t_vec, mat_vec, scale, sincos, skew,
    skew_mul, splat_all, sub, transpose, with_simd_up_to,
};
use crate::dynamics::{Algorithm, Batch};
use crate::error::Result;
use crate::kinematics::steps::Steps;
use crate::layout::Real;
use crate::model::Chain;

/// Configurations per rayon task.
const TASK: usize = 16 * LANES;

/// A chain's dynamic constants in f32.
pub struct FastModel {
    chain: Chain,
    links: Vec<Link>,
    gravity: [f32; 3],
}

#[derive(Clone, Copy)]
struct Link {
    /// `p_j`, frame j's origin in frame j − 1 at `θ_j = 0`.
    p: [f32; 3],
    /// `cos β_j`, `sin β_j`, `cos 2β_j`, `sin 2β_j` of the constant turn about x.
    beta: [f32; 4],
    /// `δ_j`: the turn about z is `turn θ_j + δ_j` (`Step::offset`).
    offset: f32,
    turn: f32,
    slide: f32,
    body: Rigid<f32>,
}

/// A rigid body's inertia in some frame: mass, first moment `m c`, and the rotational inertia
/// about the frame's origin `J_o` (xx, yy, zz, xy, xz, yz), section 1.6. Ten numbers: RNEA and
/// CRBA move and apply these, three times cheaper than a general [`Spatial`].
#[derive(Clone, Copy)]
struct Rigid<T> {
    m: T,
    mc: [T; 3],
    j: [T; 6],
}

impl Rigid<f32> {
    #[inline(always)]
    fn splat(&self) -> Rigid<F> {
        Rigid { m: F::splat(self.m), mc: splat_all(&self.mc), j: splat_all(&self.j) }
    }
}

/// What an inertia does to a twist: `I T`.
trait Inertia {
    fn apply(&self, w: &V3, v: &V3) -> (V3, V3);

    /// `I Z` for a joint's twist `Z = (turn ẑ, slide ẑ)`: `turn` times the third column of the
    /// top half plus `slide` times that of the bottom half, without multiplying the zeros.
    fn apply_z(&self, link: &Link) -> (V3, V3);
}

impl Inertia for Rigid<F> {
    /// `(J_o ω + m c × v, m v − m c × ω)`.
    #[inline(always)]
    fn apply(&self, w: &V3, v: &V3) -> (V3, V3) {
        let j = &self.j;
        let jw = [
            j[4].mul_add(w[2], j[3].mul_add(w[1], j[0] * w[0])),
            j[5].mul_add(w[2], j[1].mul_add(w[1], j[3] * w[0])),
            j[2].mul_add(w[2], j[5].mul_add(w[1], j[4] * w[0])),
        ];
        let cw = cross(&self.mc, w);
        (
            add(&jw, &cross(&self.mc, v)),
            array(
                #[inline(always)]
                |a| self.m * v[a] - cw[a],
            ),
        )
    }

    /// `(t J_o ẑ + s m c × ẑ, s m ẑ − t m c × ẑ)`, `m c × ẑ = (m c_y, −m c_x, 0)`.
    #[inline(always)]
    fn apply_z(&self, link: &Link) -> (V3, V3) {
        let (t, s) = (F::splat(link.turn), F::splat(link.slide));
        let (j, mc) = (&self.j, &self.mc);
        (
            [j[4].mul_add(t, mc[1] * s), j[5].mul_add(t, -(mc[0] * s)), j[2] * t],
            [-(mc[1] * t), mc[0] * t, self.m * s],
        )
    }
}

/// The entries of a symmetric 3x3 matrix in the order of [`Rigid::j`]: xx, yy, zz, xy, xz, yz.
const SYMMETRIC: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];

impl Rigid<F> {
    #[inline(always)]
    fn add(&mut self, o: &Self) {
        self.m = self.m + o.m;
        self.mc = add(&self.mc, &o.mc);
        self.j = array(
            #[inline(always)]
            |k| self.j[k] + o.j[k],
        );
    }

    /// The same body in frame j − 1 (`x' = R x + p`): `m c' = R m c + m p` and
    /// `J_o' = R J_o Rᵀ + m (|p|² 1 − p pᵀ) + 2 (d · p) 1 − (p dᵀ + d pᵀ)`, `d = R m c`.
    #[inline(always)]
    fn moved_to_parent(&self, link: &Link, at: &(F, F, V3)) -> Self {
        let (s, c, p) = at;
        let d = link.to_parent(*s, *c, &self.mc);
        let rot = link.conjugate_symmetric(*s, *c, &self.j);
        let (pp, dp) = (dot(p, p), dot(&d, p));
        let j = array(
            #[inline(always)]
            |e| {
                let (a, k) = SYMMETRIC[e];
                let diag = if a == k { self.m * pp + dp + dp } else { F::ZERO };
                rot[e] + diag - self.m * p[a] * p[k] - (p[a] * d[k] + d[a] * p[k])
            },
        );
        Rigid { m: self.m, mc: add(&d, &scale(p, self.m)), j }
    }

    /// `J_o` as a matrix.
    #[inline(always)]
    fn rotational(&self) -> M3 {
        let j = &self.j;
        [[j[0], j[3], j[4]], [j[3], j[1], j[5]], [j[4], j[5], j[2]]]
    }

    /// The general form, `[[J_o, m c̃], [m c̃ᵀ, m 1]]`.
    #[inline(always)]
    fn spatial(&self) -> Spatial {
        let (m, z) = (self.m, F::ZERO);
        Spatial { a: self.rotational(), b: skew(&self.mc), c: [[m, z, z], [z, m, z], [z, z, m]] }
    }
}

/// `R X Rᵀ` for frame j in frame j − 1: rows of `X Rᵀ` are `R` (rows of X); then `R` times each
/// column.
#[inline(always)]
fn conjugated(link: &Link, (s, c, _): &(F, F, V3), x: &M3) -> M3 {
    let y: M3 = array(
        #[inline(always)]
        |i| link.to_parent(*s, *c, &x[i]),
    );
    let cols: M3 = array(
        #[inline(always)]
        |k| link.to_parent(*s, *c, &[y[0][k], y[1][k], y[2][k]]),
    );
    transpose(&cols)
}

/// A general spatial inertia `[[A, B], [Bᵀ, C]]` in its three 3x3 blocks, rows first: an
/// articulated body's (ABA).
#[derive(Clone, Copy)]
struct Spatial {
    a: M3,
    b: M3,
    c: M3,
}

impl Inertia for Spatial {
    /// `(A ω + B v, Bᵀ ω + C v)`.
    #[inline(always)]
    fn apply(&self, w: &V3, v: &V3) -> (V3, V3) {
        (add(&mat_vec(&self.a, w), &mat_vec(&self.b, v)), add(&mat_t_vec(&self.b, w), &mat_vec(&self.c, v)))
    }

    /// `(t A ẑ + s B ẑ, t Bᵀ ẑ + s C ẑ)`.
    #[inline(always)]
    fn apply_z(&self, link: &Link) -> (V3, V3) {
        let (t, s) = (F::splat(link.turn), F::splat(link.slide));
        (
            array(
                #[inline(always)]
                |r| self.a[r][2].mul_add(t, self.b[r][2] * s),
            ),
            array(
                #[inline(always)]
                |r| self.b[2][r].mul_add(t, self.c[r][2] * s),
            ),
        )
    }
}

impl Spatial {
    #[inline(always)]
    fn add(&mut self, o: &Self) {
        for (x, y) in [(&mut self.a, &o.a), (&mut self.b, &o.b), (&mut self.c, &o.c)] {
            for i in 0..3 {
                x[i] = add(&x[i], &y[i]);
            }
        }
    }

    /// The inertia of frame j in frame j − 1, `X_jᵀ I X_j` with `X_j = Ad_{H⁻¹}`: the blocks
    /// rotated, `R · Rᵀ`, then moved by p, `A' = A − B p̃ + p̃ Bᵀ − p̃ C p̃`, `B' = B + p̃ C`.
    #[inline(always)]
    fn moved_to_parent(&self, link: &Link, at: &(F, F, V3)) -> Self {
        let p = &at.2;
        let (a, b, cc) =
            (conjugated(link, at, &self.a), conjugated(link, at, &self.b), conjugated(link, at, &self.c));
        // X p̃ = −(p̃ Xᵀ)ᵀ, since p̃ᵀ = −p̃: `minus_bp` = −B p̃, `minus_pcp` = −p̃ C p̃ (added where
        // the formula subtracts, the same to the bit; not negated by `[T; N]::map`, as
        // [`splat_all`] says).
        let pc = skew_mul(p, &cc);
        let pbt = skew_mul(p, &transpose(&b));
        let minus_bp = transpose(&skew_mul(p, &transpose(&b)));
        let minus_pcp = transpose(&skew_mul(p, &transpose(&pc)));
        Spatial {
            a: array(
                #[inline(always)]
                |i| {
                    array(
                        #[inline(always)]
                        |k| a[i][k] + minus_bp[i][k] + pbt[i][k] + minus_pcp[i][k],
                    )
                },
            ),
            b: array(
                #[inline(always)]
                |i| add(&b[i], &pc[i]),
            ),
            c: cc,
        }
    }
}

impl FastModel {
    /// The chain's joints as its coordinates ([`Chain::joint_chain`]); a chain whose mimic joints
    /// are coupled runs through [`crate::dynamics::batch::run_coupled`].
    pub fn new(chain: &Chain, gravity: &Vector3<f64>) -> Self {
        let chain = &*chain.joint_chain();
        let steps = Steps::new(chain, gravity);
        let links = steps
            .links
            .iter()
            .map(|l| Link {
                p: l.p.map(|x| x as f32),
                beta: l.beta.map(|x| x as f32),
                offset: l.offset as f32,
                turn: l.turn as f32,
                slide: l.slide as f32,
                body: Rigid { m: l.mass as f32, mc: l.mc.map(|x| x as f32), j: l.j.map(|x| x as f32) },
            })
            .collect();
        Self { chain: chain.clone(), links, gravity: steps.gravity.map(|x| x as f32) }
    }

    pub fn chain(&self) -> &Chain {
        &self.chain
    }
}

/// The batch on the fast path: `n × algo.out_len(dof)` values, row-major, as
/// [`crate::dynamics::run_cpu`] gives them (and with its checks of the inputs), read and written
/// in the batch's scalar type (f32 or f64; the arithmetic is f32).
pub fn run<T: Real>(model: &FastModel, algo: Algorithm, batch: &Batch<T>) -> Result<Vec<T>> {
    // run_into checks the batch (a ragged one before it reads `out`'s length).
    let n = batch.q.len() / model.links.len().max(1);
    // Zeroed, not poisoned: the allocator's zero pages cost no pass of their own, where a NaN
    // poison cost CRBA's 49 values per row a second pass over memory. The tests poison the
    // buffers they give `run_into` instead (tests/fast.rs).
    let mut out = T::zeros(n * algo.out_len(model.links.len()));
    run_into(model, algo, batch, &mut out)?;
    Ok(out)
}

/// [`run`] into `out`, which holds `n × algo.out_len(dof)` values: a caller that keeps its
/// buffer (the bench's kernel-only time) allocates nothing per call.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::dynamics::{Algorithm, Batch};
/// use screwbatch::fast::dynamics::{FastModel, run_into};
/// let panda = screwbatch::Chain::builtin("panda")?;
/// let model = FastModel::new(&panda, &Vector3::new(0.0, 0.0, -9.81));
/// let q = [0.0f32, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8];
/// let mut m = [0.0f32; 49];
/// run_into(&model, Algorithm::Crba, &Batch { q: &q, qd: &[], qdd_or_tau: &[] }, &mut m)?;
/// assert!((0..7).all(|i| m[8 * i] > 0.0 && (0..7).all(|j| m[7 * i + j] == m[7 * j + i])));
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn run_into<T: Real>(model: &FastModel, algo: Algorithm, batch: &Batch<T>, out: &mut [T]) -> Result<()> {
    let n = batch.check(&model.chain, algo)?;
    let dof = model.links.len();
    let out_len = algo.out_len(dof);
    if out.len() != n * out_len {
        return Err(crate::error::Error::Shape {
            input: "out".into(),
            message: format!("{} values for {n} rows of {out_len}", out.len()),
        });
    }
    let (q, qd, x) = (batch.q, batch.qd, batch.qdd_or_tau);
    // One instantiation of the block loop per algorithm (with a match inside it LLVM compiled
    // the three into one body, and RNEA ran at 60% of its speed). CRBA compiled for AVX-512
    // ran at half its AVX2 speed on an AMD EPYC with AVX-512 (BENCHMARKS.md: the log's entry on
    // CRBA on AVX-512 at AVX2's width): it takes AVX2.
    let ok = match algo {
        Algorithm::Rnea => blocks(
            model,
            [q, qd, x],
            out,
            out_len,
            Simd::Avx512,
            #[inline(always)]
            |s, _| {
                rnea(model, s);
                true
            },
        ),
        // CRBA reads q alone; its q̇ and x are not checked, and not read.
        Algorithm::Crba => blocks(
            model,
            [q, &[], &[]],
            out,
            out_len,
            Simd::Avx2,
            #[inline(always)]
            |s, _| {
                crba(model, s);
                true
            },
        ),
        Algorithm::Aba => blocks(
            model,
            [q, qd, x],
            out,
            out_len,
            Simd::Avx512,
            #[inline(always)]
            |s, count| aba(model, s, count),
        ),
    };
    if !ok {
        return Err(crate::dynamics::batch::massless(&model.chain));
    }
    Ok(())
}

/// The blocks of a batch over the cores, each gathered into the lanes, run through `kernel`
/// compiled for the best instruction set up to `cap`, and stored; `false` if `kernel` said so of
/// any block (ABA's joint without inertia).
#[inline(always)]
fn blocks<T: Real>(
    model: &FastModel,
    [q, qd, x]: [&[T]; 3],
    out: &mut [T],
    out_len: usize,
    cap: Simd,
    kernel: impl Fn(&mut Scratch, usize) -> bool + Sync,
) -> bool {
    let dof = model.links.len();
    fn rows<T>(d: &[T], dof: usize, at: usize, count: usize) -> &[T] {
        if d.is_empty() { d } else { &d[at * dof..(at + count) * dof] }
    }
    let massless = std::sync::atomic::AtomicBool::new(false);
    out.par_chunks_mut(TASK * out_len.max(1)).enumerate().for_each(|(task, out)| {
        let mut scratch = Scratch::new(dof);
        for (b, out) in out.chunks_mut(LANES * out_len.max(1)).enumerate() {
            let at = task * TASK + b * LANES;
            let count = out.len() / out_len.max(1);
            let ok = with_simd_up_to(
                cap,
                #[inline(always)]
                || {
                    scratch.gather(
                        rows(q, dof, at, count),
                        rows(qd, dof, at, count),
                        rows(x, dof, at, count),
                        count,
                    );
                    let ok = kernel(&mut scratch, count);
                    for l in 0..count {
                        for (o, v) in out[l * out_len..(l + 1) * out_len].iter_mut().zip(&scratch.out) {
                            *o = T::from_f32(v.0[l]);
                        }
                    }
                    ok
                },
            );
            if !ok {
                massless.store(true, std::sync::atomic::Ordering::Relaxed);
            }
        }
    });
    !massless.into_inner()
}

/// Per block: the inputs over the lanes, and what the passes keep per link.
struct Scratch {
    q: Vec<F>,
    qd: Vec<F>,
    x: Vec<F>,
    /// Per link: `sin`, `cos` of its turn, and its origin in its parent's frame.
    placement: Vec<(F, F, V3)>,
    /// Per link: its body twist (ABA), and its velocity-product acceleration `ad_T Z q̇`.
    twist: Vec<(V3, V3)>,
    bias_acceleration: Vec<(V3, V3)>,
    /// Per link: its wrench (RNEA), or its bias wrench (ABA).
    wrench: Vec<(V3, V3)>,
    /// Per link: the composite inertia (CRBA), the articulated inertia (ABA).
    composite: Vec<Rigid<F>>,
    inertia: Vec<Spatial>,
    /// ABA: `U = I^A Z`, `D = Zᵀ U`, `u = τ − Zᵀ p^A`.
    u: Vec<(V3, V3)>,
    d: Vec<F>,
    /// τ (RNEA), M row-major (CRBA), q̈ (ABA).
    out: Vec<F>,
}

impl Scratch {
    fn new(dof: usize) -> Self {
        let zero3 = [F::ZERO; 3];
        let zero33 = [zero3; 3];
        Self {
            q: vec![F::ZERO; dof],
            qd: vec![F::ZERO; dof],
            x: vec![F::ZERO; dof],
            placement: vec![(F::ZERO, F::ZERO, zero3); dof],
            twist: vec![(zero3, zero3); dof],
            bias_acceleration: vec![(zero3, zero3); dof],
            wrench: vec![(zero3, zero3); dof],
            composite: vec![Rigid { m: F::ZERO, mc: zero3, j: [F::ZERO; 6] }; dof],
            inertia: vec![Spatial { a: zero33, b: zero33, c: zero33 }; dof],
            u: vec![(zero3, zero3); dof],
            d: vec![F::ZERO; dof],
            out: vec![F::ZERO; dof * dof],
        }
    }

    /// Lanes past `count` get zeros (a valid state: their outputs are not written).
    #[inline(always)]
    fn gather<T: Real>(&mut self, q: &[T], qd: &[T], x: &[T], count: usize) {
        let dof = self.q.len();
        for (dst, src) in [(&mut self.q, q), (&mut self.qd, qd), (&mut self.x, x)] {
            gather_rows(src, dof, count, dst);
        }
    }
}

/// `x × ẑ = (x_y, −x_x, 0)`, scaled.
#[inline(always)]
fn cross_z(x: &V3, s: F) -> V3 {
    [x[1] * s, -(x[0] * s), F::ZERO]
}

impl Link {
    /// `[cos β, sin β, cos 2β, sin 2β]` in every lane.
    #[inline(always)]
    fn beta_lanes(&self) -> [F; 4] {
        splat_all(&self.beta)
    }

    /// `R_jᵀ x`, `R_j = Rot(x, β) Rot(z, φ)`: `Rot(z, −φ) (Rot(x, −β) x)`.
    #[inline(always)]
    fn to_child(&self, s: F, c: F, x: &V3) -> V3 {
        let [cb, sb, ..] = self.beta_lanes();
        let u = [x[0], x[1].mul_add(cb, x[2] * sb), x[2].mul_add(cb, -(x[1] * sb))];
        [u[0].mul_add(c, u[1] * s), u[1].mul_add(c, -(u[0] * s)), u[2]]
    }

    /// `R_j x`: `Rot(x, β) (Rot(z, φ) x)`.
    #[inline(always)]
    fn to_parent(&self, s: F, c: F, x: &V3) -> V3 {
        let [cb, sb, ..] = self.beta_lanes();
        let u = [x[0].mul_add(c, -(x[1] * s)), x[0].mul_add(s, x[1] * c), x[2]];
        [u[0], u[1].mul_add(cb, -(u[2] * sb)), u[1].mul_add(sb, u[2] * cb)]
    }

    /// `R_j J R_jᵀ` for a symmetric J in [`Rigid::j`]'s order, one plane turn at a time. A turn by
    /// φ in the (x, y) plane gives `J'_xx = h + t`, `J'_yy = h − t`, `J'_xy = sin 2φ k + cos 2φ J_xy`
    /// with `h, k = (J_xx ± J_yy) / 2` and `t = cos 2φ k − sin 2φ J_xy`, turns `(J_xz, J_yz)` as a
    /// vector and keeps `J_zz`; the turn by β about x is the same in the (y, z) plane.
    #[inline(always)]
    fn conjugate_symmetric(&self, s: F, c: F, j: &[F; 6]) -> [F; 6] {
        #[inline(always)]
        fn plane(c2: F, s2: F, xx: F, yy: F, xy: F) -> (F, F, F) {
            let (h, k) = ((xx + yy) * 0.5, (xx - yy) * 0.5);
            let t = c2.mul_add(k, -(s2 * xy));
            (h + t, h - t, s2.mul_add(k, c2 * xy))
        }
        let [xx, yy, zz, xy, xz, yz] = *j;
        let (xx, yy, xy) = plane(c.mul_add(c, -(s * s)), (c + c) * s, xx, yy, xy);
        let (xz, yz) = (xz.mul_add(c, -(yz * s)), xz.mul_add(s, yz * c));
        let [cb, sb, c2b, s2b] = self.beta_lanes();
        let (yy, zz, yz) = plane(c2b, s2b, yy, zz, yz);
        let (xy, xz) = (xy.mul_add(cb, -(xz * sb)), xy.mul_add(sb, xz * cb));
        [xx, yy, zz, xy, xz, yz]
    }

    /// A twist of frame j − 1 in frame j, `Ad_{H⁻¹} (ω, v) = (Rᵀ ω, Rᵀ (v − p × ω))`.
    #[inline(always)]
    fn twist_to_child(&self, (s, c, p): &(F, F, V3), w: &V3, v: &V3) -> (V3, V3) {
        (self.to_child(*s, *c, w), self.to_child(*s, *c, &sub(v, &cross(p, w))))
    }

    /// A wrench of frame j in frame j − 1, `Ad_{H⁻¹}ᵀ (m, f) = (R m + p × R f, R f)`.
    #[inline(always)]
    fn wrench_to_parent(&self, (s, c, p): &(F, F, V3), m: &V3, f: &V3) -> (V3, V3) {
        let rf = self.to_parent(*s, *c, f);
        (add(&self.to_parent(*s, *c, m), &cross(p, &rf)), rf)
    }

    /// `Z_jᵀ W`: the joint's share of a wrench.
    #[inline(always)]
    fn project(&self, m: &V3, f: &V3) -> F {
        m[2] * self.turn + f[2] * self.slide
    }

    /// `sin`, `cos` of the turn at θ, and frame j's origin in frame j − 1: `p_j` and the slide
    /// along `Rot(x, β) ẑ = (0, −sin β, cos β)`.
    #[inline(always)]
    fn placement(&self, theta: F) -> (F, F, V3) {
        let (s, c) = sincos(theta.mul_add(F::splat(self.turn), F::splat(self.offset)));
        let d = theta * self.slide;
        let p = &self.p;
        (
            s,
            c,
            [
                F::splat(p[0]),
                d.mul_add(F::splat(-self.beta[1]), F::splat(p[1])),
                d.mul_add(F::splat(self.beta[0]), F::splat(p[2])),
            ],
        )
    }
}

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
fn rnea(model: &FastModel, s: &mut Scratch) {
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
fn crba(model: &FastModel, s: &mut Scratch) {
    let n = model.links.len();
    for (j, link) in model.links.iter().enumerate() {
        s.placement[j] = link.placement(s.q[j]);
        s.composite[j] = link.body.splat();
    }
    // I^c_{j−1} += X_jᵀ I^c_j X_j.
    for j in (1..n).rev() {
        let moved = s.composite[j].moved_to_parent(&model.links[j], &s.placement[j]);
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
fn aba(model: &FastModel, s: &mut Scratch, count: usize) -> bool {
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
            let moved = ia.moved_to_parent(link, &s.placement[j]);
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

//! The spatial algebra over the lanes: a link's moves of vectors, twists and wrenches between its
//! frame and its parent's, and the rigid and articulated inertias that RNEA, CRBA and ABA apply
//! and move.

use crate::fast::lanes::{
    F, M3, V3, add, array, cross, dot, mat_t_vec, mat_vec, scale, sincos, skew, skew_mul, splat_all, sub,
    transpose,
};

#[derive(Clone, Copy)]
pub(in crate::fast) struct Link {
    /// `p_j`, frame j's origin in frame j − 1 at `θ_j = 0`.
    pub(super) p: [f32; 3],
    /// `cos β_j`, `sin β_j`, `cos 2β_j`, `sin 2β_j` of the constant turn about x.
    pub(super) beta: [f32; 4],
    /// `δ_j`: the turn about z is `turn θ_j + δ_j` (`Step::offset`).
    pub(super) offset: f32,
    pub(super) turn: f32,
    pub(super) slide: f32,
    pub(super) body: Rigid<f32>,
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
    pub(super) fn twist_to_child(&self, (s, c, p): &(F, F, V3), w: &V3, v: &V3) -> (V3, V3) {
        (self.to_child(*s, *c, w), self.to_child(*s, *c, &sub(v, &cross(p, w))))
    }

    /// A wrench of frame j in frame j − 1, `Ad_{H⁻¹}ᵀ (m, f) = (R m + p × R f, R f)`.
    #[inline(always)]
    pub(super) fn wrench_to_parent(&self, (s, c, p): &(F, F, V3), m: &V3, f: &V3) -> (V3, V3) {
        let rf = self.to_parent(*s, *c, f);
        (add(&self.to_parent(*s, *c, m), &cross(p, &rf)), rf)
    }

    /// `Z_jᵀ W`: the joint's share of a wrench.
    #[inline(always)]
    pub(super) fn project(&self, m: &V3, f: &V3) -> F {
        m[2] * self.turn + f[2] * self.slide
    }

    /// `sin`, `cos` of the turn at θ, and frame j's origin in frame j − 1: `p_j` and the slide
    /// along `Rot(x, β) ẑ = (0, −sin β, cos β)`.
    #[inline(always)]
    pub(super) fn placement(&self, theta: F) -> (F, F, V3) {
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

/// A rotation `R` of a child frame in its parent's, over the lanes: what the inertias' moves
/// to the parent need of it. A chain's link turns by two plane turns ([`LinkTurn`]); a tree's
/// joint by a general rotation matrix.
pub(in crate::fast) trait Turn {
    /// `R x`.
    fn to_parent(&self, x: &V3) -> V3;
    /// `R J Rᵀ` for a symmetric J in [`Rigid::j`]'s order.
    fn conjugate_symmetric(&self, j: &[F; 6]) -> [F; 6];
}

/// A chain link's rotation at its joint's `sin`, `cos`.
pub(super) struct LinkTurn<'a> {
    pub(super) link: &'a Link,
    pub(super) s: F,
    pub(super) c: F,
}

impl Turn for LinkTurn<'_> {
    #[inline(always)]
    fn to_parent(&self, x: &V3) -> V3 {
        self.link.to_parent(self.s, self.c, x)
    }
    #[inline(always)]
    fn conjugate_symmetric(&self, j: &[F; 6]) -> [F; 6] {
        self.link.conjugate_symmetric(self.s, self.c, j)
    }
}

/// A general rotation, row-major.
pub(in crate::fast) struct Matrix<'a>(pub(in crate::fast) &'a [F; 9]);

impl Turn for Matrix<'_> {
    #[inline(always)]
    fn to_parent(&self, x: &V3) -> V3 {
        let r = self.0;
        array(
            #[inline(always)]
            |a| r[3 * a].mul_add(x[0], r[3 * a + 1].mul_add(x[1], r[3 * a + 2] * x[2])),
        )
    }
    #[inline(always)]
    fn conjugate_symmetric(&self, j: &[F; 6]) -> [F; 6] {
        let m: M3 = [[j[0], j[3], j[4]], [j[3], j[1], j[5]], [j[4], j[5], j[2]]];
        let c = conjugated(self, &m);
        [c[0][0], c[1][1], c[2][2], c[0][1], c[0][2], c[1][2]]
    }
}

/// `x × ẑ = (x_y, −x_x, 0)`, scaled.
#[inline(always)]
pub(super) fn cross_z(x: &V3, s: F) -> V3 {
    [x[1] * s, -(x[0] * s), F::ZERO]
}

/// A rigid body's inertia in some frame: mass, first moment `m c`, and the rotational inertia
/// about the frame's origin `J_o` (xx, yy, zz, xy, xz, yz), section 1.6. Ten numbers: RNEA and
/// CRBA move and apply these, three times cheaper than a general [`Spatial`].
#[derive(Clone, Copy, Debug)]
pub(in crate::fast) struct Rigid<T> {
    pub(in crate::fast) m: T,
    pub(in crate::fast) mc: [T; 3],
    pub(in crate::fast) j: [T; 6],
}

impl Rigid<f32> {
    #[inline(always)]
    pub(in crate::fast) fn splat(&self) -> Rigid<F> {
        Rigid { m: F::splat(self.m), mc: splat_all(&self.mc), j: splat_all(&self.j) }
    }
}

/// What an inertia does to a twist: `I T`.
pub(in crate::fast) trait Inertia {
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
    pub(in crate::fast) fn add(&mut self, o: &Self) {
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
    pub(in crate::fast) fn moved_to_parent(&self, turn: &impl Turn, p: &V3) -> Self {
        let d = turn.to_parent(&self.mc);
        let rot = turn.conjugate_symmetric(&self.j);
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
    pub(in crate::fast) fn spatial(&self) -> Spatial {
        let (m, z) = (self.m, F::ZERO);
        Spatial { a: self.rotational(), b: skew(&self.mc), c: [[m, z, z], [z, m, z], [z, z, m]] }
    }
}

/// `R X Rᵀ` for frame j in frame j − 1: rows of `X Rᵀ` are `R` (rows of X); then `R` times each
/// column.
#[inline(always)]
fn conjugated(turn: &impl Turn, x: &M3) -> M3 {
    let y: M3 = array(
        #[inline(always)]
        |i| turn.to_parent(&x[i]),
    );
    let cols: M3 = array(
        #[inline(always)]
        |k| turn.to_parent(&[y[0][k], y[1][k], y[2][k]]),
    );
    transpose(&cols)
}

/// A general spatial inertia `[[A, B], [Bᵀ, C]]` in its three 3x3 blocks, rows first: an
/// articulated body's (ABA).
#[derive(Clone, Copy)]
pub(in crate::fast) struct Spatial {
    pub(in crate::fast) a: M3,
    pub(in crate::fast) b: M3,
    pub(in crate::fast) c: M3,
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
    pub(in crate::fast) fn add(&mut self, o: &Self) {
        for (x, y) in [(&mut self.a, &o.a), (&mut self.b, &o.b), (&mut self.c, &o.c)] {
            for i in 0..3 {
                x[i] = add(&x[i], &y[i]);
            }
        }
    }

    /// The inertia of frame j in frame j − 1, `X_jᵀ I X_j` with `X_j = Ad_{H⁻¹}`: the blocks
    /// rotated, `R · Rᵀ`, then moved by p, `A' = A − B p̃ + p̃ Bᵀ − p̃ C p̃`, `B' = B + p̃ C`.
    #[inline(always)]
    pub(in crate::fast) fn moved_to_parent(&self, turn: &impl Turn, p: &V3) -> Self {
        let (a, b, cc) = (conjugated(turn, &self.a), conjugated(turn, &self.b), conjugated(turn, &self.c));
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

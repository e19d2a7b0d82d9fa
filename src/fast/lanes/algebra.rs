//! 3-vectors and 3×3 matrices over the lanes.

use super::{F, array};

/// A 3-vector over the lanes.
pub type V3 = [F; 3];

/// A 3x3 matrix over the lanes, by rows.
pub type M3 = [V3; 3];

#[inline(always)]
pub fn cross(a: &V3, b: &V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

#[inline(always)]
pub fn add(a: &V3, b: &V3) -> V3 {
    array(
        #[inline(always)]
        |i| a[i] + b[i],
    )
}

#[inline(always)]
pub fn sub(a: &V3, b: &V3) -> V3 {
    array(
        #[inline(always)]
        |i| a[i] - b[i],
    )
}

#[inline(always)]
pub fn scale(a: &V3, s: F) -> V3 {
    array(
        #[inline(always)]
        |i| a[i] * s,
    )
}

#[inline(always)]
pub fn dot(a: &V3, b: &V3) -> F {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
pub fn mat_vec(m: &M3, x: &V3) -> V3 {
    array(
        #[inline(always)]
        |i| dot(&m[i], x),
    )
}

#[inline(always)]
pub fn mat_t_vec(m: &M3, x: &V3) -> V3 {
    array(
        #[inline(always)]
        |i| m[0][i] * x[0] + m[1][i] * x[1] + m[2][i] * x[2],
    )
}

#[inline(always)]
pub fn transpose(m: &M3) -> M3 {
    array(
        #[inline(always)]
        |i| {
            array(
                #[inline(always)]
                |k| m[k][i],
            )
        },
    )
}

#[inline(always)]
pub fn mat_mul(a: &M3, b: &M3) -> M3 {
    array(
        #[inline(always)]
        |i| mat_t_vec(b, &a[i]),
    )
}

/// `x̃`, eq. (1.1): `x̃ y = x × y`.
#[inline(always)]
pub fn skew(x: &V3) -> M3 {
    [[F::ZERO, -x[2], x[1]], [x[2], F::ZERO, -x[0]], [-x[1], x[0], F::ZERO]]
}

/// `p̃ X`: column k is `p × X[:, k]`.
#[inline(always)]
pub fn skew_mul(p: &V3, x: &M3) -> M3 {
    let cols: M3 = array(
        #[inline(always)]
        |k| cross(p, &[x[0][k], x[1][k], x[2][k]]),
    );
    transpose(&cols)
}

/// The identity in every lane.
#[inline(always)]
pub fn identity() -> M3 {
    array(
        #[inline(always)]
        |i| {
            array(
                #[inline(always)]
                |k| if i == k { F::splat(1.0) } else { F::ZERO },
            )
        },
    )
}

/// `1 + a X + b X²` for `X = x̃`, `X² = x xᵀ − |x|² 1`.
#[inline(always)]
pub fn rodrigues(x: &V3, a: F, b: F) -> M3 {
    let xx = dot(x, x);
    let k = skew(x);
    array(
        #[inline(always)]
        |i| {
            array(
                #[inline(always)]
                |c| {
                    let id = if i == c { F::splat(1.0) } else { F::ZERO };
                    let sq = x[i] * x[c] - if i == c { xx } else { F::ZERO };
                    id + k[i][c] * a + sq * b
                },
            )
        },
    )
}

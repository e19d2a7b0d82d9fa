//! The exponentials and logs of SO(3) and SE(3) over the lanes.

use super::{
    F, LANES, M3, TAYLOR_THETA_SQ, V3, add, array, atan2_upper, cross, dot, rodrigues, scale, sincos,
};

/// The rotation vector `θ ω̂` of rotations `r` (by rows), as `so3_log` in
/// `shaders/common/lie.wgsl` and [`crate::lie::so3::log`]: `θ / sin θ` times the skew part's
/// `sin θ ω̂`, with its series near 0; where `cos θ ≤ −0.9` the axis from the symmetric part
/// `(R + Rᵀ)/2 = cos θ 1 + (1 − cos θ) ω̂ω̂ᵀ` (its column of the largest diagonal), signed by the
/// skew part. Both are computed in every lane, and each lane keeps its own.
#[inline(always)]
pub fn so3_log(r: &M3) -> V3 {
    let axis_sin = [(r[2][1] - r[1][2]) * 0.5, (r[0][2] - r[2][0]) * 0.5, (r[1][0] - r[0][1]) * 0.5];
    let s = dot(&axis_sin, &axis_sin).map(f32::sqrt);
    let c = ((r[0][0] + r[1][1] + r[2][2] - 1.0) * 0.5).map(|x| x.clamp(-1.0, 1.0));
    let theta = atan2_upper(s, c);
    let t2 = theta * theta;
    let series = F::splat(1.0) + t2 * (1.0 / 6.0) + t2 * t2 * (7.0 / 360.0);
    let scale = F::select(&t2.lt(F::splat(TAYLOR_THETA_SQ)), series, theta / s);
    // Near π: column k of ω̂ω̂ᵀ = ((R + Rᵀ)/2 − c 1)/(1 − c) is ω̂ ω̂_k, ±ω̂ once normalised.
    let k = (F::splat(1.0) - c).map(|x| 1.0 / x);
    let outer: M3 = array(|i| {
        array(|j| {
            let sym = (r[i][j] + r[j][i]) * 0.5;
            if i == j { (sym - c) * k } else { sym * k }
        })
    });
    let (mut col, mut d) = ([outer[0][0], outer[1][0], outer[2][0]], outer[0][0]);
    for (m, row) in outer.iter().enumerate().skip(1) {
        let larger = d.lt(row[m]);
        col = array(|i| F::select(&larger, outer[i][m], col[i]));
        d = F::select(&larger, row[m], d);
    }
    let inv_norm = dot(&col, &col).map(|x| 1.0 / x.sqrt());
    let sign = dot(&col, &axis_sin).map(|x| if x < 0.0 { -1.0 } else { 1.0 });
    let near_pi: [bool; LANES] = array(|l| c.0[l] <= -0.9);
    array(|i| F::select(&near_pi, col[i] * inv_norm * sign * theta, axis_sin[i] * scale))
}

/// `exp` of a twist `(ω, v)` (1.51): `R = 1 + A ω̃ + B ω̃²`, `p = v + B ω × v + C ω × (ω × v)`,
/// with `A, B, C` as `exp_coefficients` in `shaders/common/lie.wgsl`.
#[inline(always)]
pub fn se3_exp(w: &V3, v: &V3) -> (M3, V3) {
    let t2 = dot(w, w);
    let taylor = t2.lt(F::splat(TAYLOR_THETA_SQ));
    let theta = t2.map(|x| x.max(TAYLOR_THETA_SQ).sqrt());
    let (sh, ch) = sincos(theta * 0.5);
    let s = sh * ch * 2.0;
    let half = sh * theta.map(|x| 1.0 / x);
    let a = F::select(
        &taylor,
        F::splat(1.0) - t2 * (1.0 / 6.0) + t2 * t2 * (1.0 / 120.0),
        s * theta.map(|x| 1.0 / x),
    );
    let b =
        F::select(&taylor, F::splat(0.5) - t2 * (1.0 / 24.0) + t2 * t2 * (1.0 / 720.0), half * half * 2.0);
    let c = F::select(
        &taylor,
        F::splat(1.0 / 6.0) - t2 * (1.0 / 120.0) + t2 * t2 * (1.0 / 5040.0),
        (theta - s) * (t2 * theta).map(|x| 1.0 / x),
    );
    let wxv = cross(w, v);
    (rodrigues(w, a, b), add(&add(v, &scale(&wxv, b)), &scale(&cross(w, &wxv), c)))
}

/// `(1 − x̃/2)⁻¹ (1 + x̃/2) = 1 + 4/(4 + |x|²) (x̃ + x̃²/2)`.
#[inline(always)]
pub fn cayley(x: &V3) -> M3 {
    let k = (F::splat(4.0) + dot(x, x)).map(|d| 4.0 / d);
    rodrigues(x, k, k * 0.5)
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Vector3};
    use proptest::prelude::*;

    use super::super::{F, LANES, M3, array};
    use super::*;
    use crate::lie::so3;

    proptest! {
        /// The log of f32 rotations against the reference's log of the same entries: θ from 0 to
        /// π, near 0 (the series) and near π (the axis from the symmetric part), 2e-6 rad. Within
        /// 1e-5 of π, where ±ω are both logs and rounding picks one, either sign.
        #[test]
        fn so3_log_follows_the_reference(
            rotations in prop::collection::vec(
                (
                    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
                    prop_oneof![0.0..std::f64::consts::PI, 0.0..1e-3, Just(0.0), (0.0..1e-3).prop_map(|d| std::f64::consts::PI - d), Just(std::f64::consts::PI)],
                ),
                LANES,
            )
        ) {
            let mats: Vec<Matrix3<f64>> = rotations
                .iter()
                .map(|&((x, y, z), theta)| {
                    let axis = Vector3::new(x, y, z);
                    let axis = if axis.norm() > 1e-3 { axis.normalize() } else { Vector3::z() };
                    so3::exp(&(axis * theta)).map(|v| f64::from(v as f32))
                })
                .collect();
            let r: M3 = array(|i| array(|k| F(array(|l| mats[l][(i, k)] as f32))));
            let w = so3_log(&r);
            for (l, m) in mats.iter().enumerate() {
                let expected = so3::log(m);
                let got = Vector3::new(f64::from(w[0].0[l]), f64::from(w[1].0[l]), f64::from(w[2].0[l]));
                let err = if std::f64::consts::PI - expected.norm() < 1e-5 {
                    (got - expected).norm().min((got + expected).norm())
                } else {
                    (got - expected).norm()
                };
                prop_assert!(err <= 2e-6, "θ = {}: {got} against {expected}: {err:e}", expected.norm());
            }
        }
    }
}

//! The chain as modified Denavit–Hartenberg steps: the constants that the fast path's and the
//! GPU's chain dynamics share (`fast::dynamics`, `shaders/dynamics.wgsl`), in f64.
//!
//! The frames are those of [`ZFactors`] turned about their z axes: link j's frame is `A_1
//! exp(Z_1 θ_1) ··· A_j exp(Z_j θ_j)` there, so its joint's twist is the constant `Z_j = (turn ẑ,
//! slide ẑ)`. Each `A_j`'s rotation is `Rot(z, α_j) Rot(x, β_j) Rot(z, γ_j)` (z-x-z Euler angles);
//! a turn about z commutes with the joint's own turn and slide, so `Rot(z, α_j)` joins frame j − 1
//! and `Rot(z, γ_j)` the joint's angle, and frame j sits in frame j − 1 at `Trans(p_j) Rot(x, β_j)
//! Rot(z, turn θ_j + δ_j) Trans(z, slide θ_j)`: a modified Denavit–Hartenberg step with a general
//! offset `p_j`. Rotating a vector between neighbours then takes two plane turns (8 operations,
//! not 13 for a general 3x3), a symmetric inertia 32 (not 78), and the joint's twist and the
//! outputs (τ, M, q̈) are the same in the turned frames.

use nalgebra::{Matrix3, Vector3};

use super::ZFactors;
use super::fk::snapped;
use crate::lie::Pose;
use crate::model::Chain;

/// A chain's steps, and gravity in its base frame (turned as frame 0 is).
#[derive(Clone, Debug)]
pub(crate) struct Steps {
    pub links: Vec<Step>,
    pub gravity: [f64; 3],
}

/// Link j: its step from frame j − 1 and its body in frame j.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Step {
    /// `p_j`, frame j's origin in frame j − 1 at `θ_j = 0`.
    pub p: [f64; 3],
    /// `cos β_j`, `sin β_j`, `cos 2β_j`, `sin 2β_j` of the constant turn about x, each within
    /// 1e-12 of 0 or ±1 snapped to it.
    pub beta: [f64; 4],
    /// `δ_j`: the turn about z is `turn θ_j + δ_j`. [`zxz_chain`] makes it 0 where it can (and
    /// under 1e-12 it is 0): where it was π, the f32 sum's rounding had tripled RNEA's error on
    /// the iiwa14.
    pub offset: f64,
    pub turn: f64,
    pub slide: f64,
    /// The body in frame j: mass, first moment `m c`, and the rotational inertia about the
    /// frame's origin `J_o` (xx, yy, zz, xy, xz, yz), section 1.6.
    pub mass: f64,
    pub mc: [f64; 3],
    pub j: [f64; 6],
}

impl Steps {
    /// The steps of a chain whose joints are its coordinates ([`Chain::joint_chain`]).
    pub(crate) fn new(chain: &Chain, gravity: &Vector3<f64>) -> Self {
        let factors = ZFactors::new(chain);
        let n = chain.dof();
        let euler = zxz_chain(&factors.links[..n].iter().map(|a| a.r).collect::<Vec<_>>());
        // Frame j is ZFactors' frame j turned by Rot(z, α_{j+1}); the base by Rot(z, α_1); the last
        // frame by −γ_n, so that its δ is 0.
        let alpha = |j: usize| euler.get(j).map_or_else(|| euler.last().map_or(0.0, |e| -e[2]), |e| e[0]);
        let turn_z = |a: f64| {
            let (s, c) = (snapped(a.sin()), snapped(a.cos()));
            Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
        };
        let links = (0..n)
            .map(|j| {
                let [a, beta, gamma] = euler[j];
                let (turn, slide) = factors.turn_and_slide(j);
                let offsets = Pose::new(turn_z(-alpha(j + 1)), Vector3::zeros()) * factors.link_offsets[j];
                let body = chain.link_inertias()[j].transformed(&offsets);
                let (jo, mc) = (body.inertia_origin(), body.com * body.mass);
                let p = turn_z(-a) * factors.links[j].p;
                let delta = wrapped(gamma + alpha(j + 1));
                Step {
                    p: p.into(),
                    beta: [beta.cos(), beta.sin(), (2.0 * beta).cos(), (2.0 * beta).sin()].map(snapped),
                    offset: if delta.abs() > 1e-12 { delta } else { 0.0 },
                    turn,
                    slide,
                    mass: body.mass,
                    mc: mc.into(),
                    j: [jo[(0, 0)], jo[(1, 1)], jo[(2, 2)], jo[(0, 1)], jo[(0, 2)], jo[(1, 2)]],
                }
            })
            .collect();
        Self { links, gravity: (turn_z(-alpha(0)) * gravity).into() }
    }
}

/// `R = Rot(z, α) Rot(x, β) Rot(z, γ)`: both solutions `[α, β, γ]` and `[α + π, −β, γ + π]`,
/// or, where β is 0 or π and only `α ± γ` is defined, `Err((β, atan2(r₁₀, r₀₀)))`.
///
/// R's third column is `(sin α sin β, −cos α sin β, cos β)`, its third row `(sin β sin γ,
/// sin β cos γ, cos β)`.
fn zxz(r: &Matrix3<f64>) -> Result<[[f64; 3]; 2], (f64, f64)> {
    let h = r[(0, 2)].hypot(r[(1, 2)]);
    if h < 1e-12 {
        return Err((if r[(2, 2)] > 0.0 { 0.0 } else { std::f64::consts::PI }, r[(1, 0)].atan2(r[(0, 0)])));
    }
    let solution = |sign: f64| {
        let alpha = (sign * r[(0, 2)]).atan2(-sign * r[(1, 2)]);
        [alpha, (sign * h).atan2(r[(2, 2)]), (sign * r[(2, 0)]).atan2(sign * r[(2, 1)])]
    };
    Ok([solution(1.0), solution(-1.0)])
}

/// An angle in `[−π, π)`.
fn wrapped(x: f64) -> f64 {
    (x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

/// The z-x-z angles of a chain's `A_j`, each solution chosen so that the turn between links,
/// `δ_j = γ_j + α_{j+1}`, is 0 where it can be (URDF's quarter and half turns mostly give 0 or π,
/// and the other solution of `A_{j+1}` turns π the other way); the first link's solution with
/// the smaller turns about z.
fn zxz_chain(rotations: &[Matrix3<f64>]) -> Vec<[f64; 3]> {
    let mut out: Vec<[f64; 3]> = Vec::with_capacity(rotations.len());
    for r in rotations {
        let previous = out.last().map(|e| e[2]);
        let angles = match (zxz(r), previous) {
            (Ok([a, b]), None) => {
                if a[0].abs() + a[2].abs() <= b[0].abs() + b[2].abs() {
                    a
                } else {
                    b
                }
            }
            (Ok([a, b]), Some(g)) => {
                if wrapped(g + a[0]).abs() <= wrapped(g + b[0]).abs() {
                    a
                } else {
                    b
                }
            }
            // Rot(z, α) Rot(x, 0) Rot(z, γ) = Rot(z, α + γ); Rot(z, α) Rot(x, π) Rot(z, γ) =
            // Rot(z, α − γ) Rot(x, π): α cancels the previous γ, and γ takes the rest.
            (Err((beta, phi)), g) => {
                let a = -g.unwrap_or(0.0);
                [a, beta, if beta == 0.0 { phi - a } else { a - phi }]
            }
        };
        out.push(angles);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn turn(axis: nalgebra::Unit<Vector3<f64>>, angle: f64) -> Matrix3<f64> {
        *nalgebra::Rotation3::from_axis_angle(&axis, angle).matrix()
    }

    fn rebuilt([a, b, g]: [f64; 3]) -> Matrix3<f64> {
        turn(Vector3::z_axis(), a) * turn(Vector3::x_axis(), b) * turn(Vector3::z_axis(), g)
    }

    /// `Rot(z, α) Rot(x, β) Rot(z, γ)` gives back R to 1e-12 (a few ulp of f64's arctangents) on
    /// random rotations and at the ends of β, where only `α + γ` is defined.
    #[test]
    fn zxz_angles_rebuild_the_rotation() {
        let mut seed = 7u64;
        let mut uniform = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut cases = vec![
            Matrix3::identity(),
            turn(Vector3::z_axis(), 0.3),
            turn(Vector3::x_axis(), PI) * turn(Vector3::z_axis(), -2.0),
            turn(Vector3::x_axis(), 1e-13) * turn(Vector3::z_axis(), 0.4),
            turn(Vector3::x_axis(), 1e-11) * turn(Vector3::z_axis(), 0.4),
            turn(Vector3::y_axis(), FRAC_PI_2),
        ];
        for _ in 0..1000 {
            let axis = Vector3::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5);
            cases.push(turn(nalgebra::Unit::new_normalize(axis), (2.0 * uniform() - 1.0) * PI));
        }
        for r in &cases {
            match zxz(r) {
                Ok(solutions) => {
                    for e in solutions {
                        assert!((rebuilt(e) - r).amax() < 1e-12, "{r} from {e:?}");
                    }
                }
                Err((beta, phi)) => {
                    let e = [0.3, beta, if beta == 0.0 { phi - 0.3 } else { 0.3 - phi }];
                    assert!((rebuilt(e) - r).amax() < 1e-12, "{r} from {e:?}");
                }
            }
        }
        // Along a chain every rotation is rebuilt, and a URDF's quarter and half turns about x and
        // z leave no turn between links: δ_j = γ_j + α_{j+1} is 0 (mod 2π).
        let chain = zxz_chain(&cases);
        for (e, r) in chain.iter().zip(&cases) {
            assert!((rebuilt(*e) - r).amax() < 1e-12, "{r} from {e:?}");
        }
        let urdf = [
            turn(Vector3::x_axis(), FRAC_PI_2) * turn(Vector3::z_axis(), PI),
            turn(Vector3::z_axis(), PI) * turn(Vector3::x_axis(), -FRAC_PI_2),
            turn(Vector3::x_axis(), -FRAC_PI_2),
            Matrix3::identity(),
            turn(Vector3::z_axis(), PI) * turn(Vector3::x_axis(), FRAC_PI_2),
        ];
        let chain = zxz_chain(&urdf);
        for (j, (e, r)) in chain.iter().zip(&urdf).enumerate() {
            assert!((rebuilt(*e) - r).amax() < 1e-12, "{r} from {e:?}");
            if j > 0 {
                assert!(wrapped(chain[j - 1][2] + e[0]).abs() < 1e-12, "link {j}: {chain:?}");
            }
        }
        // Off the quarter turns, each choice is the documented one: the first link's solution has
        // the smaller |α| + |γ| (3.0 rad against 3.28: not the one whose α alone is smaller), and
        // the next the smaller turn between links (δ = 0.3 against π − 0.3: not the one whose β
        // is nearer −γ).
        let general = [rebuilt([2.9, 0.5, 0.1]), rebuilt([0.2, 0.2, 0.5])];
        let chain = zxz_chain(&general);
        for (e, want) in chain.iter().zip([[2.9, 0.5, 0.1], [0.2, 0.2, 0.5]]) {
            assert!(e.iter().zip(want).all(|(x, y)| (x - y).abs() < 1e-12), "{chain:?}");
        }
        // A quarter turn about x stays one, without turns about z.
        for b in [FRAC_PI_2, -FRAC_PI_2] {
            let [a, beta, g] = zxz_chain(&[turn(Vector3::x_axis(), b)])[0];
            assert!(a.abs() < 1e-15 && (beta - b).abs() < 1e-15 && g.abs() < 1e-15, "{a} {beta} {g}");
        }
    }
}

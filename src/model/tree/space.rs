//! The tree's configuration space: the neutral configuration, random ones, and moving along a
//! velocity (`integrate`) and back (`difference`), joint by joint. A free joint moves by the
//! SE(3) exponential of its body twist, a planar one by the plane's; the others add.

use nalgebra::{UnitQuaternion, Vector3};

use super::{Motion, Tree};
use crate::error::{Error, Result, short};
use crate::lie::{Pose, Twist};
use crate::sampling::{random_bits, seed_word, unit};

/// How far a free joint's quaternion may be from unit norm: `| |q| − 1 | ≤ 1e-6`, the error of a
/// quaternion written to f32 precision and normalised there.
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-6;

/// The half-width of the box, in metres, in which [`Tree::random`] places a free or planar
/// base (and any free joint of the file): the world's `[−1, 1]` on each axis.
pub const RANDOM_POSITION_RANGE: f64 = 1.0;

impl Tree {
    /// The configuration with every joint at zero and every free joint at the identity: `qw =
    /// 1`. Pinocchio's `neutral`, in our quaternion order.
    ///
    /// ```
    /// use screwbatch::model::{Base, Tree};
    /// let q = Tree::builtin("ur5e", Base::Free)?.neutral();
    /// assert_eq!(q[..7], [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    /// assert_eq!(q.len(), 13);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn neutral(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.nq];
        for j in self.joints.iter().filter(|j| j.mimic.is_none() && j.motion == Motion::Free) {
            q[j.q_index + 3] = 1.0;
        }
        q
    }

    /// Random configuration `index` of the stream `seed`, a pure function of the two: each
    /// revolute or prismatic joint uniform within its limits (a revolute one without limits, or
    /// with more than a turn, over one turn as [`super::super::Chain::sampling_limits`] takes
    /// it); a free or planar joint at a uniform position in the box of
    /// [`RANDOM_POSITION_RANGE`], a free one with a uniform rotation (Shoemake's quaternion), a
    /// planar one at a uniform angle in `[−π, π)`. An unlimited prismatic joint has no range to
    /// sample: an error that names it.
    ///
    /// ```
    /// use screwbatch::model::{Base, Tree};
    /// let tree = Tree::builtin("panda", Base::Free)?;
    /// let q = tree.random(7, 0)?;
    /// assert_eq!(q, tree.random(7, 0)?);
    /// let norm = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
    /// assert!((norm - 1.0).abs() < 1e-12);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn random(&self, seed: u64, index: u32) -> Result<Vec<f64>> {
        let seed = seed_word(seed);
        let mut dim = 0u32;
        let mut u = || {
            dim += 1;
            unit(random_bits(seed, index, dim - 1))
        };
        let mut q = vec![0.0; self.nq];
        let r = RANDOM_POSITION_RANGE;
        for j in self.joints.iter().filter(|j| j.mimic.is_none()) {
            let at = &mut q[j.q_index..j.q_index + j.motion.nq()];
            match j.motion {
                Motion::Revolute(_) | Motion::Prismatic(_) => {
                    let (lower, upper) = self.sampling_range(j)?;
                    at[0] = lower + (upper - lower) * u();
                }
                Motion::Free => {
                    for x in &mut at[..3] {
                        *x = r * (2.0 * u() - 1.0);
                    }
                    // Shoemake, "Uniform random rotations" (Graphics Gems III).
                    let (u1, u2, u3) = (u(), u(), u());
                    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
                    let tau = std::f64::consts::TAU;
                    let (qx, qy) = (a * (tau * u2).sin(), a * (tau * u2).cos());
                    let (qz, qw) = (b * (tau * u3).sin(), b * (tau * u3).cos());
                    at[3..].copy_from_slice(&[qw, qx, qy, qz]);
                }
                Motion::Planar => {
                    at[0] = r * (2.0 * u() - 1.0);
                    at[1] = r * (2.0 * u() - 1.0);
                    at[2] = std::f64::consts::PI * (2.0 * u() - 1.0);
                }
            }
        }
        Ok(q)
    }

    /// The range a one-coordinate joint is sampled over: its limits, one turn of a revolute
    /// joint that has none or more than a turn.
    fn sampling_range(&self, j: &super::TreeJoint) -> Result<(f64, f64)> {
        use std::f64::consts::PI;
        let turn = matches!(j.motion, Motion::Revolute(_));
        match j.limits {
            Some(l) if !turn || l.upper - l.lower <= 2.0 * PI => Ok((l.lower, l.upper)),
            Some(l) => {
                let lower = (-PI).clamp(l.lower, l.upper - 2.0 * PI);
                Ok((lower, lower + 2.0 * PI))
            }
            None if turn => Ok((-PI, PI)),
            None => Err(Error::parameter(
                "the configurations to sample",
                format!("joint '{}'", j.name),
                "a prismatic joint without limits has no range to sample",
            )),
        }
    }

    /// The configuration reached from `q` by the velocity `v` held for `dt`: `q + v dt` for a
    /// revolute or prismatic joint, `H exp(T dt)` for a free or planar one (`T` its body twist).
    ///
    /// ```
    /// use screwbatch::model::{Base, Tree};
    /// let tree = Tree::builtin("ur5e", Base::Free)?;
    /// let mut v = vec![0.0; tree.nv()];
    /// v[2] = std::f64::consts::PI; // ω_z: half a turn in one second...
    /// v[3] = 1.0; // ...while moving along the body's x at 1 m/s
    /// let q = tree.integrate(&tree.neutral(), &v, 1.0);
    /// // A half circle of diameter 2/π: the base ends at y = 2/π, turned by π.
    /// assert!((q[0].abs() + (q[1] - 2.0 / std::f64::consts::PI).abs()) < 1e-12);
    /// assert!((q[3].abs() + (q[6] - 1.0).abs()) < 1e-12); // qw = cos(π/2), qz = sin(π/2)
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn integrate(&self, q: &[f64], v: &[f64], dt: f64) -> Vec<f64> {
        let mut out = q.to_vec();
        for j in self.joints.iter().filter(|j| j.mimic.is_none()) {
            let (qi, vi) = (j.q_index, j.v_index);
            match j.motion {
                Motion::Revolute(_) | Motion::Prismatic(_) => out[qi] = q[qi] + v[vi] * dt,
                Motion::Free => {
                    let w = Vector3::new(v[vi], v[vi + 1], v[vi + 2]) * dt;
                    let step = Pose::exp(&Twist::new(w, Vector3::new(v[vi + 3], v[vi + 4], v[vi + 5]) * dt));
                    let (p0, r0) =
                        (Vector3::new(q[qi], q[qi + 1], q[qi + 2]), quaternion(&q[qi + 3..qi + 7]));
                    let p = p0 + r0 * step.p;
                    let r = r0 * UnitQuaternion::from_scaled_axis(w);
                    out[qi..qi + 3].copy_from_slice(p.as_slice());
                    out[qi + 3..qi + 7].copy_from_slice(&[r.w, r.i, r.j, r.k]);
                }
                Motion::Planar => {
                    let w = v[vi] * dt;
                    let step = Pose::exp(&Twist::new(
                        Vector3::new(0.0, 0.0, w),
                        Vector3::new(v[vi + 1], v[vi + 2], 0.0) * dt,
                    ));
                    let (s, c) = q[qi + 2].sin_cos();
                    out[qi] = q[qi] + c * step.p.x - s * step.p.y;
                    out[qi + 1] = q[qi + 1] + s * step.p.x + c * step.p.y;
                    out[qi + 2] = q[qi + 2] + w;
                }
            }
        }
        out
    }

    /// The velocity that [`Tree::integrate`] turns from `q0` into `q1` in unit time: `q1 − q0` for
    /// a revolute or prismatic joint, the shortest `log(H0⁻¹ H1)` for a free or planar one (its
    /// turn at most π). `integrate(q0, difference(q0, q1), 1)` is `q1`, up to the sign of a
    /// quaternion and whole turns of a planar angle: the same pose.
    ///
    /// ```
    /// use screwbatch::model::{Base, Tree};
    /// let tree = Tree::builtin("panda", Base::Free)?;
    /// let (q0, q1) = (tree.random(1, 0)?, tree.random(1, 1)?);
    /// let back = tree.integrate(&q0, &tree.difference(&q0, &q1), 1.0);
    /// let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9);
    /// assert!(same(&back[..3], &q1[..3]) && same(&back[7..], &q1[7..]));
    /// let dot: f64 = back[3..7].iter().zip(&q1[3..7]).map(|(a, b)| a * b).sum();
    /// assert!((dot.abs() - 1.0).abs() < 1e-9);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn difference(&self, q0: &[f64], q1: &[f64]) -> Vec<f64> {
        let mut v = vec![0.0; self.nv];
        for j in self.joints.iter().filter(|j| j.mimic.is_none()) {
            let (qi, vi) = (j.q_index, j.v_index);
            match j.motion {
                Motion::Revolute(_) | Motion::Prismatic(_) => v[vi] = q1[qi] - q0[qi],
                Motion::Free | Motion::Planar => {
                    let (h0, h1) = (j.motion.transform(&q0[qi..]), j.motion.transform(&q1[qi..]));
                    let t = (h0.inverse() * h1).log();
                    match j.motion {
                        Motion::Free => {
                            v[vi..vi + 3].copy_from_slice(t.w.as_slice());
                            v[vi + 3..vi + 6].copy_from_slice(t.v.as_slice());
                        }
                        _ => v[vi..vi + 3].copy_from_slice(&[t.w.z, t.v.x, t.v.y]),
                    }
                }
            }
        }
        v
    }

    /// Refuses a configuration row that a free joint cannot take: a quaternion whose norm is off
    /// by more than [`QUATERNION_NORM_TOLERANCE`]. The message names the joint and the norm;
    /// the caller names the row.
    ///
    /// ```
    /// use screwbatch::model::{Base, Tree};
    /// let tree = Tree::builtin("ur5e", Base::Free)?;
    /// let mut q = tree.neutral();
    /// assert!(tree.check_configuration(&q).is_ok());
    /// q[3] = 0.9;
    /// assert_eq!(
    ///     tree.check_configuration(&q).unwrap_err(),
    ///     "joint 'root_joint': its quaternion (qw qx qy qz) has norm 0.9, not 1 (within 1e-6)"
    /// );
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn check_configuration(&self, q: &[f64]) -> std::result::Result<(), String> {
        for j in self.joints.iter().filter(|j| j.mimic.is_none() && j.motion == Motion::Free) {
            let norm = q[j.q_index + 3..j.q_index + 7].iter().map(|x| x * x).sum::<f64>().sqrt();
            if !((norm - 1.0).abs() <= QUATERNION_NORM_TOLERANCE) {
                return Err(format!(
                    "joint '{}': its quaternion (qw qx qy qz) has norm {}, not 1 (within {})",
                    j.name,
                    short(norm),
                    short(QUATERNION_NORM_TOLERANCE)
                ));
            }
        }
        Ok(())
    }
}

impl Tree {
    /// Refuses rows of `q` (`nq` values each) that are not configurations of the tree: a value
    /// that is not finite, a free joint's quaternion off unit norm ([`Tree::check_configuration`])
    /// and, with `check_limits`, a joint outside its limits (a mimic joint's `θ = a q + b`
    /// too). The error names `input`, the row and the coordinate.
    ///
    /// ```
    /// use screwbatch::model::{Base, Tree};
    /// let tree = Tree::builtin("ur5e", Base::Free)?;
    /// let mut rows = [tree.neutral(), tree.neutral()].concat();
    /// assert!(tree.check_rows(&rows, "q", true).is_ok());
    /// rows[13 + 9] = f64::NAN;
    /// let e = tree.check_rows(&rows, "q", true).unwrap_err().to_string();
    /// assert_eq!(e, "q: row 1, joint 'elbow_joint': value is NaN, not finite");
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn check_rows<T: crate::layout::Real>(
        &self,
        rows: &[T],
        input: &str,
        check_limits: bool,
    ) -> Result<()> {
        let (names, _) = self.coordinates();
        // A coordinate of a joint of several is named `joint.component` ("root_joint.qw").
        let name = |k: usize| match names[k] {
            (joint, Some(component)) => format!("{joint}.{component}"),
            (joint, None) => joint.to_string(),
        };
        for (row, q) in rows.chunks_exact(self.nq.max(1)).enumerate() {
            let q: Vec<f64> = q.iter().map(|x| x.to_f64()).collect();
            if let Some(k) = q.iter().position(|x| !x.is_finite()) {
                return Err(Error::NonFinite { input: input.into(), row, joint: name(k), value: q[k] });
            }
            self.check_configuration(&q).map_err(|message| Error::Shape {
                input: input.into(),
                message: format!("row {row}, {message}"),
            })?;
            if !check_limits {
                continue;
            }
            for j in &self.joints {
                let (Some(l), false) = (j.limits, matches!(j.motion, Motion::Free | Motion::Planar)) else {
                    continue;
                };
                let value = match j.mimic {
                    Some(f) => f.multiplier * q[j.q_index] + f.offset,
                    None => q[j.q_index],
                };
                if !l.contains(value) {
                    return Err(Error::OutOfLimits {
                        input: input.into(),
                        row,
                        joint: j.name.clone(),
                        value,
                        lower: l.lower,
                        upper: l.upper,
                    });
                }
            }
        }
        Ok(())
    }
}

/// The rotation of the unit quaternion `(qw, qx, qy, qz)`.
fn quaternion(q: &[f64]) -> UnitQuaternion<f64> {
    UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]))
}

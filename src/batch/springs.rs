//! A spatial spring over a batch of relative poses, on any backend: like free bodies, an
//! operation of the backend, not of a robot.

use rayon::prelude::*;

use super::{Backend, Joints, Poses};
use crate::error::{Error, Result};
use crate::layout::{Precision, Real};
use crate::lie::Spring;

impl Backend {
    /// The energy `V(H_i^j)` (`(n,)`) and the wrench of eq. (3.15) that the spring applies to
    /// body i, in frame i, `(m, f)` order (`(n, 6)`), at each relative pose `H_i^j` of `poses`:
    /// [`Spring::energy`] and [`Spring::wrench`] on every item, in the backend's precision. A
    /// pose that is not rigid is refused by its index, and so is one whose energy or wrench
    /// overflows the precision.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::batch::{Backend, Poses};
    /// use screwbatch::{Pose, lie::Spring};
    /// let stretched = Pose::from_translation(Vector3::new(0.0, 0.0, 0.2));
    /// let (energy, wrench) = Backend::Fast.spring(&Spring::isotropic(1.0, 50.0), &Poses::from_poses(&[stretched; 3]))?;
    /// assert!((energy[2] - 1.0).abs() < 1e-6); // ½ · 50 · 0.2²
    /// assert!((wrench.row(2)[5] + 10.0).abs() < 1e-5); // f_z = −50 · 0.2
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn spring<T: Real>(&self, spring: &Spring, poses: &Poses<T>) -> Result<(Vec<T>, Joints<'static, T>)> {
        poses.check_rigid("poses")?;
        let n = poses.len();
        crate::memory::fits(7 * n as u128 * std::mem::size_of::<T>() as u128).map_err(|why| {
            Error::Shape {
                input: "poses".into(),
                message: format!("the results of its {n} poses need {why}"),
            }
        })?;
        let (mut energy, mut wrench) = (T::zeros(n), T::zeros(6 * n));
        match self {
            Backend::Reference => {
                energy.par_iter_mut().zip(wrench.par_chunks_exact_mut(6)).enumerate().for_each(
                    |(i, (v, w))| {
                        let h = poses.item(i);
                        *v = T::from_f64(spring.energy(&h));
                        for (out, x) in w.iter_mut().zip(spring.wrench(&h).to_vector().iter()) {
                            *out = T::from_f64(*x);
                        }
                    },
                );
            }
            Backend::Fast => {
                crate::fast::springs::evaluate(spring, poses.as_slice(), &mut energy, &mut wrench)
            }
            #[cfg(feature = "gpu")]
            Backend::Gpu { context, precision } => {
                let out = crate::gpu::springs::evaluate(context, *precision, spring, poses.as_slice())?;
                energy
                    .par_iter_mut()
                    .zip(wrench.par_chunks_exact_mut(6))
                    .zip(out.par_chunks_exact(7))
                    .for_each(|((v, w), row)| {
                        *v = row[0];
                        w.copy_from_slice(&row[1..]);
                    });
            }
        }
        let bad = energy
            .par_iter()
            .zip(wrench.par_chunks_exact(6))
            .position_first(|(v, w)| !v.to_f64().is_finite() || w.iter().any(|x| !x.to_f64().is_finite()));
        if let Some(i) = bad {
            // The narrower of the output's type and the precision the backend computed in.
            let narrow = match self.precision() {
                Precision::F32 => Precision::F32,
                Precision::F64 => T::PRECISION,
            };
            return Err(Error::Shape {
                input: "poses".into(),
                message: format!(
                    "pose {i}: the spring's energy or wrench there overflows {} (|p| = {:e} m)",
                    narrow.name(),
                    poses.item(i).p.norm()
                ),
            });
        }
        Ok((energy, Joints::new(wrench, 6)?))
    }
}

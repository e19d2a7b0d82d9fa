//! The flat layouts of batched results, shared by every backend: a pose is 12 scalars (`R`
//! row-major, then `p`), a twist 6 (`(ω, v)`), and a pose-and-Jacobian item a pose followed by
//! the Jacobian's columns, each a twist.
//!
//! ```
//! use screwbatch::layout::{pose_from_flat, pose_to_flat};
//! use screwbatch::Pose;
//! let h = Pose::from_xyz_rpy([0.1, 0.2, 0.3], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
//! let flat = pose_to_flat(&h);
//! assert!((flat[1] + 1.0).abs() < 1e-15 && flat[9] == 0.1); // R[0][1] = −sin(π/2), then p
//! assert_eq!(pose_from_flat(&flat), h);
//! ```

use nalgebra::DMatrix;

use crate::lie::{Pose, Twist};

/// A pose as 12 scalars: `R` row-major, then `p`.
pub fn pose_to_flat(h: &Pose) -> [f64; 12] {
    let r = &h.r;
    [
        r[(0, 0)],
        r[(0, 1)],
        r[(0, 2)],
        r[(1, 0)],
        r[(1, 1)],
        r[(1, 2)],
        r[(2, 0)],
        r[(2, 1)],
        r[(2, 2)],
        h.p.x,
        h.p.y,
        h.p.z,
    ]
}

/// The pose of 12 scalars.
pub fn pose_from_flat(x: &[f64]) -> Pose {
    Pose::new(nalgebra::Matrix3::from_row_slice(&x[..9]), nalgebra::Vector3::new(x[9], x[10], x[11]))
}

/// The twist of 6 scalars.
pub fn twist_from_flat(x: &[f64]) -> Twist {
    Twist::new(nalgebra::Vector3::new(x[0], x[1], x[2]), nalgebra::Vector3::new(x[3], x[4], x[5]))
}

/// Splits one configuration's pose-and-Jacobian item into its pose and its 6×dof matrix.
pub fn split_pose_jacobian(x: &[f64], dof: usize) -> (Pose, DMatrix<f64>) {
    (pose_from_flat(&x[..12]), DMatrix::from_column_slice(6, dof, &x[12..12 + 6 * dof]))
}

/// The scalar type a kernel computes in: f64 for the reference, f32 for the fast path, either
/// on the GPU (f64 where the adapter has `SHADER_F64`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Precision {
    F32,
    F64,
}

impl Precision {
    /// Bytes per scalar.
    pub fn size(self) -> usize {
        match self {
            Precision::F32 => 4,
            Precision::F64 => 8,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }
}

/// What copying a scalar type to and from the GPU needs of it: plain old data
/// (`bytemuck::Pod`) with the `gpu` feature, and `Copy` alone without it (the mathematics alone
/// does not depend on bytemuck).
#[cfg(feature = "gpu")]
pub trait PlainData: bytemuck::Pod {}
#[cfg(feature = "gpu")]
impl<T: bytemuck::Pod> PlainData for T {}
#[cfg(not(feature = "gpu"))]
pub trait PlainData: Copy {}
#[cfg(not(feature = "gpu"))]
impl<T: Copy> PlainData for T {}

/// Whether `bad` holds for any value of `x`: Or-ed over blocks of 64, which vectorises (no
/// early exit within a block), the blocks of 65,536 on every core. The batch checks' one scan.
///
/// ```
/// use screwbatch::layout::any_value;
/// assert!(any_value(&[1.0, f64::NAN, 3.0], |v| !v.is_finite()));
/// assert!(!any_value(&[1.0f32, 2.0], |v| v.abs() > 10.0));
/// ```
pub fn any_value<T: Real>(x: &[T], bad: impl Fn(f64) -> bool + Sync) -> bool {
    use rayon::prelude::*;
    x.par_chunks(1 << 16)
        .any(|part| part.chunks(64).any(|c| c.iter().fold(false, |out, v| out | bad(v.to_f64()))))
}

/// The scalars of a batch in memory: f64, or f32 for half the memory traffic (a resident batch
/// like the GPU's, a float32 NumPy array). The fast path computes in f32 either way.
pub trait Real: PlainData + Default + PartialEq + std::fmt::Debug + Send + Sync + 'static {
    fn to_f32(self) -> f32;
    fn from_f32(x: f32) -> Self;
    fn to_f64(self) -> f64;
    fn from_f64(x: f64) -> Self;
    /// The precision a kernel that computes in this type has.
    const PRECISION: Precision;
    /// `n` zeros, allocated zeroed (the pages are touched by whoever writes them first, such
    /// as a kernel on every core).
    fn zeros(n: usize) -> Vec<Self>;
}

impl Real for f64 {
    #[inline(always)]
    fn to_f32(self) -> f32 {
        self as f32
    }
    #[inline(always)]
    fn from_f32(x: f32) -> Self {
        f64::from(x)
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x
    }
    const PRECISION: Precision = Precision::F64;
    fn zeros(n: usize) -> Vec<Self> {
        vec![0.0; n]
    }
}

impl Real for f32 {
    #[inline(always)]
    fn to_f32(self) -> f32 {
        self
    }
    #[inline(always)]
    fn from_f32(x: f32) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    const PRECISION: Precision = Precision::F32;
    fn zeros(n: usize) -> Vec<Self> {
        vec![0.0; n]
    }
}

//! Typed batches: what goes into the batched kernels and what comes out. Each holds scalars
//! row-major in the shape it names (that of its NPY file and its NumPy array), and gives each
//! item as nalgebra in f64. Joint vectors, poses and Jacobians hold f64 or f32 ([`Real`]): a
//! float32 batch goes through the f32 kernels without being widened.

use std::borrow::Cow;

use nalgebra::{DMatrix, DVector, Matrix4};

use crate::error::{Error, Result};
use crate::layout::Real;
use crate::lie::Pose;

fn shape_error(input: &str, message: String) -> Error {
    Error::Shape { input: input.into(), message }
}

/// `n` joint vectors (configurations, velocities, accelerations, torques): shape `(n, dof)`,
/// row-major. It owns its values or borrows them ([`Joints::borrowed`]: a NumPy array or a
/// memory-mapped file is read without a copy).
///
/// ```
/// use screwbatch::batch::Joints;
/// let q = Joints::new(vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6], 3)?;
/// assert_eq!(q.shape(), [2, 3]);
/// assert_eq!(q.row(1), &[0.4, 0.5, 0.6]);
/// assert_eq!(q.item(0)[2], 0.3);
/// assert!(Joints::new(vec![0.0; 5], 3).is_err()); // not whole rows
/// # Ok::<(), screwbatch::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Joints<'a, T: Real = f64> {
    dof: usize,
    data: Cow<'a, [T]>,
}

impl<T: Real> Joints<'static, T> {
    /// Rows of `dof` values; refuses `dof = 0` and a length that is not whole rows.
    pub fn new(data: Vec<T>, dof: usize) -> Result<Self> {
        Self::check(data.len(), dof)?;
        Ok(Self { dof, data: Cow::Owned(data) })
    }
}

impl<T: Real> Joints<'static, T> {
    /// `n` rows of zeros in `T` ([`Joints::zeros`] is f64's, which a literal infers).
    pub fn zeroed(n: usize, dof: usize) -> Self {
        Self { dof: dof.max(1), data: Cow::Owned(T::zeros(n * dof.max(1))) }
    }

    /// The values to write, owned (a borrowed batch is copied first).
    pub(crate) fn as_mut_slice(&mut self) -> &mut [T] {
        self.data.to_mut()
    }
}

impl Joints<'static> {
    /// `n` rows of zeros.
    pub fn zeros(n: usize, dof: usize) -> Self {
        Self { dof: dof.max(1), data: Cow::Owned(Real::zeros(n * dof.max(1))) }
    }

    /// One row per slice; refuses rows of different lengths.
    pub fn from_rows<R: AsRef<[f64]>>(rows: &[R]) -> Result<Self> {
        let dof = rows.first().map_or(1, |r| r.as_ref().len());
        if let Some(i) = rows.iter().position(|r| r.as_ref().len() != dof) {
            return Err(shape_error(
                "joint vectors",
                format!("row {i} has {} values, row 0 has {dof}", rows[i].as_ref().len()),
            ));
        }
        Self::new(rows.iter().flat_map(|r| r.as_ref().iter().copied()).collect(), dof)
    }
}

impl<'a, T: Real> Joints<'a, T> {
    /// Rows of `dof` values borrowed from `data`, without a copy.
    pub fn borrowed(data: &'a [T], dof: usize) -> Result<Self> {
        Self::check(data.len(), dof)?;
        Ok(Self { dof, data: Cow::Borrowed(data) })
    }

    fn check(len: usize, dof: usize) -> Result<()> {
        if dof == 0 || !len.is_multiple_of(dof) {
            return Err(shape_error(
                "joint vectors",
                format!("{len} values is not a whole number of rows of {dof}"),
            ));
        }
        Ok(())
    }

    /// Items in the batch.
    pub fn len(&self) -> usize {
        self.data.len() / self.dof
    }
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// `[n, dof]`.
    pub fn shape(&self) -> [usize; 2] {
        [self.len(), self.dof]
    }
    /// Every value, row-major.
    pub fn as_slice(&self) -> &[T] {
        &self.data
    }
    pub fn into_vec(self) -> Vec<T> {
        self.data.into_owned()
    }
    /// Row `i`.
    pub fn row(&self, i: usize) -> &[T] {
        &self.data[i * self.dof..(i + 1) * self.dof]
    }
    pub fn rows(&self) -> std::slice::ChunksExact<'_, T> {
        self.data.chunks_exact(self.dof)
    }
    /// Row `i` as an f64 vector.
    pub fn item(&self, i: usize) -> DVector<f64> {
        DVector::from_iterator(self.dof, self.row(i).iter().map(|x| x.to_f64()))
    }
    /// The batch in the other scalar type `U`, converted once.
    pub fn convert<U: Real>(&self) -> Joints<'static, U> {
        Joints { dof: self.dof, data: Cow::Owned(convert(&self.data)) }
    }
}

/// Every value as `U`, on every core.
pub(crate) fn convert<T: Real, U: Real>(x: &[T]) -> Vec<U> {
    use rayon::prelude::*;
    x.par_iter().map(|&v| U::from_f64(v.to_f64())).collect()
}

/// `n` poses: shape `(n, 4, 4)`, each a row-major homogeneous matrix `[[R, p], [0, 1]]`.
///
/// ```
/// use screwbatch::batch::Poses;
/// use screwbatch::Pose;
/// let h = Pose::from_xyz_rpy([0.1, 0.2, 0.3], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
/// let poses = Poses::from_poses(&[Pose::identity(), h.clone()]);
/// assert_eq!(poses.shape(), [2, 4, 4]);
/// assert_eq!(poses.as_slice()[16 + 3], 0.1); // row 0, column 3 of item 1: p_x
/// assert!((poses.item(1).r - h.r).norm() < 1e-15);
/// # Ok::<(), screwbatch::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Poses<T: Real = f64> {
    data: Vec<T>,
}

impl Poses {
    pub fn from_poses(poses: &[Pose]) -> Self {
        Self { data: poses.iter().flat_map(|h| h.to_matrix().transpose().as_slice().to_vec()).collect() }
    }
}

impl<T: Real> Poses<T> {
    /// Row-major 4x4 matrices, 16 values each. The values are not checked here: the kernels
    /// that read poses check them (finite, a rotation, the last row `[0, 0, 0, 1]`).
    pub fn new(data: Vec<T>) -> Result<Self> {
        if !data.len().is_multiple_of(16) {
            return Err(shape_error(
                "poses",
                format!("{} values is not a whole number of 4x4 matrices", data.len()),
            ));
        }
        Ok(Self { data })
    }

    /// Poses `first, first + 1, …` from rows of `stride` scalars that each start with a pose in
    /// the flat layout (a kernel's output rows, their padding or the rest of the row skipped),
    /// on every core.
    #[cfg(feature = "gpu")]
    pub(crate) fn write_flat<S: Real>(&mut self, first: usize, rows: &[S], stride: usize) {
        use rayon::prelude::*;
        let n = rows.len() / stride;
        self.data[16 * first..16 * (first + n)]
            .par_chunks_exact_mut(16)
            .zip(rows.par_chunks_exact(stride))
            .for_each(|(h, x)| unflatten(h, &x[..12]));
    }

    /// `n` poses of zeros: an output batch for [`crate::batch::Robot::fk_into`], reused from
    /// call to call.
    ///
    /// ```
    /// let out = screwbatch::batch::Poses::<f32>::zeros(3);
    /// assert_eq!((out.shape(), out.as_slice()[15]), ([3, 4, 4], 0.0)); // written by the kernels
    /// ```
    pub fn zeros(n: usize) -> Self {
        Self { data: T::zeros(16 * n) }
    }

    pub(crate) fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.data
    }

    pub fn len(&self) -> usize {
        self.data.len() / 16
    }
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }
    /// `[n, 4, 4]`.
    pub fn shape(&self) -> [usize; 3] {
        [self.len(), 4, 4]
    }
    pub fn as_slice(&self) -> &[T] {
        &self.data
    }
    pub fn into_vec(self) -> Vec<T> {
        self.data
    }
    /// The batch in the other scalar type `U`, converted once.
    pub fn convert<U: Real>(&self) -> Poses<U> {
        Poses { data: convert(&self.data) }
    }
    /// Item `i` as an f64 4x4 matrix.
    pub fn matrix(&self, i: usize) -> Matrix4<f64> {
        Matrix4::from_row_iterator(self.data[16 * i..16 * (i + 1)].iter().map(|x| x.to_f64()))
    }
    /// Item `i` as a pose.
    pub fn item(&self, i: usize) -> Pose {
        Pose::from_matrix(&self.matrix(i))
    }
    pub fn iter(&self) -> impl Iterator<Item = Pose> + '_ {
        (0..self.len()).map(|i| self.item(i))
    }

    /// Refuses an item that is not a rigid transform (not finite, a rotation block with
    /// `|RᵀR − 1|` or `|det R − 1|` above 1e-6, or a last row other than `[0, 0, 0, 1]`),
    /// naming `input` and the item.
    pub fn check_rigid(&self, input: &str) -> Result<()> {
        self.check_rigid_from(input, 0)
    }

    /// [`Self::check_rigid`] of a block of a larger batch that starts at its item `first`: an
    /// item is named by its index in the batch.
    pub fn check_rigid_from(&self, input: &str, first: usize) -> Result<()> {
        for i in 0..self.len() {
            self.rigid(i).map_err(|message| shape_error(input, format!("pose {}: {message}", first + i)))?;
        }
        Ok(())
    }

    /// Why item `i` is not a rigid transform, where it is not: the one check of
    /// [`Self::check_rigid`], which callers that name items otherwise (a tree's targets, by row
    /// and frame) share.
    pub(crate) fn rigid(&self, i: usize) -> std::result::Result<(), String> {
        let m = self.matrix(i);
        if let Some(k) = self.data[16 * i..16 * (i + 1)].iter().position(|x| !x.to_f64().is_finite()) {
            return Err(format!("entry ({}, {}) is {}, not finite", k / 4, k % 4, m[(k / 4, k % 4)]));
        }
        let r = m.fixed_view::<3, 3>(0, 0).into_owned();
        if !crate::lie::so3::is_rotation(&r, 1e-6) {
            return Err("the rotation block is not a rotation (RᵀR ≠ 1 or det R ≠ 1)".into());
        }
        let last = [m[(3, 0)], m[(3, 1)], m[(3, 2)], m[(3, 3)]];
        if last.iter().zip([0.0, 0.0, 0.0, 1.0]).any(|(a, b)| (a - b).abs() > 1e-9) {
            return Err(format!("the last row is {last:?}, not [0, 0, 0, 1]"));
        }
        Ok(())
    }
}

/// `n` Jacobians: shape `(n, 6, dof)`, row-major, rows `(ω, v)` ([`crate::Frame`] says in which
/// frame), a column per coordinate of the chain.
///
/// ```
/// use screwbatch::batch::Jacobians;
/// let j = Jacobians::new((0..12).map(f64::from).collect(), 2)?; // one 6x2 Jacobian
/// assert_eq!(j.shape(), [1, 6, 2]);
/// assert_eq!(j.item(0)[(2, 1)], 5.0); // row 2 (ω_z), column 1
/// # Ok::<(), screwbatch::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Jacobians<T: Real = f64> {
    dof: usize,
    data: Vec<T>,
}

impl<T: Real> Jacobians<T> {
    pub fn new(data: Vec<T>, dof: usize) -> Result<Self> {
        if dof == 0 || !data.len().is_multiple_of(6 * dof) {
            return Err(shape_error(
                "Jacobians",
                format!("{} values is not a whole number of 6x{dof} matrices", data.len()),
            ));
        }
        Ok(Self { dof, data })
    }

    /// `n` Jacobians of zeros, `6 × dof` each: an output batch for
    /// [`crate::batch::Robot::jacobian_into`].
    ///
    /// ```
    /// let out = screwbatch::batch::Jacobians::<f64>::zeros(2, 7)?;
    /// assert_eq!(out.shape(), [2, 6, 7]);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn zeros(n: usize, dof: usize) -> Result<Self> {
        Self::new(T::zeros(6 * dof * n), dof)
    }

    pub(crate) fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.data
    }

    pub fn len(&self) -> usize {
        self.data.len() / (6 * self.dof)
    }
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// `[n, 6, dof]`.
    pub fn shape(&self) -> [usize; 3] {
        [self.len(), 6, self.dof]
    }
    pub fn as_slice(&self) -> &[T] {
        &self.data
    }
    pub fn into_vec(self) -> Vec<T> {
        self.data
    }
    /// The batch in the other scalar type `U`, converted once.
    pub fn convert<U: Real>(&self) -> Jacobians<U> {
        Jacobians { dof: self.dof, data: convert(&self.data) }
    }
    /// Item `i`, 6 × dof, in f64.
    pub fn item(&self, i: usize) -> DMatrix<f64> {
        let k = 6 * self.dof;
        DMatrix::from_row_iterator(6, self.dof, self.data[k * i..k * (i + 1)].iter().map(|x| x.to_f64()))
    }
}

/// Poses and Jacobians `first, first + 1, …` from the kernels' pose-and-Jacobian rows of
/// `stride` scalars (a pose in 12, `R` row-major then `p`, then the Jacobian column by column;
/// padding past them skipped), on every core, each scalar converted once, without a matrix per
/// item.
#[cfg(feature = "gpu")]
pub(crate) fn write_pose_jacobian_rows<S: Real, T: Real>(
    poses: &mut Poses<T>,
    jacobians: &mut Jacobians<T>,
    first: usize,
    rows: &[S],
    stride: usize,
) {
    use rayon::prelude::*;
    let dof = jacobians.dof;
    let n = rows.len() / stride;
    poses.data[16 * first..16 * (first + n)]
        .par_chunks_exact_mut(16)
        .zip(jacobians.data[6 * dof * first..6 * dof * (first + n)].par_chunks_exact_mut(6 * dof))
        .zip(rows.par_chunks_exact(stride))
        .for_each(|((h, j), x)| {
            unflatten(h, &x[..12]);
            // Row r, column c of the row-major 6 × dof is entry r of column c.
            for (c, column) in x[12..12 + 6 * dof].chunks_exact(6).enumerate() {
                for (r, &v) in column.iter().enumerate() {
                    j[r * dof + c] = T::from_f64(v.to_f64());
                }
            }
        });
}

/// One pose from the kernels' 12 scalars (`R` row-major, then `p`) into a row-major 4x4.
#[cfg(feature = "gpu")]
fn unflatten<S: Real, T: Real>(h: &mut [T], x: &[S]) {
    let order = [0, 1, 2, 9, 3, 4, 5, 10, 6, 7, 8, 11];
    for (o, &k) in h.iter_mut().zip(&order) {
        *o = T::from_f64(x[k].to_f64());
    }
    h[12..].copy_from_slice(&[T::default(), T::default(), T::default(), T::from_f64(1.0)]);
}

/// `n` square joint-space matrices (mass matrices): shape `(n, dof, dof)`, row-major.
///
/// ```
/// use screwbatch::batch::Matrices;
/// let m = Matrices::new(vec![2.0, 0.5, 0.5, 1.0], 2)?;
/// assert_eq!(m.shape(), [1, 2, 2]);
/// assert_eq!(m.item(0).determinant(), 1.75);
/// # Ok::<(), screwbatch::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Matrices<T: Real = f64> {
    dof: usize,
    data: Vec<T>,
}

impl<T: Real> Matrices<T> {
    pub fn new(data: Vec<T>, dof: usize) -> Result<Self> {
        if dof == 0 || !data.len().is_multiple_of(dof * dof) {
            return Err(shape_error(
                "matrices",
                format!("{} values is not a whole number of {dof}x{dof} matrices", data.len()),
            ));
        }
        Ok(Self { dof, data })
    }

    /// `n` matrices of zeros, `dof × dof` each: an output batch for
    /// [`crate::batch::Robot::crba_into`].
    ///
    /// ```
    /// let out = screwbatch::batch::Matrices::<f32>::zeros(4, 7)?;
    /// assert_eq!(out.shape(), [4, 7, 7]);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn zeros(n: usize, dof: usize) -> Result<Self> {
        Self::new(T::zeros(dof * dof * n), dof)
    }

    pub(crate) fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.data
    }

    pub fn len(&self) -> usize {
        self.data.len() / (self.dof * self.dof)
    }
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// `[n, dof, dof]`.
    pub fn shape(&self) -> [usize; 3] {
        [self.len(), self.dof, self.dof]
    }
    pub fn as_slice(&self) -> &[T] {
        &self.data
    }
    pub fn into_vec(self) -> Vec<T> {
        self.data
    }
    /// The batch in the other scalar type `U`, converted once.
    pub fn convert<U: Real>(&self) -> Matrices<U> {
        Matrices { dof: self.dof, data: convert(&self.data) }
    }
    /// Item `i`, dof × dof, in f64.
    pub fn item(&self, i: usize) -> DMatrix<f64> {
        let k = self.dof * self.dof;
        DMatrix::from_row_iterator(
            self.dof,
            self.dof,
            self.data[k * i..k * (i + 1)].iter().map(|x| x.to_f64()),
        )
    }
}

/// The outcome of a batch of inverse-kinematics solves: per target, the best solution (in the
/// targets' scalar type) and how well it meets the target.
#[derive(Clone, Debug, PartialEq)]
pub struct IkSolutions<T: Real = f64> {
    /// The best configuration per target, `(n, dof)`.
    pub q: Joints<'static, T>,
    pub converged: Vec<bool>,
    pub iterations: Vec<usize>,
    /// `|p_t − p|`, metres.
    pub position_error: Vec<f64>,
    /// `|log(R_t Rᵀ)|`, radians.
    pub orientation_error: Vec<f64>,
}

impl<T: Real> IkSolutions<T> {
    /// The solutions gathered once into the batch (and rounded there to `T`).
    pub(crate) fn from_solutions(solutions: &[crate::kinematics::ik::IkSolution], dof: usize) -> Self {
        let q = solutions.iter().flat_map(|s| s.q.iter().map(|&x| T::from_f64(x))).collect();
        Self {
            q: Joints { dof, data: Cow::Owned(q) },
            converged: solutions.iter().map(|s| s.converged).collect(),
            iterations: solutions.iter().map(|s| s.iterations).collect(),
            position_error: solutions.iter().map(|s| s.position_error).collect(),
            orientation_error: solutions.iter().map(|s| s.orientation_error).collect(),
        }
    }

    pub fn len(&self) -> usize {
        self.converged.len()
    }
    pub fn is_empty(&self) -> bool {
        self.converged.is_empty()
    }
}

/// The poses of `frames` link frames of each of `n` configurations: shape `(n, frames, 4, 4)`,
/// row-major, each a homogeneous matrix `[[R, p], [0, 1]]` in the world.
///
/// ```
/// use screwbatch::batch::FramePoses;
/// let poses = FramePoses::<f64>::zeros(2, 3);
/// assert_eq!(poses.shape(), [2, 3, 4, 4]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct FramePoses<T: Real = f64> {
    frames: usize,
    data: Vec<T>,
}

impl<T: Real> FramePoses<T> {
    /// `n × frames` poses of zeros, for the kernels to write.
    pub fn zeros(n: usize, frames: usize) -> Self {
        Self { frames, data: T::zeros(16 * frames * n) }
    }
    pub(crate) fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.data
    }
    pub fn len(&self) -> usize {
        self.data.len() / (16 * self.frames).max(1)
    }
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }
    pub fn frames(&self) -> usize {
        self.frames
    }
    /// `[n, frames, 4, 4]`.
    pub fn shape(&self) -> [usize; 4] {
        [self.len(), self.frames, 4, 4]
    }
    pub fn as_slice(&self) -> &[T] {
        &self.data
    }
    pub fn into_vec(self) -> Vec<T> {
        self.data
    }
    /// Frame `f` of item `i` as a pose.
    pub fn item(&self, i: usize, f: usize) -> Pose {
        let at = 16 * (i * self.frames + f);
        Pose::from_matrix(&Matrix4::from_row_iterator(self.data[at..at + 16].iter().map(|x| x.to_f64())))
    }
}

/// The Jacobians of `frames` link frames of each of `n` configurations: shape `(n, frames, 6,
/// nv)`, row-major, rows `(ω, v)` ([`crate::Frame`] says in which frame), a column per
/// velocity of the tree; a joint that does not move a frame has a zero column.
///
/// ```
/// use screwbatch::batch::FrameJacobians;
/// let j = FrameJacobians::<f32>::zeros(2, 3, 18);
/// assert_eq!(j.shape(), [2, 3, 6, 18]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct FrameJacobians<T: Real = f64> {
    frames: usize,
    nv: usize,
    data: Vec<T>,
}

impl<T: Real> FrameJacobians<T> {
    /// `n × frames` Jacobians of zeros, `6 × nv` each.
    pub fn zeros(n: usize, frames: usize, nv: usize) -> Self {
        Self { frames, nv, data: T::zeros(6 * nv * frames * n) }
    }
    pub(crate) fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.data
    }
    pub fn len(&self) -> usize {
        self.data.len() / (6 * self.nv * self.frames).max(1)
    }
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }
    /// `[n, frames, 6, nv]`.
    pub fn shape(&self) -> [usize; 4] {
        [self.len(), self.frames, 6, self.nv]
    }
    pub fn as_slice(&self) -> &[T] {
        &self.data
    }
    pub fn into_vec(self) -> Vec<T> {
        self.data
    }
    /// Frame `f` of item `i`, `6 × nv`, in f64.
    pub fn item(&self, i: usize, f: usize) -> DMatrix<f64> {
        let k = 6 * self.nv;
        let at = k * (i * self.frames + f);
        DMatrix::from_row_iterator(6, self.nv, self.data[at..at + k].iter().map(|x| x.to_f64()))
    }
}

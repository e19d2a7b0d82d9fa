//! One batched API over the three backends: a [`Robot`] is a chain on a [`Backend`], and each
//! operation (forward kinematics, Jacobians, RNEA, CRBA, ABA, inverse kinematics) is one method
//! that takes and gives typed batches ([`Joints`], [`Poses`], [`Jacobians`], [`Matrices`]),
//! whichever backend runs it.
//!
//! - [`Backend::Reference`]: the f64 nalgebra reference ([`crate::kinematics`],
//!   [`crate::dynamics`]) on every core;
//! - [`Backend::Fast`]: the f32 SIMD path ([`crate::fast`]) on every core;
//! - [`Backend::Gpu`]: the WGSL kernels ([`crate::gpu`]), in f32 or f64.
//!
//! [`Robot`] checks the inputs once (shapes, and finite values, naming the input, the row and
//! the joint), then calls the backend's [`Kernels`]. Gravity is an argument of every dynamics
//! call, on every backend.
//!
//! ```
//! use screwbatch::batch::{Backend, Joints, Robot};
//! use screwbatch::{Chain, Frame};
//! let chain = Chain::builtin("panda")?;
//! let robot = Robot::new(&chain, &Backend::Reference)?;
//! let q = Joints::zeros(3, chain.dof());
//! let poses = robot.fk(&q)?;
//! assert_eq!(poses.shape(), [3, 4, 4]);
//! // The Panda's hand at the zero configuration: x = 0.0825 − 0.0825 + 0.088 m, and
//! // z = 0.333 + 0.316 + 0.384 − 0.107 m (the flange points down).
//! let p = poses.item(0).p;
//! assert!((p.x - 0.088).abs() < 1e-12 && (p.z - 0.926).abs() < 1e-12);
//! let (_, j) = robot.jacobian(&q, Frame::Space)?;
//! assert_eq!(j.shape(), [3, 6, 7]);
//! let tau = robot.rnea(&q, &Joints::zeros(3, 7), &Joints::zeros(3, 7), &[0.0, 0.0, -9.81].into())?;
//! assert_eq!(tau.shape(), [3, 7]);
//! # Ok::<(), screwbatch::Error>(())
//! ```

mod reference;
mod simd;
mod types;
#[cfg(feature = "gpu")]
mod wgpu;

use nalgebra::Vector3;

use crate::dynamics::{Algorithm, Batch};
use crate::error::{Error, Result};
use crate::kinematics::Frame;
use crate::kinematics::ik::{IkOptions, IkSolution};
use crate::layout::{Precision, Real};
use crate::model::Chain;
pub use reference::Reference;
pub use simd::Fast;
pub use types::{IkSolutions, Jacobians, Joints, Matrices, Poses};
#[cfg(feature = "gpu")]
pub use wgpu::Gpu;

/// A shared GPU context, as [`Backend::Gpu`] holds it.
#[cfg(feature = "gpu")]
pub type GpuHandle = std::sync::Arc<crate::gpu::GpuContext>;
/// Without the `gpu` feature there is no GPU context.
#[cfg(not(feature = "gpu"))]
pub type GpuHandle = std::convert::Infallible;

/// Where a batch runs.
#[derive(Clone)]
pub enum Backend {
    /// The f64 nalgebra reference, on every core.
    Reference,
    /// The fast CPU path: f32, SIMD across configurations, on every core.
    Fast,
    /// The WGSL kernels on a GPU, in `precision` (f64 needs an adapter with `SHADER_F64`).
    #[cfg(feature = "gpu")]
    Gpu { context: GpuHandle, precision: Precision },
}

/// A backend as a user names it: the command line's `--backend`, Python's `backend=`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BackendName {
    /// "cpu-ref": the f64 reference.
    Reference,
    /// "cpu": the CPU, in the precision asked for.
    Cpu,
    /// "gpu".
    Gpu,
}

impl BackendName {
    pub const ALL: [BackendName; 3] = [BackendName::Reference, BackendName::Cpu, BackendName::Gpu];

    /// As the command line and Python spell it.
    ///
    /// ```
    /// use screwbatch::batch::BackendName;
    /// assert_eq!(BackendName::ALL.map(BackendName::name), ["cpu-ref", "cpu", "gpu"]);
    /// assert_eq!("cpu-ref".parse::<BackendName>()?, BackendName::Reference);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            BackendName::Reference => "cpu-ref",
            BackendName::Cpu => "cpu",
            BackendName::Gpu => "gpu",
        }
    }
}

impl crate::error::Named for BackendName {
    const KIND: &'static str = "backends";
    const ARGUMENT: &'static str = "backend";
    fn all() -> &'static [Self] {
        &Self::ALL
    }
    fn name(self) -> &'static str {
        BackendName::name(self)
    }
}
crate::error::named_text!(BackendName);

impl Backend {
    /// The one policy of which backend a name means, for the command line and Python alike.
    /// `precision` is what was asked for, else the input's (`input`). On the CPU, f64 is the
    /// reference on every core, never the f32 fast path. On the GPU (`context` opens it), an f64
    /// taken from the input runs in f32 where the adapter lacks `SHADER_F64`, and the note (the
    /// second value) says so; an f64 asked for there is the kernels' error, when they are built.
    ///
    /// ```
    /// use screwbatch::batch::{Backend, BackendName};
    /// use screwbatch::layout::Precision;
    /// let no_gpu = || unreachable!("the CPU needs no adapter");
    /// let (b, _) = Backend::choose(BackendName::Cpu, None, Precision::F64, no_gpu)?;
    /// assert!(matches!(b, Backend::Reference));
    /// let (b, _) = Backend::choose(BackendName::Cpu, None, Precision::F32, no_gpu)?;
    /// assert!(matches!(b, Backend::Fast));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn choose<C>(
        name: BackendName,
        precision: Option<Precision>,
        input: Precision,
        context: C,
    ) -> Result<(Backend, Option<String>)>
    where
        C: FnOnce() -> Result<GpuHandle>,
    {
        let asked = precision.unwrap_or(input);
        Ok(match name {
            BackendName::Reference => (Backend::Reference, None),
            BackendName::Cpu if asked == Precision::F64 => (Backend::Reference, None),
            BackendName::Cpu => (Backend::Fast, None),
            #[cfg(feature = "gpu")]
            BackendName::Gpu => {
                let context = context()?;
                if asked == Precision::F64 && precision.is_none() && !context.supports_f64() {
                    let note = format!(
                        "the input is float64, but the adapter '{}' lacks SHADER_F64: computing in f32",
                        context.adapter().name
                    );
                    (Backend::Gpu { context, precision: Precision::F32 }, Some(note))
                } else {
                    (Backend::Gpu { context, precision: asked }, None)
                }
            }
            #[cfg(not(feature = "gpu"))]
            BackendName::Gpu => {
                let _ = context;
                return Err(Error::NotBuilt { backend: "GPU", feature: "gpu" });
            }
        })
    }

    /// [`Backend::choose`] where a name may be missing: without one, the GPU where `context`
    /// opens one, else the CPU, with a note that says why. The one fallback policy: the command
    /// line's, and the studies' (their `runner` calls it, for the command line and the Python
    /// package alike).
    ///
    /// ```
    /// use screwbatch::batch::Backend;
    /// use screwbatch::layout::Precision;
    /// let no_gpu = || Err(screwbatch::Error::NoAdapter { detail: " here".into() });
    /// let (b, note) = Backend::choose_or_fall_back(None, None, Precision::F32, no_gpu)?;
    /// assert!(matches!(b, Backend::Fast));
    /// # #[cfg(feature = "gpu")]
    /// assert!(note.is_some_and(|n| n.contains("no GPU adapter found here") && n.ends_with("running on the CPU")));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn choose_or_fall_back<C>(
        name: Option<BackendName>,
        precision: Option<Precision>,
        input: Precision,
        context: C,
    ) -> Result<(Backend, Option<String>)>
    where
        C: FnOnce() -> Result<GpuHandle>,
    {
        let cpu =
            || Self::choose(BackendName::Cpu, precision, input, || unreachable!("the CPU needs no adapter"));
        match name {
            Some(name) => Self::choose(name, precision, input, context),
            #[cfg(feature = "gpu")]
            None => match context() {
                Ok(ctx) => Self::choose(BackendName::Gpu, precision, input, || Ok(ctx)),
                Err(e) => Ok((cpu()?.0, Some(format!("{e}; running on the CPU")))),
            },
            #[cfg(not(feature = "gpu"))]
            None => {
                let _ = context;
                cpu()
            }
        }
    }

    /// The backend's kernels for `chain`: the constants derived and, on the GPU, uploaded once.
    /// A chain whose kinematic constants the backend's precision cannot hold is refused by name
    /// ([`Chain::check_precision`]).
    pub fn kernels(&self, chain: &Chain) -> Result<Box<dyn Kernels>> {
        Ok(match self {
            Backend::Reference => Box::new(Reference::new(chain)),
            Backend::Fast => Box::new(Fast::new(chain)?),
            #[cfg(feature = "gpu")]
            Backend::Gpu { context, precision } => Box::new(Gpu::new(context.clone(), chain, *precision)?),
        })
    }

    /// The backend as the command line names it: "cpu-ref", "cpu" or "gpu".
    pub fn name(&self) -> &'static str {
        match self {
            Backend::Reference => "cpu-ref",
            Backend::Fast => "cpu",
            #[cfg(feature = "gpu")]
            Backend::Gpu { .. } => "gpu",
        }
    }

    /// What runs, for people: "cpu-ref (f64 reference, 2 threads)", "cpu (f32 avx2, 16
    /// threads)", "gpu (f32, NVIDIA H100 80GB HBM3)".
    pub fn describe(&self) -> String {
        match self {
            Backend::Reference => {
                let n = rayon::current_num_threads();
                format!("cpu-ref (f64 reference, {n} thread{})", if n == 1 { "" } else { "s" })
            }
            Backend::Fast => crate::fast::describe(),
            #[cfg(feature = "gpu")]
            Backend::Gpu { context, precision } => {
                format!("gpu ({}, {})", precision.name(), context.adapter().name)
            }
        }
    }

    /// Free rigid bodies under the Euler equations (1.40): `steps` of each body from its state,
    /// with a constant body wrench per body (or none) and `gravity` in the inertial frame. Returns
    /// each body's final state and, per body, a state every `steps.record_every` steps. Not tied
    /// to a chain, so a method of the backend itself.
    pub fn simulate(
        &self,
        bodies: &[crate::lie::SpatialInertia],
        states: &[crate::dynamics::rigid::BodyState],
        body_wrenches: &[crate::lie::Wrench],
        gravity: &Vector3<f64>,
        steps: &crate::dynamics::rigid::Steps,
    ) -> Result<(Vec<crate::dynamics::rigid::BodyState>, Vec<Vec<crate::dynamics::rigid::BodyState>>)> {
        crate::dynamics::rigid::check_precision(
            self.precision(),
            bodies,
            states,
            body_wrenches,
            gravity,
            steps,
        )?;
        crate::dynamics::rigid::check_memory(bodies.len(), steps)?;
        match self {
            Backend::Reference => {
                crate::dynamics::rigid::simulate_batch(bodies, states, body_wrenches, gravity, steps)
            }
            Backend::Fast => crate::fast::bodies::simulate(bodies, states, body_wrenches, gravity, steps),
            #[cfg(feature = "gpu")]
            Backend::Gpu { context, precision } => crate::gpu::bodies::simulate(
                context,
                *precision,
                bodies,
                states,
                body_wrenches,
                gravity,
                steps,
            ),
        }
    }

    /// The scalar type the backend computes in.
    pub fn precision(&self) -> Precision {
        match self {
            Backend::Reference => Precision::F64,
            Backend::Fast => Precision::F32,
            #[cfg(feature = "gpu")]
            Backend::Gpu { precision, .. } => *precision,
        }
    }
}

/// The batched operations, implemented by [`Reference`], [`Fast`] and [`Gpu`]. Their inputs
/// have been checked by [`Robot`]: `dof` values per row (the chain's coordinates), as many rows
/// in each input, every value finite.
pub trait Kernels: Send + Sync {
    /// Which backend, in which precision, on what: "cpu-ref (f64, 2 threads)".
    fn describe(&self) -> String;
    fn precision(&self) -> Precision;
    /// Tip poses by the product of exponentials (2.3).
    fn fk(&self, q: &Joints) -> Result<Poses>;
    /// Tip poses and Jacobians in `frame`.
    fn jacobian(&self, q: &Joints, frame: Frame) -> Result<(Poses, Jacobians)>;
    /// [`Kernels::fk`] of an f32 batch; by default widened to f64 and the results narrowed
    /// (a backend that computes in f64 gives f64 results rounded once). The fast path and the
    /// GPU override it to read and write f32.
    fn fk_f32(&self, q: &Joints<f32>) -> Result<Poses<f32>> {
        Ok(self.fk(&q.convert())?.convert())
    }
    /// [`Kernels::jacobian`] of an f32 batch, as [`Kernels::fk_f32`].
    fn jacobian_f32(&self, q: &Joints<f32>, frame: Frame) -> Result<(Poses<f32>, Jacobians<f32>)> {
        let (poses, jacobians) = self.jacobian(&q.convert(), frame)?;
        Ok((poses.convert(), jacobians.convert()))
    }
    /// [`Kernels::fk`] into `out`, a batch of as many poses that the caller reuses; by default
    /// computed by [`Kernels::fk`] and copied in. The fast path and the GPU override it to
    /// write `out` directly (the GPU from its read-back mapping).
    fn fk_into(&self, q: &Joints, out: &mut Poses) -> Result<()> {
        out.as_mut_slice().copy_from_slice(self.fk(q)?.as_slice());
        Ok(())
    }
    /// [`Kernels::fk_into`] of an f32 batch.
    fn fk_f32_into(&self, q: &Joints<f32>, out: &mut Poses<f32>) -> Result<()> {
        out.as_mut_slice().copy_from_slice(self.fk_f32(q)?.as_slice());
        Ok(())
    }
    /// [`Kernels::jacobian`] into the caller's batches, as [`Kernels::fk_into`].
    fn jacobian_into(
        &self,
        q: &Joints,
        frame: Frame,
        poses: &mut Poses,
        jacobians: &mut Jacobians,
    ) -> Result<()> {
        let (p, j) = self.jacobian(q, frame)?;
        poses.as_mut_slice().copy_from_slice(p.as_slice());
        jacobians.as_mut_slice().copy_from_slice(j.as_slice());
        Ok(())
    }
    /// [`Kernels::jacobian_into`] of an f32 batch.
    fn jacobian_f32_into(
        &self,
        q: &Joints<f32>,
        frame: Frame,
        poses: &mut Poses<f32>,
        jacobians: &mut Jacobians<f32>,
    ) -> Result<()> {
        let (p, j) = self.jacobian_f32(q, frame)?;
        poses.as_mut_slice().copy_from_slice(p.as_slice());
        jacobians.as_mut_slice().copy_from_slice(j.as_slice());
        Ok(())
    }
    /// A chain algorithm (RNEA, CRBA, ABA) on flat rows ([`crate::dynamics::run_cpu`]'s
    /// layout): the backend's one entry for the dynamics.
    fn dynamics(&self, algo: Algorithm, batch: &Batch, gravity: &Vector3<f64>) -> Result<Vec<f64>>;
    /// [`Kernels::dynamics`] of an f32 batch; by default widened to f64 and the results narrowed
    /// ([`widened_dynamics`]). The fast path and the GPU override it to read and write f32 on a
    /// plain chain.
    fn dynamics_f32(&self, algo: Algorithm, batch: &Batch<f32>, gravity: &Vector3<f64>) -> Result<Vec<f32>> {
        widened_dynamics(self, algo, batch, gravity)
    }
    /// [`Kernels::dynamics`] into `out`, the caller's buffer of as many values; by default
    /// computed and copied in. The fast path writes a plain chain's directly.
    fn dynamics_into(
        &self,
        algo: Algorithm,
        batch: &Batch,
        gravity: &Vector3<f64>,
        out: &mut [f64],
    ) -> Result<()> {
        out.copy_from_slice(&self.dynamics(algo, batch, gravity)?);
        Ok(())
    }
    /// [`Kernels::dynamics_into`] of an f32 batch.
    fn dynamics_f32_into(
        &self,
        algo: Algorithm,
        batch: &Batch<f32>,
        gravity: &Vector3<f64>,
        out: &mut [f32],
    ) -> Result<()> {
        out.copy_from_slice(&self.dynamics_f32(algo, batch, gravity)?);
        Ok(())
    }
    /// Per target, the first of `seeds` seeded damped-least-squares solves that converges, or
    /// else the best ([`crate::kinematics::ik::first_converged`]); the seeds are
    /// [`crate::kinematics::ik::seeds`]`(chain, seed, first + target, seeds)` on every backend,
    /// `first` the batch index of `targets[0]` where they are a block of a larger batch.
    fn ik(
        &self,
        targets: &[crate::lie::Pose],
        first: usize,
        seeds: usize,
        seed: u64,
        options: &IkOptions,
    ) -> Result<Vec<IkSolution>>;
    /// Every one of `seeds` seeded solves of each target, target by target (`targets.len() ×
    /// seeds`), none stopped early (a self-motion study wants them all); the seeds as in
    /// [`Kernels::ik`].
    fn ik_every_seed(
        &self,
        targets: &[crate::lie::Pose],
        seeds: usize,
        seed: u64,
        options: &IkOptions,
    ) -> Result<Vec<IkSolution>>;
}

/// [`Kernels::dynamics`] of an f32 batch through its f64 entry: the inputs widened once, the
/// results narrowed once.
pub fn widened_dynamics<K: Kernels + ?Sized>(
    kernels: &K,
    algo: Algorithm,
    batch: &Batch<f32>,
    gravity: &Vector3<f64>,
) -> Result<Vec<f32>> {
    let [q, qd, x] = batch.widened();
    let out = kernels.dynamics(algo, &Batch { q: &q, qd: &qd, x: &x }, gravity)?;
    Ok(out.into_iter().map(|v| v as f32).collect())
}

/// The largest joint value the f32 kernels take: their sine and cosine reduce `x = k π/2 + r`
/// exactly up to here (measured: the Panda's poses at 1e5 rad agree with the f64 reference at
/// the same f32 value to 7e-7; at 1e6 they are off by 0.05). Beyond it they would return
/// nonsense, or NaN, so it is an error.
pub const F32_RANGE: f64 = 1e5;

/// The scalars a batch of configurations may hold for [`Robot`]'s kinematics and dynamics: f64,
/// or f32 for half the memory traffic (read and written as f32 by the f32 kernels, without a
/// widened copy).
pub trait Scalar: Real {
    #[doc(hidden)]
    fn fk(kernels: &dyn Kernels, q: &Joints<Self>) -> Result<Poses<Self>>;
    #[doc(hidden)]
    fn fk_into(kernels: &dyn Kernels, q: &Joints<Self>, out: &mut Poses<Self>) -> Result<()>;
    #[doc(hidden)]
    fn jacobian_into(
        kernels: &dyn Kernels,
        q: &Joints<Self>,
        frame: Frame,
        poses: &mut Poses<Self>,
        jacobians: &mut Jacobians<Self>,
    ) -> Result<()>;
    #[doc(hidden)]
    fn dynamics(
        kernels: &dyn Kernels,
        algo: Algorithm,
        batch: &Batch<Self>,
        gravity: &Vector3<f64>,
    ) -> Result<Vec<Self>>;
    #[doc(hidden)]
    fn dynamics_into(
        kernels: &dyn Kernels,
        algo: Algorithm,
        batch: &Batch<Self>,
        gravity: &Vector3<f64>,
        out: &mut [Self],
    ) -> Result<()>;
    #[doc(hidden)]
    fn jacobian(
        kernels: &dyn Kernels,
        q: &Joints<Self>,
        frame: Frame,
    ) -> Result<(Poses<Self>, Jacobians<Self>)>;
}

impl Scalar for f64 {
    fn fk(kernels: &dyn Kernels, q: &Joints) -> Result<Poses> {
        kernels.fk(q)
    }
    fn fk_into(kernels: &dyn Kernels, q: &Joints, out: &mut Poses) -> Result<()> {
        kernels.fk_into(q, out)
    }
    fn jacobian_into(
        kernels: &dyn Kernels,
        q: &Joints,
        frame: Frame,
        poses: &mut Poses,
        jacobians: &mut Jacobians,
    ) -> Result<()> {
        kernels.jacobian_into(q, frame, poses, jacobians)
    }
    fn dynamics(
        kernels: &dyn Kernels,
        algo: Algorithm,
        batch: &Batch,
        gravity: &Vector3<f64>,
    ) -> Result<Vec<f64>> {
        kernels.dynamics(algo, batch, gravity)
    }
    fn dynamics_into(
        kernels: &dyn Kernels,
        algo: Algorithm,
        batch: &Batch,
        gravity: &Vector3<f64>,
        out: &mut [f64],
    ) -> Result<()> {
        kernels.dynamics_into(algo, batch, gravity, out)
    }
    fn jacobian(kernels: &dyn Kernels, q: &Joints, frame: Frame) -> Result<(Poses, Jacobians)> {
        kernels.jacobian(q, frame)
    }
}

impl Scalar for f32 {
    fn fk(kernels: &dyn Kernels, q: &Joints<f32>) -> Result<Poses<f32>> {
        kernels.fk_f32(q)
    }
    fn fk_into(kernels: &dyn Kernels, q: &Joints<f32>, out: &mut Poses<f32>) -> Result<()> {
        kernels.fk_f32_into(q, out)
    }
    fn jacobian_into(
        kernels: &dyn Kernels,
        q: &Joints<f32>,
        frame: Frame,
        poses: &mut Poses<f32>,
        jacobians: &mut Jacobians<f32>,
    ) -> Result<()> {
        kernels.jacobian_f32_into(q, frame, poses, jacobians)
    }
    fn dynamics(
        kernels: &dyn Kernels,
        algo: Algorithm,
        batch: &Batch<f32>,
        gravity: &Vector3<f64>,
    ) -> Result<Vec<f32>> {
        kernels.dynamics_f32(algo, batch, gravity)
    }
    fn dynamics_into(
        kernels: &dyn Kernels,
        algo: Algorithm,
        batch: &Batch<f32>,
        gravity: &Vector3<f64>,
        out: &mut [f32],
    ) -> Result<()> {
        kernels.dynamics_f32_into(algo, batch, gravity, out)
    }
    fn jacobian(
        kernels: &dyn Kernels,
        q: &Joints<f32>,
        frame: Frame,
    ) -> Result<(Poses<f32>, Jacobians<f32>)> {
        kernels.jacobian_f32(q, frame)
    }
}

/// An output batch of `got` items where the input has `want` rows: an error that names it.
fn check_output(name: &str, got: usize, want: usize) -> Result<()> {
    if got == want {
        return Ok(());
    }
    Err(Error::Shape { input: name.into(), message: format!("{got} items for {want} configurations") })
}

/// An output batch of `(rows, width)` where the input `q` has `(n, dof)`: an error that names it.
fn check_rows<T: Real>(name: &str, (rows, width): (usize, usize), q: &Joints<T>) -> Result<()> {
    check_output(name, rows, q.len())?;
    if width != q.dof() {
        let message = format!("sized for {width} coordinates, where q has {}", q.dof());
        return Err(Error::Shape { input: name.into(), message });
    }
    Ok(())
}

/// How an inverse-kinematics batch is solved.
#[derive(Clone, Copy, Debug)]
pub struct IkRequest {
    /// Seeded solves per target (at least 1).
    pub seeds: usize,
    /// The seeds' stream: the same `seed` gives the same seeds on every backend.
    pub seed: u64,
    /// Tolerances, iterations and damping; by default what the backend's precision can reach
    /// ([`IkOptions::f64`], [`IkOptions::f32`]).
    pub options: Option<IkOptions>,
    /// Polish an f32 backend's solutions in f64 on the CPU, to the reference's tolerances.
    pub polish: bool,
}

impl Default for IkRequest {
    fn default() -> Self {
        Self { seeds: 32, seed: 0, options: None, polish: false }
    }
}

/// The targets of [`Robot::ik_with_progress`]'s first block; each next block is sized by the
/// time the last one took, to about [`BLOCK_TIME`] (at most eight times the last, in whole
/// multiples of this).
pub const IK_FIRST_BLOCK: usize = 64;

/// The wall time a block of a long batch call is sized for: the caller hears of progress (and
/// may stop the call) between blocks.
pub const BLOCK_TIME: std::time::Duration = std::time::Duration::from_millis(100);

/// The next block's size after one of `rows` that took `elapsed` (the last `size`).
fn paced(size: usize, rows: usize, elapsed: std::time::Duration) -> usize {
    let wanted = rows as f64 * BLOCK_TIME.as_secs_f64() / elapsed.as_secs_f64().max(1e-6);
    let wanted = wanted.min(8.0 * size as f64) as usize;
    (wanted / IK_FIRST_BLOCK * IK_FIRST_BLOCK).max(IK_FIRST_BLOCK)
}

/// A chain on a backend: the batched kernels, with their inputs checked.
pub struct Robot {
    chain: Chain,
    kernels: Box<dyn Kernels>,
}

impl Robot {
    pub fn new(chain: &Chain, backend: &Backend) -> Result<Self> {
        Ok(Self { chain: chain.clone(), kernels: backend.kernels(chain)? })
    }

    pub fn chain(&self) -> &Chain {
        &self.chain
    }
    /// The backend, precision and device: "gpu (f32, NVIDIA H100 80GB HBM3)".
    pub fn describe(&self) -> String {
        self.kernels.describe()
    }
    pub fn precision(&self) -> Precision {
        self.kernels.precision()
    }

    /// Tip poses, `(n, 4, 4)`, of `n` configurations `(n, dof)`.
    #[doc(alias = "FKinSpace")]
    pub fn fk<T: Scalar>(&self, q: &Joints<T>) -> Result<Poses<T>> {
        self.check(q)?;
        T::fk(&*self.kernels, q)
    }

    /// [`Self::fk`] into `out`, a caller's batch of as many poses, reused from call to call.
    /// On the fast path the kernel writes `out` directly, and on the GPU the read-back does: a
    /// loop then allocates nothing, and pays none of the page faults that a fresh output's first
    /// writes take (at 1e6 Panda poses those cost the fast path more than half of
    /// [`Self::fk`]'s time, BENCHMARKS.md).
    ///
    /// ```
    /// use screwbatch::batch::{Backend, Joints, Poses, Robot};
    /// let robot = Robot::new(&screwbatch::Chain::builtin("panda")?, &Backend::Fast)?;
    /// let q = Joints::new(vec![0.0f32; 2 * 7], 7)?;
    /// let mut out = Poses::zeros(2);
    /// robot.fk_into(&q, &mut out)?; // and again, into the same memory
    /// assert_eq!(out, robot.fk(&q)?);
    /// assert!(robot.fk_into(&q, &mut Poses::zeros(3)).is_err()); // 3 poses for 2 configurations
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn fk_into<T: Scalar>(&self, q: &Joints<T>, out: &mut Poses<T>) -> Result<()> {
        self.check(q)?;
        check_output("out", out.len(), q.len())?;
        T::fk_into(&*self.kernels, q, out)
    }

    /// [`Self::jacobian`] into the caller's batches, as [`Self::fk_into`].
    ///
    /// ```
    /// use screwbatch::batch::{Backend, Jacobians, Joints, Poses, Robot};
    /// use screwbatch::kinematics::Frame;
    /// let robot = Robot::new(&screwbatch::Chain::builtin("ur5e")?, &Backend::Fast)?;
    /// let q = Joints::new(vec![0.3; 6], 6)?;
    /// let (mut poses, mut jacobians) = (Poses::zeros(1), Jacobians::zeros(1, 6)?);
    /// robot.jacobian_into(&q, Frame::Space, &mut poses, &mut jacobians)?;
    /// assert_eq!((poses, jacobians), robot.jacobian(&q, Frame::Space)?);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn jacobian_into<T: Scalar>(
        &self,
        q: &Joints<T>,
        frame: Frame,
        poses: &mut Poses<T>,
        jacobians: &mut Jacobians<T>,
    ) -> Result<()> {
        self.check(q)?;
        check_output("poses", poses.len(), q.len())?;
        check_rows("jacobians", (jacobians.len(), jacobians.dof()), q)?;
        T::jacobian_into(&*self.kernels, q, frame, poses, jacobians)
    }

    /// Tip poses `(n, 4, 4)` and Jacobians `(n, 6, dof)` in `frame`.
    #[doc(alias = "JacobianSpace")]
    #[doc(alias = "JacobianBody")]
    pub fn jacobian<T: Scalar>(&self, q: &Joints<T>, frame: Frame) -> Result<(Poses<T>, Jacobians<T>)> {
        self.check(q)?;
        T::jacobian(&*self.kernels, q, frame)
    }

    /// Joint torques `(n, dof)` (forces at prismatic joints) from `(q, q̇, q̈)`, the inverse
    /// dynamics `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)`; `gravity` in the base frame, m/s².
    #[doc(alias = "InverseDynamics")]
    pub fn rnea<T: Scalar>(
        &self,
        q: &Joints<T>,
        qd: &Joints<T>,
        qdd: &Joints<T>,
        gravity: &Vector3<f64>,
    ) -> Result<Joints<'static, T>> {
        self.check_state(q, &[(qd, "qd"), (qdd, "qdd")], gravity)?;
        let batch = Batch { q: q.as_slice(), qd: qd.as_slice(), x: qdd.as_slice() };
        Joints::new(T::dynamics(&*self.kernels, Algorithm::Rnea, &batch, gravity)?, q.dof())
    }

    /// Mass matrices `M(q)`, `(n, dof, dof)`.
    #[doc(alias = "MassMatrix")]
    pub fn crba<T: Scalar>(&self, q: &Joints<T>) -> Result<Matrices<T>> {
        self.check(q)?;
        self.chain.check_precision(self.precision(), true)?;
        let batch = Batch { q: q.as_slice(), qd: &[], x: &[] };
        Matrices::new(T::dynamics(&*self.kernels, Algorithm::Crba, &batch, &Vector3::zeros())?, q.dof())
    }

    /// [`Self::rnea`] into `out`, a caller's `(n, dof)` batch reused from call to call (as
    /// [`Self::fk_into`]).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::batch::{Backend, Joints, Robot};
    /// let robot = Robot::new(&screwbatch::Chain::builtin("panda")?, &Backend::Fast)?;
    /// let (q, zero) = (Joints::new(vec![0.1f32; 7], 7)?, Joints::new(vec![0.0f32; 7], 7)?);
    /// let g = Vector3::new(0.0, 0.0, -9.81);
    /// let mut tau = Joints::new(vec![f32::NAN; 7], 7)?;
    /// robot.rnea_into(&q, &zero, &zero, &g, &mut tau)?;
    /// assert_eq!(tau, robot.rnea(&q, &zero, &zero, &g)?); // the gravity torques
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn rnea_into<T: Scalar>(
        &self,
        q: &Joints<T>,
        qd: &Joints<T>,
        qdd: &Joints<T>,
        gravity: &Vector3<f64>,
        out: &mut Joints<'static, T>,
    ) -> Result<()> {
        self.check_state(q, &[(qd, "qd"), (qdd, "qdd")], gravity)?;
        check_rows("out", (out.len(), out.dof()), q)?;
        let batch = Batch { q: q.as_slice(), qd: qd.as_slice(), x: qdd.as_slice() };
        T::dynamics_into(&*self.kernels, Algorithm::Rnea, &batch, gravity, out.as_mut_slice())
    }

    /// [`Self::crba`] into `out`, a caller's `(n, dof, dof)` batch reused from call to call (as
    /// [`Self::fk_into`]): the form Pinocchio's figures are taken in, its data reused.
    ///
    /// ```
    /// use screwbatch::batch::{Backend, Joints, Matrices, Robot};
    /// let robot = Robot::new(&screwbatch::Chain::builtin("panda")?, &Backend::Fast)?;
    /// let q = Joints::new(vec![0.2f32; 3 * 7], 7)?;
    /// let mut m = Matrices::zeros(3, 7)?;
    /// robot.crba_into(&q, &mut m)?;
    /// assert_eq!(m, robot.crba(&q)?);
    /// assert!(robot.crba_into(&q, &mut Matrices::zeros(3, 6)?).is_err()); // 6x6 for 7 coordinates
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn crba_into<T: Scalar>(&self, q: &Joints<T>, out: &mut Matrices<T>) -> Result<()> {
        self.check(q)?;
        self.chain.check_precision(self.precision(), true)?;
        check_rows("out", (out.len(), out.dof()), q)?;
        let batch = Batch { q: q.as_slice(), qd: &[], x: &[] };
        T::dynamics_into(&*self.kernels, Algorithm::Crba, &batch, &Vector3::zeros(), out.as_mut_slice())
    }

    /// [`Self::aba`] into `out`, a caller's `(n, dof)` batch reused from call to call (as
    /// [`Self::fk_into`]).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::batch::{Backend, Joints, Robot};
    /// let robot = Robot::new(&screwbatch::Chain::builtin("ur5e")?, &Backend::Reference)?;
    /// let (q, zero) = (Joints::new(vec![0.3; 6], 6)?, Joints::zeros(1, 6));
    /// let mut qdd = Joints::zeros(1, 6);
    /// robot.aba_into(&q, &zero, &zero, &Vector3::new(0.0, 0.0, -9.81), &mut qdd)?; // falling
    /// assert_eq!(qdd, robot.aba(&q, &zero, &zero, &Vector3::new(0.0, 0.0, -9.81))?);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn aba_into<T: Scalar>(
        &self,
        q: &Joints<T>,
        qd: &Joints<T>,
        tau: &Joints<T>,
        gravity: &Vector3<f64>,
        out: &mut Joints<'static, T>,
    ) -> Result<()> {
        self.check_state(q, &[(qd, "qd"), (tau, "tau")], gravity)?;
        check_rows("out", (out.len(), out.dof()), q)?;
        let batch = Batch { q: q.as_slice(), qd: qd.as_slice(), x: tau.as_slice() };
        T::dynamics_into(&*self.kernels, Algorithm::Aba, &batch, gravity, out.as_mut_slice())
    }

    /// Joint accelerations `(n, dof)` from `(q, q̇, τ)`, the forward dynamics
    /// `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q))`; `gravity` in the base frame, m/s².
    #[doc(alias = "ForwardDynamics")]
    pub fn aba<T: Scalar>(
        &self,
        q: &Joints<T>,
        qd: &Joints<T>,
        tau: &Joints<T>,
        gravity: &Vector3<f64>,
    ) -> Result<Joints<'static, T>> {
        self.check_state(q, &[(qd, "qd"), (tau, "tau")], gravity)?;
        let batch = Batch { q: q.as_slice(), qd: qd.as_slice(), x: tau.as_slice() };
        Joints::new(T::dynamics(&*self.kernels, Algorithm::Aba, &batch, gravity)?, q.dof())
    }

    /// Inverse kinematics of each target pose: the best of `request.seeds` seeded solves.
    ///
    /// ```
    /// use screwbatch::batch::{Backend, IkRequest, Joints, Robot};
    /// let chain = screwbatch::Chain::builtin("ur5e")?;
    /// let robot = Robot::new(&chain, &Backend::Reference)?;
    /// let goal = Joints::new(vec![0.3, -1.2, 1.4, -0.6, 1.1, 0.2], 6)?;
    /// let targets = robot.fk(&goal)?;
    /// let found = robot.ik(&targets, &IkRequest { seeds: 8, ..Default::default() })?;
    /// assert!(found.converged[0] && found.position_error[0] < 1e-10);
    /// let reached = robot.fk(&found.q)?.item(0);
    /// assert!((reached.p - targets.item(0).p).norm() < 1e-9);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    ///
    /// Targets in f32 give their solutions in f32 (rounded once as they are gathered).
    #[doc(alias = "IKinSpace")]
    pub fn ik<T: Real>(&self, targets: &Poses<T>, request: &IkRequest) -> Result<IkSolutions<T>> {
        self.ik_from(targets, 0, request)
    }

    /// [`Self::ik`] of a block of a larger batch, whose first target is the batch's `first`:
    /// each target takes the seeds of its index in the batch, so that a file solved block by
    /// block (`screwbatch ik`) gives the solutions of one call.
    ///
    /// ```
    /// use screwbatch::batch::{Backend, IkRequest, Joints, Poses, Robot};
    /// let robot = Robot::new(&screwbatch::Chain::builtin("ur5e")?, &Backend::Fast)?;
    /// let goals = Joints::new([0.3, -1.2, 1.4, -0.6, 1.1, 0.2].repeat(5), 6)?;
    /// let targets = robot.fk(&goals)?;
    /// let request = IkRequest { seeds: 4, ..Default::default() };
    /// let whole = robot.ik(&targets, &request)?;
    /// let last_two = Poses::new(targets.as_slice()[3 * 16..].to_vec())?;
    /// assert_eq!(robot.ik_from(&last_two, 3, &request)?.q.as_slice(), &whole.q.as_slice()[3 * 6..]);
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn ik_from<T: Real>(
        &self,
        targets: &Poses<T>,
        first: usize,
        request: &IkRequest,
    ) -> Result<IkSolutions<T>> {
        crate::kinematics::ik::check_seed_pairs((first + targets.len()) as u64, request.seeds)?;
        let (targets, options) = self.ik_inputs(targets, request)?;
        let found = self.kernels.ik(&targets, first, request.seeds, request.seed, &options)?;
        let polish = request.polish && self.precision() != Precision::F64;
        self.ik_polished(found, &targets, 1, |_| polish)
    }

    /// [`Self::ik`] in blocks of targets of about a tenth of a second each, `progress` hearing
    /// the targets solved after each block: an error from it stops the solve there, and is what
    /// this returns (the Python package stops on Ctrl-C so). Each target takes the seeds of its
    /// index in the batch, whatever block it is in, so the solutions are [`Self::ik`]'s.
    ///
    /// ```
    /// use screwbatch::batch::{Backend, IkRequest, Joints, Robot};
    /// let robot = Robot::new(&screwbatch::Chain::builtin("ur5e")?, &Backend::Fast)?;
    /// let goals = Joints::new([0.3, -1.2, 1.4, -0.6, 1.1, 0.2].repeat(300), 6)?;
    /// let targets = robot.fk(&goals)?;
    /// let request = IkRequest { seeds: 4, ..Default::default() };
    /// let mut heard = Vec::new();
    /// let found = robot.ik_with_progress(&targets, &request, |done| Ok(heard.push(done)))?;
    /// assert_eq!(found.q, robot.ik(&targets, &request)?.q);
    /// assert_eq!((heard[0], heard.last()), (IK_FIRST_BLOCK as u64, Some(&300)));
    /// let stopped = robot.ik_with_progress(&targets, &request, |_| Err(screwbatch::Error::Interrupted));
    /// assert!(matches!(stopped, Err(screwbatch::Error::Interrupted)));
    /// # use screwbatch::batch::IK_FIRST_BLOCK;
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn ik_with_progress<T: Real>(
        &self,
        targets: &Poses<T>,
        request: &IkRequest,
        mut progress: impl FnMut(u64) -> Result<()>,
    ) -> Result<IkSolutions<T>> {
        let (targets, options) = self.ik_inputs(targets, request)?;
        let polish = request.polish && self.precision() != Precision::F64;
        let mut solutions = Vec::with_capacity(targets.len());
        let mut size = IK_FIRST_BLOCK;
        while solutions.len() < targets.len() {
            let first = solutions.len();
            let block = &targets[first..(first + size).min(targets.len())];
            let started = std::time::Instant::now();
            let found = self.kernels.ik(block, first, request.seeds, request.seed, &options)?;
            solutions.extend(self.polished(found, block, 1, |_| polish));
            size = paced(size, block.len(), started.elapsed());
            progress(solutions.len() as u64)?;
        }
        Ok(IkSolutions::from_solutions(&solutions, self.chain.dof()))
    }

    /// Every seed's solution of each target, none stopped early: `targets × seeds` rows, target
    /// by target, as a self-motion study wants them (`studies::redundancy`). With
    /// `request.polish`, the converged ones of an f32 backend are polished in f64; the others
    /// are left as they ended.
    ///
    /// ```
    /// use screwbatch::batch::{Backend, IkRequest, Joints, Robot};
    /// let chain = screwbatch::Chain::builtin("panda")?;
    /// let robot = Robot::new(&chain, &Backend::Fast)?;
    /// let goal = Joints::new(vec![0.1, -0.4, 0.3, -2.0, 0.2, 1.7, 0.5], 7)?;
    /// let request = IkRequest { seeds: 16, polish: true, ..Default::default() };
    /// let all = robot.ik_every_seed(&robot.fk(&goal)?, &request)?;
    /// assert_eq!(all.len(), 16);
    /// assert!((0..16).filter(|&k| all.converged[k]).all(|k| all.position_error[k] < 1e-10));
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn ik_every_seed<T: Real>(&self, targets: &Poses<T>, request: &IkRequest) -> Result<IkSolutions<T>> {
        let (targets, options) = self.ik_inputs(targets, request)?;
        let found = self.kernels.ik_every_seed(&targets, request.seeds, request.seed, &options)?;
        let polish = request.polish && self.precision() != Precision::F64;
        self.ik_polished(found, &targets, request.seeds, |s| polish && s.converged)
    }

    /// The checked targets and the request's options (by default what the backend's precision
    /// can reach).
    fn ik_inputs<T: Real>(
        &self,
        targets: &Poses<T>,
        request: &IkRequest,
    ) -> Result<(Vec<crate::lie::Pose>, IkOptions)> {
        if request.seeds == 0 {
            return Err(Error::parameter(
                "seeds",
                0,
                "inverse kinematics needs at least one seed per target",
            ));
        }
        crate::kinematics::ik::check_seed_pairs(targets.len() as u64, request.seeds)?;
        targets.check_rigid("targets")?;
        let values = targets.as_slice();
        if self.precision() == Precision::F32
            && crate::layout::any_value(values, |v| !Precision::F32.holds(v))
            && let Some(k) = values.iter().position(|v| !Precision::F32.holds(v.to_f64()))
        {
            return Err(Error::Shape {
                input: "targets".into(),
                message: format!(
                    "pose {}: entry ({}, {}) is {}, beyond what f32 holds (|x| ≤ {:e}): compute in f64",
                    k / 16,
                    k % 16 / 4,
                    k % 4,
                    crate::error::short(values[k].to_f64()),
                    f32::MAX
                ),
            });
        }
        let options = request.options.unwrap_or(match self.precision() {
            Precision::F64 => IkOptions::f64(),
            Precision::F32 => IkOptions::f32(),
        });
        Ok((targets.iter().collect(), options))
    }

    /// `found` (`per_target` rows per target), each row that `polish` picks solved again in f64
    /// from where it ended, the better of the two kept.
    fn ik_polished<T: Real>(
        &self,
        found: Vec<IkSolution>,
        targets: &[crate::lie::Pose],
        per_target: usize,
        polish: impl Fn(&IkSolution) -> bool + Sync,
    ) -> Result<IkSolutions<T>> {
        let solutions = self.polished(found, targets, per_target, polish);
        Ok(IkSolutions::from_solutions(&solutions, self.chain.dof()))
    }

    /// [`Self::ik_polished`]'s solutions, not yet gathered into a batch.
    fn polished(
        &self,
        found: Vec<IkSolution>,
        targets: &[crate::lie::Pose],
        per_target: usize,
        polish: impl Fn(&IkSolution) -> bool + Sync,
    ) -> Vec<IkSolution> {
        use crate::kinematics::ik::{better, solve};
        use rayon::prelude::*;
        found
            .into_par_iter()
            .enumerate()
            .map(|(i, s)| {
                if !polish(&s) {
                    return s;
                }
                let again = solve(&self.chain, &targets[i / per_target], &s.q, &IkOptions::f64());
                better(&s, &again).clone()
            })
            .collect()
    }

    /// `q` has the chain's `dof` values per row, all finite, and (for the f32 kernels) within
    /// the range their sine and cosine reduce exactly ([`F32_RANGE`]).
    fn check<T: Real>(&self, q: &Joints<T>) -> Result<()> {
        // (Within F32_RANGE is within what f32 holds.)
        self.check_values(q, "q", None)?;
        let dof = self.chain.dof();
        if self.kernels.precision() == Precision::F32
            && crate::layout::any_value(q.as_slice(), |v| v.abs() > F32_RANGE)
            && let Some(i) = q.as_slice().iter().position(|v| v.to_f64().abs() > F32_RANGE)
        {
            return Err(Error::BeyondF32 {
                input: "q".into(),
                row: i / dof,
                joint: self.chain.joints()[i % dof].name.clone(),
                value: q.as_slice()[i].to_f64(),
                bound: F32_RANGE,
            });
        }
        Ok(())
    }

    /// `x` has the chain's `dof` values per row (and `rows` rows, if given), all finite: the
    /// velocities, accelerations and torques beside `q`, which no sine takes.
    fn check_values<T: Real>(&self, x: &Joints<T>, input: &str, rows: Option<usize>) -> Result<()> {
        let dof = self.chain.dof();
        if x.dof() != dof {
            return Err(Error::Shape {
                input: input.into(),
                message: format!(
                    "{} values per row, but '{}' has {dof} coordinates",
                    x.dof(),
                    self.chain.name()
                ),
            });
        }
        if let Some(n) = rows.filter(|&n| n != x.len()) {
            return Err(Error::Shape {
                input: input.into(),
                message: format!("{} rows, but q has {n}", x.len()),
            });
        }
        self.chain.check_rows(x.as_slice(), input, false)?;
        // Finite in f64 but beyond f32: infinite once the f32 kernels take it.
        if self.precision() == Precision::F32
            && crate::layout::any_value(x.as_slice(), |v| !Precision::F32.holds(v))
            && let Some(i) = x.as_slice().iter().position(|v| !Precision::F32.holds(v.to_f64()))
        {
            return Err(Error::BeyondF32Range {
                input: input.into(),
                row: i / dof,
                joint: self.chain.joints()[i % dof].name.clone(),
                value: x.as_slice()[i].to_f64(),
            });
        }
        Ok(())
    }

    fn check_state<T: Real>(
        &self,
        q: &Joints<T>,
        others: &[(&Joints<T>, &str)],
        gravity: &Vector3<f64>,
    ) -> Result<()> {
        self.check(q)?;
        for (x, input) in others {
            self.check_values(x, input, Some(q.len()))?;
        }
        if !gravity.iter().all(|g| g.is_finite()) {
            return Err(Error::Shape {
                input: "gravity".into(),
                message: format!("{gravity:?} is not finite"),
            });
        }
        crate::dynamics::check_gravity(self.precision(), gravity)?;
        self.chain.check_precision(self.precision(), true)
    }
}

//! A chain on a backend: the batched operations with their inputs checked, allocating or
//! into the caller's batches, and inverse kinematics in blocks.

use nalgebra::Vector3;

#[cfg(feature = "gpu")]
use super::Gpu;
use super::kernels::{IkBatch, Kernels};
use super::{Backend, Fast, IkSolutions, Jacobians, Joints, Matrices, Poses, Reference};
use crate::error::{Error, Result};
use crate::kinematics::Frame;
use crate::kinematics::ik::{IkOptions, IkSolution};
use crate::layout::{Precision, Real};
use crate::model::Chain;

/// The largest joint value the f32 kernels take: their sine and cosine reduce `x = k π/2 + r`
/// exactly up to here (measured: the Panda's poses at 1e5 rad agree with the f64 reference at
/// the same f32 value to 7e-7; at 1e6 they are off by 0.05). Beyond it they would return
/// nonsense, or NaN, so it is an error.
pub const F32_RANGE: f64 = 1e5;

/// An output batch of `got` items where the input has `want` rows: an error that names it.
fn check_output(name: &str, got: usize, want: usize) -> Result<()> {
    if got == want {
        return Ok(());
    }
    Err(Error::Shape { input: name.into(), message: format!("{got} items for {want} configurations") })
}

/// An output batch of `(rows, width)` for `q`'s `n` rows of a chain of `nv` velocities: an error
/// that names it where it is not `(n, nv)`.
fn check_rows<T: Real>(name: &str, (rows, width): (usize, usize), q: &Joints<T>, nv: usize) -> Result<()> {
    check_output(name, rows, q.len())?;
    if width != nv {
        let message = format!("sized for {width} coordinates, where q has {nv}");
        return Err(Error::Shape { input: name.into(), message });
    }
    Ok(())
}

/// `per_row` scalars of `T` for each of `q`'s rows fit in memory: a result past it is refused by
/// name, before it is allocated, not an abort.
pub(super) fn results_fit<T: Real>(q: &Joints<T>, per_row: usize) -> Result<()> {
    let bytes = q.len() as u128 * per_row as u128 * std::mem::size_of::<T>() as u128;
    // Reading what is available costs a few microseconds: only a large result asks.
    if bytes > 1 << 26 {
        crate::memory::fits(bytes).map_err(|why| Error::Shape {
            input: "q".into(),
            message: format!("the results of its {} configurations need {why}", q.len()),
        })?;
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

/// A backend's kernels for one chain: their constants derived and, on the GPU, uploaded once.
pub(super) enum Engine {
    Reference(Reference),
    Fast(Fast),
    #[cfg(feature = "gpu")]
    Gpu(Gpu),
}

/// `$call` on the engine's kernels, whichever backend they are (`$k` names them in `$call`).
macro_rules! on_kernels {
    ($engine:expr, $k:ident => $call:expr) => {
        match $engine {
            Engine::Reference($k) => $call,
            Engine::Fast($k) => $call,
            #[cfg(feature = "gpu")]
            Engine::Gpu($k) => $call,
        }
    };
}

/// A chain on a backend: the batched kernels, with their inputs checked.
pub struct Robot {
    chain: Chain,
    pub(super) engine: Engine,
}

impl Robot {
    /// The backend's kernels for `chain`. A chain whose kinematic constants the backend's
    /// precision cannot hold is refused by name ([`Chain::check_precision`]).
    pub fn new(chain: &Chain, backend: &Backend) -> Result<Self> {
        let engine = match backend {
            Backend::Reference => Engine::Reference(Reference::new(chain)),
            Backend::Fast => Engine::Fast(Fast::new(chain)?),
            #[cfg(feature = "gpu")]
            Backend::Gpu { context, precision } => Engine::Gpu(Gpu::new(context.clone(), chain, *precision)?),
        };
        Ok(Self { chain: chain.clone(), engine })
    }

    pub fn chain(&self) -> &Chain {
        &self.chain
    }
    /// The backend, precision and device: "gpu (f32, NVIDIA H100 80GB HBM3)".
    pub fn describe(&self) -> String {
        on_kernels!(&self.engine, k => k.describe())
    }
    pub fn precision(&self) -> Precision {
        on_kernels!(&self.engine, k => k.precision())
    }

    /// Tip poses, `(n, 4, 4)`, of `n` configurations `(n, dof)`.
    #[doc(alias = "FKinSpace")]
    pub fn fk<T: Real>(&self, q: &Joints<T>) -> Result<Poses<T>> {
        self.check_output_size(q, 16)?;
        let mut poses = Poses::zeros(q.len());
        self.fk_into(q, &mut poses)?;
        Ok(poses)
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
    pub fn fk_into<T: Real>(&self, q: &Joints<T>, out: &mut Poses<T>) -> Result<()> {
        self.check(q)?;
        check_output("out", out.len(), q.len())?;
        on_kernels!(&self.engine, k => k.fk(q, out))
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
    pub fn jacobian_into<T: Real>(
        &self,
        q: &Joints<T>,
        frame: Frame,
        poses: &mut Poses<T>,
        jacobians: &mut Jacobians<T>,
    ) -> Result<()> {
        self.check(q)?;
        check_output("poses", poses.len(), q.len())?;
        check_rows("jacobians", (jacobians.len(), jacobians.dof()), q, self.chain.nv())?;
        on_kernels!(&self.engine, k => k.jacobian(q, frame, poses, jacobians))
    }

    /// Tip poses `(n, 4, 4)` and Jacobians `(n, 6, dof)` in `frame`.
    #[doc(alias = "JacobianSpace")]
    #[doc(alias = "JacobianBody")]
    pub fn jacobian<T: Real>(&self, q: &Joints<T>, frame: Frame) -> Result<(Poses<T>, Jacobians<T>)> {
        self.check_output_size(q, 16 + 6 * self.chain.nv())?;
        let (mut poses, mut jacobians) = (Poses::zeros(q.len()), Jacobians::zeros(q.len(), self.chain.nv())?);
        self.jacobian_into(q, frame, &mut poses, &mut jacobians)?;
        Ok((poses, jacobians))
    }

    /// Joint torques `(n, dof)` (forces at prismatic joints) from `(q, q̇, q̈)`, the inverse
    /// dynamics `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)`; `gravity` in the base frame, m/s².
    #[doc(alias = "InverseDynamics")]
    pub fn rnea<T: Real>(
        &self,
        q: &Joints<T>,
        qd: &Joints<T>,
        qdd: &Joints<T>,
        gravity: &Vector3<f64>,
    ) -> Result<Joints<'static, T>> {
        self.check_output_size(q, self.chain.nv())?;
        let mut tau = Joints::zeroed(q.len(), self.chain.nv());
        self.rnea_into(q, qd, qdd, gravity, &mut tau)?;
        Ok(tau)
    }

    /// Mass matrices `M(q)`, `(n, dof, dof)`.
    #[doc(alias = "MassMatrix")]
    pub fn crba<T: Real>(&self, q: &Joints<T>) -> Result<Matrices<T>> {
        self.check_output_size(q, self.chain.nv() * self.chain.nv())?;
        let mut mass = Matrices::zeros(q.len(), self.chain.nv())?;
        self.crba_into(q, &mut mass)?;
        Ok(mass)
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
    pub fn rnea_into<T: Real>(
        &self,
        q: &Joints<T>,
        qd: &Joints<T>,
        qdd: &Joints<T>,
        gravity: &Vector3<f64>,
        out: &mut Joints<'static, T>,
    ) -> Result<()> {
        self.check_state(q, &[(qd, "qd"), (qdd, "qdd")], gravity)?;
        check_rows("out", (out.len(), out.dof()), q, self.chain.nv())?;
        on_kernels!(&self.engine, k => k.rnea(q, qd, qdd, gravity, out))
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
    pub fn crba_into<T: Real>(&self, q: &Joints<T>, out: &mut Matrices<T>) -> Result<()> {
        self.check_mass(q)?;
        check_rows("out", (out.len(), out.dof()), q, self.chain.nv())?;
        on_kernels!(&self.engine, k => k.crba(q, out))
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
    pub fn aba_into<T: Real>(
        &self,
        q: &Joints<T>,
        qd: &Joints<T>,
        tau: &Joints<T>,
        gravity: &Vector3<f64>,
        out: &mut Joints<'static, T>,
    ) -> Result<()> {
        self.check_state(q, &[(qd, "qd"), (tau, "tau")], gravity)?;
        check_rows("out", (out.len(), out.dof()), q, self.chain.nv())?;
        on_kernels!(&self.engine, k => k.aba(q, qd, tau, gravity, out))
    }

    /// Joint accelerations `(n, dof)` from `(q, q̇, τ)`, the forward dynamics
    /// `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q))`; `gravity` in the base frame, m/s².
    #[doc(alias = "ForwardDynamics")]
    pub fn aba<T: Real>(
        &self,
        q: &Joints<T>,
        qd: &Joints<T>,
        tau: &Joints<T>,
        gravity: &Vector3<f64>,
    ) -> Result<Joints<'static, T>> {
        self.check_output_size(q, self.chain.nv())?;
        let mut qdd = Joints::zeroed(q.len(), self.chain.nv());
        self.aba_into(q, qd, tau, gravity, &mut qdd)?;
        Ok(qdd)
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
        let batch =
            IkBatch { targets: &targets, seeds: request.seeds, seed: request.seed, options: &options };
        let found = on_kernels!(&self.engine, k => k.ik(&batch, first))?;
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
            let batch =
                IkBatch { targets: block, seeds: request.seeds, seed: request.seed, options: &options };
            let found = on_kernels!(&self.engine, k => k.ik(&batch, first))?;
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
        let batch =
            IkBatch { targets: &targets, seeds: request.seeds, seed: request.seed, options: &options };
        let found = on_kernels!(&self.engine, k => k.ik_every_seed(&batch))?;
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

    /// `q` has the chain's `nq` values per row, all finite, and (for the f32 kernels) within
    /// the range their sine and cosine reduce exactly ([`F32_RANGE`]).
    pub(super) fn check<T: Real>(&self, q: &Joints<T>) -> Result<()> {
        // (Within F32_RANGE is within what f32 holds.)
        self.check_values(q, "q", self.chain.nq(), None)?;
        let dof = self.chain.nq();
        if self.precision() == Precision::F32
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

    /// `x` has `dof` values per row (and `rows` rows, if given), all finite: `q` (`nq`), or the
    /// velocities, accelerations and torques beside it (`nv`), which no sine takes.
    fn check_values<T: Real>(
        &self,
        x: &Joints<T>,
        input: &str,
        dof: usize,
        rows: Option<usize>,
    ) -> Result<()> {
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

    /// Before an allocating call sizes its result: `q`'s rows are the chain's `nq` wide (so that
    /// a mis-shaped batch sizes nothing), and `per_row` scalars for each of them fit in memory (a
    /// result past it is refused by name, not an abort).
    fn check_output_size<T: Real>(&self, q: &Joints<T>, per_row: usize) -> Result<()> {
        if q.dof() != self.chain.nq() {
            return self.check_values(q, "q", self.chain.nq(), None);
        }
        results_fit(q, per_row)
    }

    /// `q` as [`Self::check`] has it, on a chain whose inertias the backend's precision holds.
    pub(super) fn check_mass<T: Real>(&self, q: &Joints<T>) -> Result<()> {
        self.check(q)?;
        self.chain.check_precision(self.precision(), true)
    }

    pub(super) fn check_state<T: Real>(
        &self,
        q: &Joints<T>,
        others: &[(&Joints<T>, &str)],
        gravity: &Vector3<f64>,
    ) -> Result<()> {
        self.check(q)?;
        for (x, input) in others {
            self.check_values(x, input, self.chain.nv(), Some(q.len()))?;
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

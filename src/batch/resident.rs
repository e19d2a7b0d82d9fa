//! The kernel alone, for a bench: one operation's inputs made resident once, then timed run
//! after run, beside [`Robot`]'s calls (which check, allocate or write the caller's batch, and
//! on the GPU upload and read back).

use std::time::{Duration, Instant};

use nalgebra::Vector3;

use super::Joints;
use super::robot::{Engine, Robot};
use crate::dynamics::{Algorithm, Batch};
use crate::error::Result;
use crate::kinematics::Frame;
use crate::lie::Pose;

/// What a [`Resident`] runs: forward kinematics of `q`, its Jacobian in a frame, a chain
/// algorithm on a state (`qdd_or_tau` is `q̈` for RNEA, `τ` for ABA; CRBA reads neither), or
/// inverse kinematics of targets from `seeds` seeds each.
pub enum Operation<'a> {
    Fk {
        q: &'a Joints<'a>,
    },
    Jacobian {
        q: &'a Joints<'a>,
        frame: Frame,
    },
    Dynamics {
        algo: Algorithm,
        q: &'a Joints<'a>,
        qd: &'a Joints<'a>,
        qdd_or_tau: &'a Joints<'a>,
        gravity: Vector3<f64>,
    },
    Ik {
        targets: &'a [Pose],
        seeds: usize,
        seed: u64,
    },
}

/// How a kernel-only time was taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Timer {
    /// The fast path: a resident f32 batch written into one reused buffer, in the kernel's own
    /// layout, timed on the host.
    ResidentF32,
    /// The GPU's own time between its pass's timestamps.
    TimestampQuery,
    /// The GPU's submission and wait, timed on the host (an adapter without timestamps).
    SubmitWait,
}

impl Timer {
    /// As `screwbatch bench` records it: "resident-f32", "timestamp-query", "submit-wait".
    pub fn name(self) -> &'static str {
        match self {
            Timer::ResidentF32 => "resident-f32",
            Timer::TimestampQuery => "timestamp-query",
            Timer::SubmitWait => "submit-wait",
        }
    }
}

/// One run of a [`Resident`]: its time, how it was taken, and on the GPU the run's submission
/// and wait timed on the host whatever the timer (the launch's fixed cost in it).
#[derive(Clone, Copy, Debug)]
pub struct KernelTime {
    pub elapsed: Duration,
    pub timer: Timer,
    pub submit_wait: Option<Duration>,
}

/// An operation whose inputs stay where its kernel reads them, run again and again.
pub struct Resident<'r> {
    run: Box<dyn FnMut() -> Result<KernelTime> + 'r>,
}

impl<'r> Resident<'r> {
    /// Runs the kernel once over the whole batch and waits for it.
    pub fn run(&mut self) -> Result<KernelTime> {
        (self.run)()
    }

    /// A resident GPU kernel, timed by the adapter's timestamps where it has them, else by its
    /// submission and wait.
    #[cfg(feature = "gpu")]
    fn on_gpu(ctx: &'r crate::gpu::GpuContext, kernel: crate::gpu::ResidentBatch) -> Self {
        Self {
            run: Box::new(move || {
                let (wall, stamped) = kernel.run(ctx)?;
                let (elapsed, timer) = match stamped.filter(|d| *d > Duration::ZERO) {
                    Some(d) => (d, Timer::TimestampQuery),
                    None => (wall, Timer::SubmitWait),
                };
                Ok(KernelTime { elapsed, timer, submit_wait: Some(wall) })
            }),
        }
    }
}

impl super::Backend {
    /// [`super::Backend::simulate`]'s kernel alone (every body's `steps`, without a wrench), for
    /// a bench: on the GPU the bodies kept on the device; `None` on the CPU backends, whose
    /// kernel is their call.
    pub fn resident_bodies<'r>(
        &'r self,
        bodies: &[crate::lie::SpatialInertia],
        states: &[crate::dynamics::rigid::BodyState],
        gravity: &Vector3<f64>,
        steps: &crate::dynamics::rigid::Steps,
    ) -> Result<Option<Resident<'r>>> {
        crate::dynamics::rigid::check_precision(self.precision(), bodies, states, &[], gravity, steps)?;
        crate::dynamics::rigid::check_memory(bodies.len(), steps)?;
        match self {
            #[cfg(feature = "gpu")]
            super::Backend::Gpu { context, precision } => {
                let zero = vec![crate::lie::Wrench::zero(); bodies.len()];
                let kernel =
                    crate::gpu::bodies::resident(context, *precision, bodies, states, &zero, gravity, steps)?;
                Ok(Some(Resident::on_gpu(context, kernel)))
            }
            _ => Ok(None),
        }
    }
}

impl Robot {
    /// `operation` as its kernel alone runs it, for a bench ([`Resident::run`]): on the
    /// fast path an f32 copy of the inputs written into one reused buffer in the kernel's own
    /// layout, on the GPU buffers kept on the device (timed by timestamp queries where the
    /// adapter has them). `None` where no one kernel runs the operation alone: on the reference
    /// (its kernel is its call), for a coupled or branched chain's dynamics (its parts' kernels,
    /// reduced on the host), and for IK on the fast path (solved target by target).
    ///
    /// ```
    /// use screwbatch::batch::{Backend, Joints, Operation, Robot, Timer};
    /// let robot = Robot::new(&screwbatch::Chain::builtin("panda")?, &Backend::Fast)?;
    /// let q = Joints::new(vec![0.1; 1000 * 7], 7)?;
    /// let mut fk = robot.resident(Operation::Fk { q: &q })?.expect("the fast path has a kernel");
    /// assert_eq!(fk.run()?.timer, Timer::ResidentF32);
    /// let reference = Robot::new(robot.chain(), &Backend::Reference)?;
    /// assert!(reference.resident(Operation::Fk { q: &q })?.is_none());
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn resident<'r>(&'r self, operation: Operation) -> Result<Option<Resident<'r>>> {
        self.check_operation(&operation)?;
        // A coupled or branched chain's dynamics are its parts' kernels, reduced on the host.
        let chain = self.chain();
        if matches!(operation, Operation::Dynamics { .. })
            && (chain.is_coupled() || !chain.branches().is_empty())
        {
            return Ok(None);
        }
        let run: Box<dyn FnMut() -> Result<KernelTime> + 'r> = match (&self.engine, operation) {
            (Engine::Reference(_), _) | (Engine::Fast(_), Operation::Ik { .. }) => return Ok(None),
            (Engine::Fast(fast), operation) => {
                let f32s = |j: &Joints| j.as_slice().iter().map(|&v| v as f32).collect::<Vec<f32>>();
                let mut step: Box<dyn FnMut() -> Result<()> + 'r> = match operation {
                    Operation::Fk { q } => {
                        let q = f32s(q);
                        let mut out = vec![0.0f32; q.len() / fast.dof() * 12];
                        Box::new(move || Ok(crate::fast::fk_into(fast.kinematics(), &q, &mut out)))
                    }
                    Operation::Jacobian { q, frame } => {
                        let q = f32s(q);
                        let mut out = vec![0.0f32; q.len() / fast.dof() * (12 + 6 * fast.dof())];
                        Box::new(move || {
                            Ok(crate::fast::jacobian_into(fast.kinematics(), &q, frame, &mut out))
                        })
                    }
                    Operation::Ik { .. } => unreachable!("no resident IK on the fast path: refused above"),
                    Operation::Dynamics { algo, q, qd, qdd_or_tau, gravity } => {
                        let model = crate::fast::dynamics::FastModel::new(self.chain(), &gravity);
                        let (q, qd, x) = (f32s(q), f32s(qd), f32s(qdd_or_tau));
                        let mut out = vec![0.0f32; q.len() / fast.dof() * algo.out_len(fast.dof())];
                        Box::new(move || {
                            let state = Batch { q: &q, qd: &qd, qdd_or_tau: &x };
                            crate::fast::dynamics::run_into(&model, algo, &state, &mut out)
                        })
                    }
                };
                Box::new(move || {
                    let start = Instant::now();
                    step()?;
                    Ok(KernelTime { elapsed: start.elapsed(), timer: Timer::ResidentF32, submit_wait: None })
                })
            }
            #[cfg(feature = "gpu")]
            (Engine::Gpu(gpu), operation) => {
                use crate::gpu;
                let (ctx, chain) = (gpu.context(), gpu.chain());
                let kernel = match operation {
                    Operation::Fk { q } => gpu::resident_fk(ctx, chain, q.as_slice())?,
                    Operation::Jacobian { q, frame } => {
                        gpu::resident_jacobian(ctx, chain, q.as_slice(), frame)?
                    }
                    Operation::Dynamics { algo, q, qd, qdd_or_tau, gravity } => {
                        let dynamics =
                            gpu::GpuDynamics::new(ctx, chain.chain(), &gravity, chain.precision())?;
                        let state =
                            Batch { q: q.as_slice(), qd: qd.as_slice(), qdd_or_tau: qdd_or_tau.as_slice() };
                        gpu::dynamics::resident(ctx, &dynamics, algo, &state)?
                    }
                    Operation::Ik { targets, seeds, seed } => {
                        let options = gpu::ik::GpuIkOptions::for_precision(chain.precision());
                        gpu::ik::resident(ctx, chain, targets, seeds, seed, &options)?
                    }
                };
                return Ok(Some(Resident::on_gpu(ctx, kernel)));
            }
        };
        Ok(Some(Resident { run }))
    }

    /// The checks of the operation's call ([`Robot::fk`], [`Robot::jacobian`], [`Robot::rnea`],
    /// [`Robot::crba`], [`Robot::aba`]).
    fn check_operation(&self, operation: &Operation) -> Result<()> {
        match operation {
            Operation::Fk { q } | Operation::Jacobian { q, .. } => self.check(q),
            Operation::Dynamics { algo: Algorithm::Crba, q, .. } => self.check_mass(q),
            Operation::Ik { seeds: 0, .. } => Err(crate::error::Error::parameter(
                "seeds",
                0,
                "inverse kinematics needs at least one seed per target",
            )),
            Operation::Ik { targets, seeds, .. } => {
                crate::kinematics::ik::check_seed_pairs(targets.len() as u64, *seeds)
            }
            Operation::Dynamics { algo, q, qd, qdd_or_tau, gravity } => {
                let third = if *algo == Algorithm::Rnea { "qdd" } else { "tau" };
                self.check_state(q, &[(qd, "qd"), (qdd_or_tau, third)], gravity)
            }
        }
    }
}

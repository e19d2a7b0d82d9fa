//! Where a batch runs: the backends, the names users give them, and the one policy of which
//! backend a name and a precision mean.

use nalgebra::Vector3;

use crate::error::Result;
use crate::layout::Precision;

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

crate::names::named!(BackendName, "backends", "backend");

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
                return Err(crate::error::Error::NotBuilt { backend: "GPU", feature: "gpu" });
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

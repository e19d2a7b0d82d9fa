//! Studies over many configurations: sampling plans, reductions and summaries.

pub mod capability;
pub mod placement;
pub mod redundancy;
pub mod refine;
pub mod shards;
pub mod workspace;

pub use shards::{Shard, ShardRange};

use crate::batch::{BackendName, GpuHandle};
use crate::error::{Error, Result};
use crate::layout::Precision;

/// What the threads of a split study share: the samples done, and whether to stop.
#[cfg(feature = "gpu")]
pub(crate) struct Tally {
    done: std::sync::atomic::AtomicU64,
    stop: std::sync::atomic::AtomicBool,
}

#[cfg(feature = "gpu")]
impl Tally {
    /// `samples` more done; [`Error::Interrupted`] once the study's caller has asked it to stop.
    pub(crate) fn add(&self, samples: u64) -> Result<()> {
        use std::sync::atomic::Ordering::Relaxed;
        self.done.fetch_add(samples, Relaxed);
        if self.stop.load(Relaxed) { Err(Error::Interrupted) } else { Ok(()) }
    }
}

/// Runs `jobs` (one per adapter of a split study) each on a thread of its own and gives back
/// their results in order; each job adds the samples it has done to the [`Tally`] it is given,
/// and `progress` hears the tally, from `start`, on this thread until every job is done. An
/// error from `progress` tells the jobs to stop (their next [`Tally::add`] fails), and is what
/// this returns once they have.
#[cfg(feature = "gpu")]
pub(crate) fn on_threads<T: Send, J>(
    jobs: Vec<J>,
    start: u64,
    progress: &mut dyn FnMut(u64) -> Result<()>,
) -> Result<Vec<T>>
where
    J: FnOnce(&Tally) -> Result<T> + Send,
{
    use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
    let tally = Tally { done: AtomicU64::new(start), stop: AtomicBool::new(false) };
    std::thread::scope(|scope| {
        let handles: Vec<_> = jobs.into_iter().map(|job| scope.spawn(|| job(&tally))).collect();
        let mut heard = Ok(());
        while !handles.iter().all(|h| h.is_finished()) {
            if heard.is_ok() {
                heard = progress(tally.done.load(Ordering::Relaxed));
                tally.stop.store(heard.is_err(), Ordering::Relaxed);
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        let results: Result<Vec<T>> =
            handles.into_iter().map(|h| h.join().expect("an adapter's thread panicked")).collect();
        heard?;
        progress(tally.done.load(Ordering::Relaxed))?;
        results
    })
}

/// Where a study's fused kernel runs.
pub enum Runner {
    /// The f64 reference, on every core.
    Reference,
    /// The fast f32 path, on every core.
    Fast,
    /// The GPU's fused kernel, in f32.
    #[cfg(feature = "gpu")]
    Gpu(GpuHandle),
}

/// The studies' one policy, the CLI's and the Python package's: f64 (asked for) or `cpu-ref` is
/// the reference; `cpu` the fast path; `gpu` the fused kernel, which is f32 only, so f64 there
/// is refused; without a name, the GPU where `context` opens one, else the fast path, with a
/// note that says why.
///
/// ```
/// use screwbatch::batch::BackendName;
/// use screwbatch::layout::Precision;
/// use screwbatch::studies::{Runner, runner};
/// let no_gpu = || Err(screwbatch::Error::NoAdapter { detail: " here".into() });
/// let (r, _) = runner("workspace", Some(BackendName::Cpu), Some(Precision::F64), no_gpu)?;
/// assert!(matches!(r, Runner::Reference));
/// let (r, note) = runner("workspace", None, None, no_gpu)?;
/// assert!(matches!(r, Runner::Fast) && note.unwrap().contains("no GPU adapter found here"));
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn runner<C>(
    study: &str,
    name: Option<BackendName>,
    precision: Option<Precision>,
    context: C,
) -> Result<(Runner, Option<String>)>
where
    C: FnOnce() -> Result<GpuHandle>,
{
    let f64_asked = precision == Some(Precision::F64);
    Ok(match (name, f64_asked) {
        (Some(BackendName::Gpu), true) => {
            return Err(Error::parameter(
                "precision",
                "f64",
                format!("the GPU {study} kernel runs in f32; use the cpu-ref backend for f64"),
            ));
        }
        (Some(BackendName::Reference), _) | (None | Some(BackendName::Cpu), true) => {
            (Runner::Reference, None)
        }
        (Some(BackendName::Cpu), false) => (Runner::Fast, None),
        #[cfg(feature = "gpu")]
        (Some(BackendName::Gpu), false) => (Runner::Gpu(context()?), None),
        #[cfg(feature = "gpu")]
        (None, false) => {
            match crate::batch::Backend::choose_or_fall_back(None, None, Precision::F32, context)? {
                (crate::batch::Backend::Gpu { context, .. }, note) => (Runner::Gpu(context), note),
                (_, note) => (Runner::Fast, note),
            }
        }
        #[cfg(not(feature = "gpu"))]
        (Some(BackendName::Gpu), false) => {
            let _ = context;
            return Err(Error::NotBuilt { backend: "GPU", feature: "gpu" });
        }
        #[cfg(not(feature = "gpu"))]
        (None, false) => {
            let _ = context;
            (Runner::Fast, None)
        }
    })
}

//! A small workspace study: sample configurations, bin where the tip lands in voxels, and read
//! the reachable volume and the manipulability off the result.
//!
//! ```sh
//! cargo run --example workspace            # the fast CPU path
//! cargo run --example workspace -- --gpu   # the GPU's fused kernel, where an adapter opens
//! ```

use screwbatch::Chain;
use screwbatch::batch::BackendName;
use screwbatch::studies::workspace::{self, Options};

fn main() -> screwbatch::Result<()> {
    let chain = Chain::builtin("ur5e")?;
    // 20,000 uniform samples in 10 cm voxels, without the boundary refinement that the command
    // line's default adds (`Options::new` alone keeps it: more samples, a volume nearer the
    // converged one). `screwbatch workspace --robot ur5e --samples 20000 --voxel 0.1
    // --no-refine --backend cpu` is the same study.
    let options = Options { voxel: 0.1, refine: None, ..Options::new(20_000) };

    // Which backend: the fast CPU path, or with --gpu none named, so that the library's policy
    // chooses (the GPU where an adapter opens, else the fast path, with a note that says why).
    let gpu = std::env::args().any(|a| a == "--gpu");
    let name = if gpu { None } else { Some(BackendName::Cpu) };
    // The progress callback hears the samples done, about every tenth of a second; an error from
    // it would stop the study.
    let (ws, note) = workspace::run(&chain, &options, name, None, open_gpu, |_done| Ok(()))?;
    if let Some(note) = note {
        println!("note: {note}");
    }

    // The summary is what `summary.json` holds.
    let m = ws.summary(&chain, &options).measures;
    println!("{} samples of the {} on {} ({})", options.samples, chain.name(), ws.backend, ws.adapter);
    println!(
        "reachable volume: {:.3} m³ in {} voxels of {} m",
        m.reachable_volume_m3, m.occupied_voxels, options.voxel
    );
    println!("reach from the base: {:.3} to {:.3} m", m.reach_min_m, m.reach_max_m);
    println!(
        "manipulability: median {:.4}, 95th percentile {:.4}",
        m.manipulability.p50, m.manipulability.p95
    );
    println!(
        "near-singular (σ_min < {}): {:.2}% of samples",
        m.near_singular.sigma_min_below,
        100.0 * m.near_singular.fraction
    );
    // One row per occupied voxel: its indices, centre, count and measures.
    let table = ws.voxel_table();
    let columns = workspace::Workspace::VOXEL_COLUMNS.len();
    println!("voxel table: {} rows of {:?}", table.len() / columns, workspace::Workspace::VOXEL_COLUMNS);
    Ok(())
}

/// The GPU, when the study asks for one.
#[cfg(feature = "gpu")]
fn open_gpu() -> screwbatch::Result<screwbatch::batch::GpuHandle> {
    use screwbatch::gpu::{GpuContext, GpuOptions};
    Ok(GpuContext::new(&GpuOptions::from_env())?.into())
}

#[cfg(not(feature = "gpu"))]
fn open_gpu() -> screwbatch::Result<screwbatch::batch::GpuHandle> {
    Err(screwbatch::Error::NoAdapter { detail: " (built without the `gpu` feature)".into() })
}

//! `bench --compare-pinocchio BIN`: Pinocchio's per-call figures on the same robot, from the
//! C++ benchmark in `benches/pinocchio/` (built by its `build.sh`), beside ours.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use super::measure::{Record, Source, Workload, record};
use screwbatch::model::{Chain, builtin};
use screwbatch::{Error, Result};

/// One of Pinocchio's kernels: the median nanoseconds per call over rounds of 1000 calls.
#[derive(Clone, Debug)]
pub struct Figure {
    pub kernel: Workload,
    pub ns_per_call: f64,
    pub calls: u64,
    /// How Pinocchio was compiled, as the binary says.
    pub build: String,
}

/// Runs `bin` on the robot (`robot`: a built-in's name, written to a temporary URDF, or a file)
/// and the chain's tip, for `seconds` per kernel, and reads its figures.
pub fn run(bin: &Path, robot: &str, chain: &Chain, seconds: f64) -> Result<Vec<Figure>> {
    let flag = |message: String| Error::Usage(format!("--compare-pinocchio {}: {message}", bin.display()));
    let builtin_file = match builtin::urdf_source(robot) {
        Some(text) => {
            let (mut file, tracked) = screwbatch::io::temporary::scratch_file(".urdf")
                .map_err(|e| flag(format!("could not write the built-in URDF: {e}")))?;
            std::io::Write::write_all(&mut file, text.as_bytes())
                .map_err(|e| flag(format!("could not write the built-in URDF: {e}")))?;
            Some((file, tracked))
        }
        None => None,
    };
    let urdf = builtin_file.as_ref().map_or(Path::new(robot), |(f, _)| f.path());
    let out = Command::new(bin)
        .arg(urdf)
        .arg(chain.tip_link())
        .arg(seconds.to_string())
        .output()
        .map_err(|e| flag(format!("could not run it: {e}")))?;
    if !out.status.success() {
        return Err(flag(format!(
            "it failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    let mut figures = Vec::new();
    for line in String::from_utf8_lossy(&out.stdout).lines().filter(|l| !l.trim().is_empty()) {
        let v: serde_json::Value =
            serde_json::from_str(line).map_err(|e| flag(format!("not a JSON line ({e}): {line}")))?;
        let field = |name: &str| v.get(name).ok_or_else(|| flag(format!("no '{name}' in {line}")));
        let kernel = Workload::parse(field("kernel")?.as_str().unwrap_or(""))?;
        let nq = field("nq")?.as_u64().unwrap_or(0) as usize;
        if nq != chain.dof() {
            return Err(flag(format!(
                "its model of '{}' has {nq} coordinates, the chain to '{}' {}",
                chain.name(),
                chain.tip_link(),
                chain.dof()
            )));
        }
        let ns_per_call = field("ns_per_call")?.as_f64().filter(|x| *x > 0.0);
        let ns_per_call = ns_per_call.ok_or_else(|| flag(format!("no positive time in {line}")))?;
        let calls = field("calls")?.as_u64().unwrap_or(0);
        let build = v.get("build").and_then(|b| b.as_str()).unwrap_or("unknown build").to_string();
        figures.push(Figure { kernel, ns_per_call, calls, build });
    }
    if figures.is_empty() {
        return Err(flag("it printed no figures".into()));
    }
    Ok(figures)
}

/// Pinocchio's figure as a record at each of `sizes`: one call after another, so the same
/// throughput at every batch (a flat line in the plot).
pub fn records(figures: &[Figure], kernels: &[Workload], sizes: &[usize]) -> Vec<Record> {
    let mut out = Vec::new();
    for f in figures.iter().filter(|f| kernels.contains(&f.kernel)) {
        for &n in sizes {
            let median = Duration::from_secs_f64(f.ns_per_call * 1e-9 * n as f64);
            let adapter = format!("{} (C++, 1 thread)", f.build);
            out.push(record(f.kernel, Source::Pinocchio, adapter, "f64", n, f.calls as usize, median, None));
        }
    }
    out
}

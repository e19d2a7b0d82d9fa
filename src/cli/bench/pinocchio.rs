//! `bench --compare-pinocchio BIN`: Pinocchio's per-call figures on the same robot, from the
//! C++ benchmark in `benches/pinocchio/` (built by its `build.sh`), beside ours: on a chain
//! (`BIN URDF TIP SECONDS`) or on a whole tree (`BIN URDF --tree BASE SECONDS`).

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use super::measure::{Record, Source, Workload, record};
use screwbatch::model::{Chain, Tree, builtin};
use screwbatch::{Error, Result};

/// One of Pinocchio's kernels: the median nanoseconds per call over rounds of 1000 calls.
#[derive(Clone, Debug)]
pub struct Figure {
    pub kernel: Workload,
    pub ns_per_call: f64,
    pub calls: u64,
    /// How Pinocchio was compiled, as the binary says.
    pub build: String,
    /// Its model's sizes, as the binary says them: on a tree, `nv`, its links' frames
    /// (`bodies`), all its frames (`frames`: links, joints, fixed joints, the universe) and its
    /// `leaves`.
    pub nq: usize,
    pub nv: Option<usize>,
    pub bodies: Option<usize>,
    pub frames: Option<usize>,
    pub leaves: Option<usize>,
}

/// The error of the flag, naming the binary.
fn flag(bin: &Path) -> impl Fn(String) -> Error + '_ {
    move |message| Error::Usage(format!("--compare-pinocchio {}: {message}", bin.display()))
}

/// Runs `bin` on the robot (`robot`: a built-in's name, written to a temporary URDF, or a file)
/// and the chain's tip, for `seconds` per kernel, and reads its figures.
pub fn run(bin: &Path, robot: &str, chain: &Chain, seconds: f64) -> Result<Vec<Figure>> {
    let figures = invoke(bin, robot, &[chain.tip_link(), &seconds.to_string()])?;
    for f in &figures {
        if f.nq != chain.dof() {
            return Err(flag(bin)(format!(
                "its model of '{}' has {} coordinates, the chain to '{}' {}",
                chain.name(),
                f.nq,
                chain.tip_link(),
                chain.dof()
            )));
        }
    }
    Ok(figures)
}

/// Runs `bin` on the whole tree (`bin URDF --tree BASE SECONDS`) and reads its figures. Its
/// model must have the tree's velocities, and one more for each of the tree's mimic joints
/// (which Pinocchio's model, built without mimic support, moves as joints of their own). The
/// `--native` build times chains only: it is refused before it runs.
pub fn run_tree(bin: &Path, robot: &str, tree: &Tree, seconds: f64) -> Result<Vec<Figure>> {
    refuse_native(bin)?;
    let figures = invoke(bin, robot, &["--tree", tree.base().name(), &seconds.to_string()])?;
    let nv = tree.nv() + mimic_joints(tree);
    for f in &figures {
        if f.nv != Some(nv) {
            let theirs = f.nv.map_or("no nv".to_string(), |n| format!("nv {n}"));
            return Err(flag(bin)(format!(
                "its model of '{}' has {theirs}, the tree {} and {} mimic joints (is it the tree build, `BIN URDF --tree BASE`?)",
                tree.name(),
                tree.nv(),
                mimic_joints(tree)
            )));
        }
    }
    Ok(figures)
}

/// The tree's mimic joints, each a velocity of its own in Pinocchio's model.
pub fn mimic_joints(tree: &Tree) -> usize {
    tree.joints().iter().filter(|j| j.mimic.is_some()).count()
}

/// The `--native` build (`build.sh --native`: a script that runs `export_model.py`), which
/// writes and times a chain's reduced model only, is refused for a tree by name.
pub fn refuse_native(bin: &Path) -> Result<()> {
    use std::io::Read;
    let mut head = Vec::new();
    if let Ok(file) = std::fs::File::open(bin) {
        let _ = file.take(4096).read_to_end(&mut head);
    }
    let head = String::from_utf8_lossy(&head);
    if head.starts_with("#!") && (head.contains("build.sh --native") || head.contains("export_model.py")) {
        return Err(flag(bin)(
            "it is the --native build (benches/pinocchio/build.sh --native), which times chains only; \
             build the default one (build.sh PYTHON OUT) to time a whole tree"
                .into(),
        ));
    }
    Ok(())
}

/// Runs `bin URDF ARGS…` and reads its JSON lines.
fn invoke(bin: &Path, robot: &str, args: &[&str]) -> Result<Vec<Figure>> {
    let flag = flag(bin);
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
        .args(args)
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
        let size = |name: &str| v.get(name).and_then(|x| x.as_u64()).map(|x| x as usize);
        let kernel = Workload::parse(field("kernel")?.as_str().unwrap_or(""))?;
        let nq = field("nq")?.as_u64().unwrap_or(0) as usize;
        let ns_per_call = field("ns_per_call")?.as_f64().filter(|x| *x > 0.0);
        let ns_per_call = ns_per_call.ok_or_else(|| flag(format!("no positive time in {line}")))?;
        let calls = field("calls")?.as_u64().unwrap_or(0);
        let build = v.get("build").and_then(|b| b.as_str()).unwrap_or("unknown build").to_string();
        figures.push(Figure {
            kernel,
            ns_per_call,
            calls,
            build,
            nq,
            nv: size("nv"),
            bodies: size("bodies"),
            frames: size("frames"),
            leaves: size("leaves"),
        });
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

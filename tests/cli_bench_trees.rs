//! `screwbatch bench` on a whole tree: its workloads and backends, what it refuses, and
//! `--compare-pinocchio` with a stand-in for benches/pinocchio's binary (`BIN URDF --tree BASE
//! SECONDS`). Small batches and short budgets: no release build, no Pinocchio.

use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::Command;

fn screwbatch(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_screwbatch")).args(args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

const SOLO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/urdf/solo12.urdf");

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// An executable shell script in `dir`.
fn script(dir: &Path, name: &str, body: &str) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    path
}

#[test]
fn bench_runs_the_whole_tree_on_every_backend() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("bench.json");
    // No --kernels: the tree's five, the chain's left out; the GPU among the default backends,
    // where an adapter opens (lavapipe here; without one, the CPU's alone, with a warning).
    let (ok, out, err) = screwbatch(&[
        "bench",
        "--robot",
        SOLO,
        "--base",
        "free",
        "--sizes",
        "7,20",
        "--seconds",
        "0.001",
        "--json",
        s(&json),
    ]);
    assert!(ok, "{err}");
    assert!(err.contains("workspace, bodies and ik are a chain's: left out"), "{err}");
    assert!(out.contains("nq 19, nv 18, 17 links, 4 leaves"), "{out}");
    assert!(out.contains("Jacobians (6 x 18) of the 4 leaves (FL_FOOT, FR_FOOT, HL_FOOT, HR_FOOT)"), "{out}");
    let records: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let gpu = !err.contains("measuring the CPU only");
    let backends: &[&str] = if gpu { &["cpu-ref", "cpu", "gpu"] } else { &["cpu-ref", "cpu"] };
    assert_eq!(records.len(), 5 * backends.len() * 2, "{out}");
    for kernel in ["fk", "jacobian", "rnea", "crba", "aba"] {
        for &backend in backends {
            for batch in [7, 20] {
                let r = records
                    .iter()
                    .find(|r| r["kernel"] == kernel && r["backend"] == backend && r["batch"] == batch)
                    .unwrap_or_else(|| panic!("no record for {kernel} {backend} {batch}"));
                assert!(r["throughput_per_s"].as_f64().unwrap() > 0.0, "{r}");
                let adapter = r["adapter"].as_str().unwrap();
                // The reference on one thread, as Pinocchio's figures are taken.
                if backend == "cpu-ref" {
                    assert_eq!(adapter, "cpu-ref (f64 reference, 1 thread)", "{r}");
                    assert_eq!(r["precision"], "f64", "{r}");
                }
                // The fast path's frame poses in f32, whatever runs the rest.
                if backend == "cpu" && kernel == "fk" {
                    assert_eq!(r["precision"], "f32", "{r}");
                }
                // The GPU's tree kernels, in f32 by default.
                if backend == "gpu" {
                    assert!(adapter.starts_with("gpu (f32, "), "{r}");
                    assert_eq!(r["precision"], "f32", "{r}");
                }
                // Into kept batches beside end to end, but on the reference; no resident form.
                match backend {
                    "cpu-ref" => assert!(r.get("reused_throughput_per_s").is_none(), "{r}"),
                    _ => assert!(r["reused_throughput_per_s"].as_f64().unwrap() > 0.0, "{r}"),
                }
                assert!(r["kernel_median_s"].is_null(), "{r}");
            }
        }
    }
}

#[test]
fn bench_refuses_what_a_tree_lacks() {
    for (args, want) in [
        (
            vec!["--base", "free", "--kernels", "fk,ik"],
            "--kernels ik: a chain's workload, and 'solo' is a whole tree (--base free)",
        ),
        (vec!["--kernels", "workspace"], "(several leaves and no --tip)"),
    ] {
        let mut all = vec!["bench", "--robot", SOLO, "--sizes", "3", "--seconds", "0.001"];
        all.extend(args);
        let (ok, _, err) = screwbatch(&all);
        assert!(!ok && err.contains(want), "{all:?}: {err}");
    }
    // The chain path is as it was: a fixed base and a tip.
    let (ok, out, err) = screwbatch(&[
        "bench",
        "--robot",
        SOLO,
        "--tip",
        "FL_FOOT",
        "--kernels",
        "fk",
        "--backends",
        "cpu",
        "--sizes",
        "3",
        "--seconds",
        "0.001",
    ]);
    assert!(ok && out.contains("robot solo (3 joints)"), "{out}{err}");
}

#[test]
fn bench_puts_pinocchio_beside_the_tree() {
    let dir = tempfile::tempdir().unwrap();
    // The stand-in checks its arguments: the URDF, --tree free and the seconds.
    let fake = script(
        dir.path(),
        "pinbench",
        r#"grep -q FL_HAA "$1" && [ "$2" = --tree ] && [ "$3" = free ] && [ "$4" = 0.2 ] || { echo "bad arguments: $*" >&2; exit 3; }
m='"nq": 19, "nv": 18, "base": "free", "bodies": 17, "frames": 35, "leaves": 4, "build": "Pinocchio stand-in"'
echo "{\"kernel\": \"fk\", \"ns_per_call\": 1000.0, \"calls\": 1000, $m}"
echo "{\"kernel\": \"crba\", \"ns_per_call\": 2000.0, \"calls\": 1000, $m}""#,
    );
    let json = dir.path().join("bench.json");
    let base =
        ["bench", "--robot", SOLO, "--base", "free", "--kernels", "fk,crba", "--backends", "cpu-ref,cpu"];
    let mut args = base.to_vec();
    args.extend(["--sizes", "5", "--seconds", "0.001", "--json", s(&json), "--compare-pinocchio", s(&fake)]);
    let (ok, out, err) = screwbatch(&args);
    assert!(ok, "{err}");
    assert!(out.contains("Pinocchio's model: nq 19, nv 18, 17 links, 35 frames"), "{out}");
    assert!(out.contains("cpu-ref: best/s (x)") && out.contains("1.000e6"), "{out}");
    let records: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let theirs = records.iter().find(|r| r["kernel"] == "crba" && r["backend"] == "pinocchio").unwrap();
    assert!((theirs["throughput_per_s"].as_f64().unwrap() - 5e5).abs() < 1e-3, "{theirs}");

    // Another model (a chain's figures), and the --native build, which times chains only.
    let chain = script(
        dir.path(),
        "chain",
        r#"echo '{"kernel": "fk", "ns_per_call": 250.0, "calls": 1000, "nq": 3}'"#,
    );
    let native = script(dir.path(), "native", "# (built by benches/pinocchio/build.sh --native)\nexit 9");
    for (bin, want) in
        [(chain, "has no nv, the tree 18 and 0 mimic joints"), (native, "it is the --native build")]
    {
        let mut args = base.to_vec();
        args.extend(["--sizes", "2", "--seconds", "0.001", "--compare-pinocchio", s(&bin)]);
        let (ok, _, err) = screwbatch(&args);
        assert!(!ok && err.contains("--compare-pinocchio") && err.contains(want), "{err}");
    }
}

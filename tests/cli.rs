//! The command line as a user calls it: `info` and `fk`, their files and their errors.

mod common;

use std::path::Path;
use std::process::Command;

use common::npy::raw_npy;
use screwbatch::io::npy;

fn screwbatch(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_screwbatch")).args(args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Each of `lines` (with its newlines) is in `text`, whole.
fn has_lines(text: &str, lines: &[&str]) {
    for line in lines {
        assert!(text.contains(line), "{line:?} in {text}");
    }
}

#[test]
fn info_text_and_json() {
    let (ok, text, _) = screwbatch(&["info", "--robot", "panda"]);
    assert!(ok);
    assert!(text.contains("7 joints") && text.contains("panda_joint4") && text.contains("-3.0718"), "{text}");
    // Joints and screws are numbered from 1, as in the text; rounding residue prints as 0.
    has_lines(
        &text,
        &[
            "\n  1  panda_joint1             revolute     -2.8973    2.8973\n",
            "\n  7    0.0000   0.0000  -1.0000   0.0000   0.0880   0.0000\n",
            "\n  2    0.7071  -0.7071   0.0000   0.4193   0.4193   0.0880\n",
            "\n    0.7071  -0.7071   0.0000   0.0000\n",
        ],
    );
    assert!(!text.contains("-0.0000"), "{text}");
    // To the right finger: a mimic joint on the chain, driven by a coordinate off it.
    let (ok, text, _) = screwbatch(&["info", "--robot", "panda", "--tip", "panda_rightfinger"]);
    assert!(ok);
    has_lines(
        &text,
        &[
            "\n  8  panda_finger_joint1      prismatic     0.0000    0.0400\n",
            "\nmimic joints on the chain (θ = multiplier · q + offset):\n",
            "\n  panda_finger_joint2      follows panda_finger_joint1 (#8) × 1 + 0, limits [0.0000, 0.0400]\n",
            "\n  panda_leftfinger         0.0150 kg, through panda_finger_joint1 is #8\n",
        ],
    );
    let (ok, json, _) = screwbatch(&["info", "--robot", "ur5e", "--json"]);
    assert!(ok);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["dof"], 6);
    assert_eq!(v["joints"][1]["name"], "shoulder_lift_joint");
    assert_eq!(v["space_screws"].as_array().unwrap().len(), 6);
    let (ok, list, _) = screwbatch(&["info", "--list"]);
    assert!(ok && list.contains("iiwa14"));
}

/// What the loader tolerates in a file is said on stderr, by the file's name.
#[test]
fn info_warns_of_what_the_loader_tolerated() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("ghost.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="ghost"><link name="a"/><link name="b"/>
          <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
            <limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="nowhere"/></joint>
        </robot>"#,
    )
    .unwrap();
    let (ok, text, err) = screwbatch(&["info", "--robot", s(&urdf)]);
    assert!(ok && text.contains("1 joints"), "{err}");
    assert!(err.contains(&format!("warning: {}: ", urdf.display())) && err.contains("'nowhere'"), "{err}");
}

#[test]
fn info_on_a_urdf_file_with_tip() {
    let path = common::shared("robots/panda.urdf");
    let (ok, text, _) = screwbatch(&["info", "--robot", s(&path), "--tip", "panda_link8"]);
    assert!(ok, "{text}");
    assert!(text.contains("tip 'panda_link8'"));
    // Without a tip, a file with several leaves is its whole tree.
    let (ok, text, err) = screwbatch(&["info", "--robot", s(&path)]);
    assert!(ok && text.starts_with("robot panda: the whole tree on a fixed base"), "{err}");
    assert!(text.contains("leaves: panda_leftfinger, panda_rightfinger"), "{text}");
    // A command of one end effector names the leaves to choose from.
    let dir = tempfile::tempdir().unwrap();
    let q = dir.path().join("q.npy");
    npy::write(&q, &[1, 8], &[0.0; 8]).unwrap();
    let out = dir.path().join("p.npy");
    let (ok, _, err) = screwbatch(&["fk", "--robot", s(&path), "--q", s(&q), "--out", s(&out)]);
    assert!(!ok && err.contains("--tip") && err.contains("panda_leftfinger"), "{err}");
    assert!(!out.exists());
}

#[test]
fn fk_writes_poses_and_jacobians_cpu_and_gpu() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = common::Rng::fresh("cli_fk");
    let chain = screwbatch::model::load("panda", None).unwrap();
    let n = 77;
    let q: Vec<f64> = (0..n).flat_map(|_| rng.configuration(&chain)).collect();
    let qp = dir.path().join("q.npy");
    npy::write(&qp, &[n, 7], &q).unwrap();
    let mut results = Vec::new();
    for backend in ["cpu-ref", "cpu", "gpu"] {
        if backend == "gpu" && common::gpu::context().is_none() {
            continue;
        }
        let (poses, jac) =
            (dir.path().join(format!("p_{backend}.npy")), dir.path().join(format!("j_{backend}.npy")));
        let (ok, _, err) = screwbatch(&[
            "fk",
            "--robot",
            "panda",
            "--q",
            s(&qp),
            "--out",
            s(&poses),
            "--jacobian",
            "body",
            "--jacobian-out",
            s(&jac),
            "--backend",
            backend,
            "--fallback",
        ]);
        assert!(ok, "{backend}: {err}");
        let p = npy::read(&poses).unwrap();
        let j = npy::read(&jac).unwrap();
        assert_eq!(p.shape, vec![n, 4, 4]);
        assert_eq!(j.shape, vec![n, 6, 7]);
        results.push((p, j));
    }
    let (p, j) = &results[0];
    // Row 5's pose and Jacobian against the library.
    let h = screwbatch::kinematics::fk_space(&chain, &q[35..42]).to_matrix();
    for r in 0..4 {
        for c in 0..4 {
            assert!((p.data[5 * 16 + r * 4 + c] - h[(r, c)]).abs() < 1e-15);
        }
    }
    let jb = screwbatch::kinematics::jacobian(&chain, &q[35..42], screwbatch::Frame::Body);
    assert!((j.data[5 * 42 + 3 * 7 + 2] - jb[(3, 2)]).abs() < 1e-15, "rows (ω, v), row-major");
    for (pf, jf) in &results[1..] {
        assert!(common::max_abs_diff(&pf.data, &p.data) < 5e-6);
        assert!(common::max_abs_diff(&jf.data, &j.data) < 1e-5);
    }
    assert!(results.len() >= 2, "the fast CPU path ran");
}

#[test]
fn fk_errors_name_the_input_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("poses.npy");
    let run = |q: &Path, extra: &[&str]| {
        let mut args = vec!["fk", "--robot", "panda", "--q", s(q), "--out", s(&out)];
        args.extend_from_slice(extra);
        screwbatch(&args)
    };
    let wrong = dir.path().join("wrong.npy");
    npy::write(&wrong, &[3, 6], &[0.0; 18]).unwrap();
    let (ok, _, err) = run(&wrong, &[]);
    assert!(!ok && err.contains("wrong.npy") && err.contains("7 joints"), "{err}");

    let mut q: Vec<f64> = [0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0].repeat(4);
    q[2 * 7 + 5] = f64::NAN;
    let nan = dir.path().join("nan.npy");
    npy::write(&nan, &[4, 7], &q).unwrap();
    let (ok, _, err) = run(&nan, &[]);
    assert!(!ok && err.contains("row 2") && err.contains("panda_joint6"), "{err}");

    let zeros = dir.path().join("zeros.npy");
    npy::write(&zeros, &[2, 7], &[0.0; 14]).unwrap();
    let (ok, _, err) = run(&zeros, &[]);
    assert!(!ok && err.contains("row 0") && err.contains("panda_joint4") && err.contains("limits"), "{err}");
    assert!(err.contains("pass --ignore-limits"), "the CLI names the flag that allows it: {err}");
    let (ok, _, err) = run(&zeros, &["--ignore-limits"]);
    assert!(ok, "{err}");
    std::fs::remove_file(&out).unwrap();

    let (ok, _, err) = run(&dir.path().join("missing.npy"), &[]);
    assert!(!ok && err.contains("missing.npy"), "{err}");
    let (ok, _, err) = screwbatch(&["fk", "--robot", "nosuch", "--q", s(&zeros), "--out", s(&out)]);
    assert!(!ok && err.contains("nosuch"), "{err}");
    assert!(!out.exists(), "a failed run left an output file");
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(leftovers.len(), 3, "no temporary files left behind: {leftovers:?}");
}

#[test]
fn fk_reads_float32_and_refuses_other_dtypes() {
    use npyz::WriterBuilder;
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, dtype: &str| {
        let path = dir.path().join(name);
        let mut f = std::fs::File::create(&path).unwrap();
        let shape = [1u64, 7];
        if dtype == "f4" {
            let mut w =
                npyz::WriteOptions::new().default_dtype().shape(&shape).writer(&mut f).begin_nd().unwrap();
            w.extend([0.1f32, 0.2, 0.3, -1.0, 0.5, 1.0, 0.0]).unwrap();
            w.finish().unwrap();
        } else {
            let mut w =
                npyz::WriteOptions::new().default_dtype().shape(&shape).writer(&mut f).begin_nd().unwrap();
            w.extend([0i64, 0, 0, -1, 0, 1, 0]).unwrap();
            w.finish().unwrap();
        }
        path
    };
    let out = dir.path().join("p.npy");
    let (ok, _, err) = screwbatch(&["fk", "--q", s(&write("f.npy", "f4")), "--out", s(&out)]);
    assert!(ok, "{err}");
    let (ok, _, err) = screwbatch(&["fk", "--q", s(&write("i.npy", "i8")), "--out", s(&out)]);
    assert!(!ok && err.contains("i.npy") && err.contains("float64"), "{err}");
}

#[test]
fn bench_quick_writes_every_kernel_and_backend() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("bench.json");
    let png = dir.path().join("bench.png");
    let gpu = common::gpu::context().is_some();
    let backends = if gpu { "cpu-ref,cpu,gpu" } else { "cpu-ref,cpu" };
    let (ok, out, err) = screwbatch(&[
        "bench",
        "--quick",
        "--sizes",
        "100,130",
        "--seconds",
        "0.01",
        "--kernels",
        "fk,jacobian,workspace,rnea,crba,aba,bodies,ik",
        "--backends",
        backends,
        "--ik-seeds",
        "3",
        "--fallback",
        "--json",
        s(&json),
        "--plot",
        s(&png),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("machine:"), "{out}");
    let records: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(std::fs::read(&png).unwrap().len() > 1000, "the plot is drawn");
    let mut fastest = (f64::INFINITY, 0);
    for kernel in ["fk", "jacobian", "workspace", "rnea", "crba", "aba", "bodies", "ik"] {
        for backend in backends.split(',') {
            for batch in [100, 130] {
                let r = records
                    .iter()
                    .find(|r| r["kernel"] == kernel && r["backend"] == backend && r["batch"] == batch)
                    .unwrap_or_else(|| panic!("no record for {kernel} {backend} {batch}"));
                assert!(r["median_s"].as_f64().unwrap() > 0.0);
                assert!(r["throughput_per_s"].as_f64().unwrap() > 0.0);
                assert!(r["adapter"].is_string());
                // Each figure the median of 3 to 50 timed runs (as many as the budget buys), and
                // each throughput the batch's items over its median: a body's 100 steps each for
                // `bodies`, a target for `ik`, a configuration for the rest.
                let repeats = r["repeats"].as_u64().unwrap();
                assert!((3..=50).contains(&repeats), "{kernel} {backend}: {repeats} repeats");
                let median = r["median_s"].as_f64().unwrap();
                fastest = if median < fastest.0 { (median, repeats) } else { fastest };
                let items = batch as f64 * if kernel == "bodies" { 100.0 } else { 1.0 };
                for (rate, time) in [
                    ("throughput_per_s", "median_s"),
                    ("kernel_throughput_per_s", "kernel_median_s"),
                    ("reused_throughput_per_s", "reused_median_s"),
                    ("submit_wait_throughput_per_s", "submit_wait_median_s"),
                ] {
                    if let (Some(x), Some(t)) = (r[rate].as_f64(), r[time].as_f64()) {
                        assert!(
                            (x * t - items).abs() <= 1e-9 * items,
                            "{kernel} {backend}: {rate} {x} × {t} s"
                        );
                    }
                }
                // Kernel-only times: the GPU's resident batches (the workspace study's
                // dispatches by lavapipe's timestamp queries), and the fast path's FK and
                // Jacobian into a reused buffer.
                let gpu_kernel = backend == "gpu";
                if gpu_kernel || (backend == "cpu" && ["fk", "jacobian"].contains(&kernel)) {
                    assert!(r["kernel_median_s"].as_f64().unwrap() > 0.0, "{kernel} {backend}");
                }
                // Beside the timestamps, the same resident runs timed from the host: on the
                // GPU's resident batches only (the study's are its dispatches, the fast path's
                // the call itself).
                let resident_gpu = gpu_kernel && kernel != "workspace";
                let wait = r.get("submit_wait_median_s").and_then(|w| w.as_f64());
                assert_eq!(wait.is_some(), resident_gpu, "{kernel} {backend}: {r}");
                assert!(wait.is_none_or(|w| w > 0.0), "{kernel} {backend}: {r}");
                // The timestamps time the GPU's part of each of those submit-and-waits.
                if r["kernel_timer"] == "timestamp-query" && resident_gpu {
                    let k = r["kernel_median_s"].as_f64().unwrap();
                    assert!(k < wait.unwrap(), "{kernel} {backend}: kernel {k} s, submit-and-wait {wait:?}");
                }
                // End to end into kept batches, where the backend writes them directly: the
                // fast path's and the GPU's kinematics and dynamics.
                let direct = ["cpu", "gpu"].contains(&backend)
                    && ["fk", "jacobian", "rnea", "crba", "aba"].contains(&kernel);
                let reused = r.get("reused_throughput_per_s").and_then(|x| x.as_f64());
                assert_eq!(reused.is_some(), direct, "{kernel} {backend}: {r}");
                assert!(reused.is_none_or(|x| x > 0.0), "{kernel} {backend}: {r}");
                assert_eq!(r.get("seeds").and_then(|x| x.as_u64()), (kernel == "ik").then_some(3), "{r}");
            }
        }
    }
    // The table shows each record: its median in ms, its throughput, and the ratio to the
    // reference's throughput on the same kernel and batch (end to end, then kernel-only), to the
    // digits printed.
    let table = bench_table(&out, "kernel    backend");
    assert_eq!(table.len(), records.len(), "{out}");
    let record = |kernel: &str, backend: &str, batch: &str| {
        let batch: u64 = batch.parse().unwrap();
        records
            .iter()
            .find(|r| r["kernel"] == kernel && r["backend"] == backend && r["batch"] == batch)
            .unwrap_or_else(|| panic!("no record for the row {kernel} {backend} {batch}"))
    };
    for row in &table {
        let r = record(row[0], row[1], row[2]);
        let ms: f64 = row[3].strip_suffix("ms").unwrap().parse().unwrap();
        assert!((ms - r["median_s"].as_f64().unwrap() * 1e3).abs() <= 5e-4 + 1e-9, "{row:?}: {r}");
        // The rates, to the four digits printed, or "-" where the record has none.
        for (column, field) in [
            (4, "throughput_per_s"),
            (6, "reused_throughput_per_s"),
            (7, "kernel_throughput_per_s"),
            (9, "submit_wait_throughput_per_s"),
        ] {
            match r[field].as_f64() {
                Some(x) => assert!(close_to_digits(row[column], x, 4), "{row:?} column {column}: {r}"),
                None => assert_eq!(row[column], "-", "{row:?} column {column}"),
            }
        }
        let reference = record(row[0], "cpu-ref", row[2]);
        for (column, field) in [(5, "throughput_per_s"), (8, "kernel_throughput_per_s")] {
            match (r[field].as_f64(), row[1]) {
                (Some(x), "cpu" | "gpu") => {
                    let ratio: f64 = row[column].strip_suffix('x').unwrap().parse().unwrap();
                    let want = x / reference["throughput_per_s"].as_f64().unwrap();
                    assert!((ratio - want).abs() <= 0.05 + 1e-9, "{row:?}: {ratio} against {want}");
                }
                _ => assert_eq!(row[column], "-", "{row:?}"),
            }
        }
    }
    // The fastest figure (tens of microseconds a run) had room in its 10 ms for more than the
    // three runs every figure gets; the slowest ones stop at three.
    assert!(
        fastest.0 < 1e-3 && fastest.1 > 3,
        "the fastest figure, {} s, ran {} times",
        fastest.0,
        fastest.1
    );
}

/// The rows of one of bench's tables: the lines after its header (the line that starts with
/// `header`) up to the first blank line, split at whitespace.
fn bench_table<'a>(out: &'a str, header: &str) -> Vec<Vec<&'a str>> {
    let mut lines = out.lines().skip_while(|l| !l.starts_with(header));
    assert!(lines.next().is_some(), "no table headed {header:?} in {out}");
    lines.take_while(|l| !l.trim().is_empty()).map(|l| l.split_whitespace().collect()).collect()
}

/// Whether `printed` (as `{:.3e}` prints) is `x` to `digits` significant digits.
fn close_to_digits(printed: &str, x: f64, digits: i32) -> bool {
    let p: f64 = printed.parse().unwrap();
    (p - x).abs() <= 0.5 * 10f64.powi(x.abs().log10().floor() as i32 - digits + 1) * (1.0 + 1e-9)
}

/// `bench --compare-pinocchio BIN` with a stand-in for benches/pinocchio's binary (a script
/// that checks its arguments and prints figures in its format): the figures reach the table, the
/// JSON (one flat record per size) and the plot; a model of other coordinates, a failing
/// binary and a missing one are refused, naming the flag.
#[test]
fn bench_puts_pinocchio_beside_ours() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let script = |name: &str, body: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
        path
    };
    // The URDF it is given exists and is the Panda's, the tip is the chain's, and its seconds
    // per kernel are at least 0.2 (asked for 0.01).
    let fake = script(
        "pinbench",
        r#"grep -q panda_joint7 "$1" && [ "$2" = panda_hand ] && [ "$3" = 0.2 ] || { echo "bad arguments: $*" >&2; exit 3; }
echo '{"kernel": "fk", "ns_per_call": 250.0, "calls": 1000, "nq": 7, "build": "Pinocchio stand-in"}'
echo '{"kernel": "crba", "ns_per_call": 400.0, "calls": 1000, "nq": 7, "build": "Pinocchio stand-in"}'"#,
    );
    let json = dir.path().join("bench.json");
    let png = dir.path().join("bench.png");
    let base =
        ["bench", "--kernels", "fk,crba", "--backends", "cpu", "--sizes", "100,300", "--seconds", "0.01"];
    let mut args = base.to_vec();
    args.extend(["--json", s(&json), "--plot", s(&png), "--compare-pinocchio", s(&fake)]);
    let (ok, out, err) = screwbatch(&args);
    assert!(ok, "{err}");
    assert!(out.contains("Pinocchio stand-in") && out.contains("250.0") && out.contains("4.000e6"), "{out}");
    assert!(out.contains("cpu kept: best/s"), "{out}");
    let records: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for (kernel, per_s) in [("fk", 4e6), ("crba", 2.5e6)] {
        for batch in [100, 300] {
            let r = records
                .iter()
                .find(|r| r["kernel"] == kernel && r["backend"] == "pinocchio" && r["batch"] == batch)
                .unwrap_or_else(|| panic!("no pinocchio record for {kernel} {batch}"));
            assert!(r["adapter"].as_str().unwrap().contains("Pinocchio stand-in"), "{r}");
            let got = r["throughput_per_s"].as_f64().unwrap();
            assert!((got - per_s).abs() < 1e-6 * per_s, "{kernel} {batch}: {got}");
        }
    }
    // Beside each of its figures, our best of each kind, and how many times theirs.
    let compare = bench_table(&out, "kernel         ns/call");
    assert_eq!(compare.iter().map(|row| row[0]).collect::<Vec<_>>(), ["fk", "crba"], "{out}");
    for (row, theirs) in compare.iter().zip([4e6, 2.5e6]) {
        let ours = |field: &str| {
            let kind = records.iter().filter(|r| r["kernel"] == row[0] && r["backend"] == "cpu");
            kind.map(|r| r[field].as_f64().unwrap()).fold(0.0, f64::max)
        };
        for (at, field) in [(3, "throughput_per_s"), (5, "reused_throughput_per_s")] {
            let best = ours(field);
            assert!(close_to_digits(row[at], best, 4), "{row:?}: {field} {best}");
            let times: f64 = row[at + 1].trim_matches(['(', ')', 'x']).parse().unwrap();
            assert!(
                (times - best / theirs).abs() <= 0.05 + 1e-9,
                "{row:?}: {times} against {}",
                best / theirs
            );
        }
        assert_eq!(row[7], "-", "no GPU was measured: {row:?}");
    }
    // Ours carry the end-to-end time into kept batches beside the allocating one.
    for kernel in ["fk", "crba"] {
        let r = records.iter().find(|r| r["kernel"] == kernel && r["backend"] == "cpu").unwrap();
        assert!(r["reused_throughput_per_s"].as_f64().is_some_and(|x| x > 0.0), "{r}");
    }
    assert!(std::fs::read(&png).unwrap().len() > 1000);

    let other = script("other", r#"echo '{"kernel": "fk", "ns_per_call": 250.0, "calls": 1000, "nq": 9}'"#);
    let failing = script("failing", "echo 'no such frame' >&2; exit 1");
    let missing = dir.path().join("missing");
    for (bin, says) in
        [(&other, "9 coordinates"), (&failing, "no such frame"), (&missing, "could not run it")]
    {
        let mut args = base.to_vec();
        args.extend(["--compare-pinocchio", s(bin)]);
        let (ok, _, err) = screwbatch(&args);
        assert!(!ok && err.contains("--compare-pinocchio") && err.contains(says), "{}: {err}", bin.display());
    }
    for (flag, says) in [("--sizes", "give 1 to 100000000"), ("--ik-seeds", "give 1 to 4294967296")] {
        let mut args = base.to_vec();
        args.extend([flag, "0"]);
        let (ok, _, err) = screwbatch(&args);
        assert!(!ok && err.contains(flag) && err.contains(says), "{flag} 0: {err}");
    }
}

#[test]
fn dynamics_files_round_trip_and_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = common::Rng::fresh("cli_dynamics");
    let chain = screwbatch::model::load("panda", None).unwrap();
    let n = 65;
    let q: Vec<f64> = (0..n).flat_map(|_| rng.configuration(&chain)).collect();
    let qd: Vec<f64> = (0..n * 7).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let qdd: Vec<f64> = (0..n * 7).map(|_| rng.uniform(-3.0, 3.0)).collect();
    let path = |name: &str| dir.path().join(name);
    npy::write(&path("q.npy"), &[n, 7], &q).unwrap();
    npy::write(&path("qd.npy"), &[n, 7], &qd).unwrap();
    npy::write(&path("qdd.npy"), &[n, 7], &qdd).unwrap();
    let backends: &[&str] =
        if common::gpu::context().is_some() { &["cpu-ref", "cpu", "gpu"] } else { &["cpu-ref", "cpu"] };
    for backend in backends {
        let run = |args: &[&str]| {
            let mut all = vec!["dynamics", "--robot", "panda", "--backend", backend, "--fallback"];
            all.extend_from_slice(args);
            let (ok, _, err) = screwbatch(&all);
            assert!(ok, "{backend}: {err}");
        };
        let (qp, qdp, qddp, taup) = (path("q.npy"), path("qd.npy"), path("qdd.npy"), path("tau.npy"));
        run(&["--algo", "rnea", "--q", s(&qp), "--qd", s(&qdp), "--qdd", s(&qddp), "--out", s(&taup)]);
        let tau = npy::read(&taup).unwrap();
        assert_eq!(tau.shape, vec![n, 7]);
        let back = path("back.npy");
        run(&["--algo", "aba", "--q", s(&qp), "--qd", s(&qdp), "--tau", s(&taup), "--out", s(&back)]);
        let back = npy::read(&back).unwrap();
        // The files are float64, so every backend computes in f64 (the fast path by the
        // reference, the GPU by its f64 kernels): q̈ comes back to rounding (1e-13 measured).
        let tol = 1e-8;
        let err = common::max_abs_diff(&back.data, &qdd);
        assert!(err < tol, "{backend}: aba(rnea(q̈)) − q̈ = {err}");
        let m = path("m.npy");
        run(&["--algo", "crba", "--q", s(&qp), "--out", s(&m)]);
        assert_eq!(npy::read(&m).unwrap().shape, vec![n, 7, 7]);
        // Without gravity and at rest, nothing needs holding.
        let still = path("still.npy");
        run(&["--algo", "rnea", "--q", s(&qp), "--gravity", "0 0 0", "--out", s(&still)]);
        assert!(npy::read(&still).unwrap().data.iter().all(|t| t.abs() < 1e-5));
        // The files hold the library's dynamics in f64, under a gravity with three different
        // components, to rounding (5e-14 N·m and 3e-15 kg m² measured, on the GPU).
        let held = path("held.npy");
        run(&[
            "--algo",
            "rnea",
            "--q",
            s(&qp),
            "--qd",
            s(&qdp),
            "--gravity",
            "1.5, -2 -9.81",
            "--out",
            s(&held),
        ]);
        let held = npy::read(&held).unwrap().data;
        let m = npy::read(&m).unwrap().data;
        let model = screwbatch::dynamics::Model::new(&chain);
        let g = nalgebra::Vector3::new(1.5, -2.0, -9.81);
        let (tol_tau, tol_m) = (1e-9, 1e-12);
        for i in 0..n {
            let (qi, qdi) = (&q[7 * i..7 * i + 7], &qd[7 * i..7 * i + 7]);
            let want = screwbatch::dynamics::rnea(&model, qi, qdi, &[0.0; 7], &g);
            let err = common::max_abs_diff(&held[7 * i..7 * i + 7], want.as_slice());
            assert!(err < tol_tau, "{backend}: rnea row {i}: {err:e}");
            let want = screwbatch::dynamics::crba(&model, qi);
            let err = common::max_abs_diff(&m[49 * i..49 * i + 49], want.transpose().as_slice());
            assert!(err < tol_m, "{backend}: crba row {i}: {err:e}");
        }
    }
    // Errors name the file, the row and the joint; nothing is written.
    let mut bad = qd.clone();
    bad[7 * 3 + 5] = f64::INFINITY;
    npy::write(&path("bad.npy"), &[n, 7], &bad).unwrap();
    let out = path("never.npy");
    let (ok, _, err) = screwbatch(&[
        "dynamics",
        "--algo",
        "rnea",
        "--q",
        s(&path("q.npy")),
        "--qd",
        s(&path("bad.npy")),
        "--out",
        s(&out),
    ]);
    assert!(!ok && err.contains("bad.npy") && err.contains("row 3") && err.contains("panda_joint6"), "{err}");
    npy::write(&path("short.npy"), &[n, 6], &vec![0.0; n * 6]).unwrap();
    let (ok, _, err) = screwbatch(&[
        "dynamics",
        "--algo",
        "aba",
        "--q",
        s(&path("q.npy")),
        "--tau",
        s(&path("short.npy")),
        "--out",
        s(&out),
    ]);
    assert!(!ok && err.contains("short.npy"), "{err}");
    let (ok, _, err) = screwbatch(&[
        "dynamics",
        "--algo",
        "rnea",
        "--q",
        s(&path("q.npy")),
        "--tau",
        s(&path("qd.npy")),
        "--out",
        s(&out),
    ]);
    assert!(!ok && err.contains("--tau"), "{err}");
    let (ok, _, err) = screwbatch(&[
        "dynamics",
        "--algo",
        "crba",
        "--q",
        s(&path("q.npy")),
        "--gravity",
        "0 -9.81",
        "--out",
        s(&out),
    ]);
    assert!(!ok && err.contains("--gravity"), "{err}");
    assert!(!out.exists());
}

#[test]
fn dynamics_under_a_contact_stream_accelerations_and_multipliers() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name);
    let mut rng = common::Rng::fresh("cli_constrained");
    let chain = screwbatch::model::load("panda", None).unwrap();
    let n = 20;
    let q: Vec<f64> = (0..n).flat_map(|_| rng.configuration(&chain)).collect();
    let qd: Vec<f64> = (0..n * 7).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let tau: Vec<f64> = (0..n * 7).map(|_| rng.uniform(-5.0, 5.0)).collect();
    let z: Vec<f64> = (0..n * 12).map(|_| rng.uniform(-1.0, 1.0)).collect();
    for (name, data, shape) in [("q", &q, [n, 7]), ("qd", &qd, [n, 7]), ("tau", &tau, [n, 7])] {
        npy::write(&path(&format!("{name}.npy")), &shape, data).unwrap();
    }
    npy::write(&path("z.npy"), &[n, 2, 6], &z).unwrap();
    npy::write(&path("table.npy"), &[1, 1, 6], &[0.0, 0.0, 0.0, 0.0, 0.0, 1.0]).unwrap();
    let (qp, qdp, taup, zp) = (path("q.npy"), path("qd.npy"), path("tau.npy"), path("z.npy"));
    let (out, lambda) = (path("qdd.npy"), path("lambda.npy"));
    let run = |z: &Path, extra: &[&str]| {
        let mut all =
            vec!["dynamics", "--robot", "panda", "--algo", "constrained-aba", "--q", s(&qp), "--qd"];
        all.extend([s(&qdp), "--tau", s(&taup), "--constraint", s(z), "--out", s(&out)]);
        all.extend_from_slice(extra);
        screwbatch(&all)
    };
    // Blocks of 7 rows, one contact per row: the library's reference, row for row.
    let (ok, _, err) = run(&zp, &["--lambda-out", s(&lambda), "--block-rows", "7"]);
    assert!(ok, "{err}");
    let robot = screwbatch::batch::Robot::new(&chain, &screwbatch::Backend::Reference).unwrap();
    let joints = |x: &Vec<f64>| screwbatch::batch::Joints::new(x.clone(), 7).unwrap();
    let g = nalgebra::Vector3::new(0.0, 0.0, -9.81);
    let bases = screwbatch::batch::WrenchBases::new(z.clone(), 2).unwrap();
    let (want_qdd, want_lambda) =
        robot.constrained_aba(&joints(&q), &joints(&qd), &joints(&tau), &bases, &g).unwrap();
    let (got_qdd, got_lambda) = (npy::read(&out).unwrap(), npy::read(&lambda).unwrap());
    assert_eq!((got_qdd.shape.clone(), got_lambda.shape.clone()), (vec![n, 7], vec![n, 2]));
    assert_eq!(got_qdd.data, want_qdd.into_vec());
    assert_eq!(got_lambda.data, want_lambda.into_vec());
    // One contact for every row; λ is not asked for, and not written.
    std::fs::remove_file(&lambda).unwrap();
    let (ok, _, err) = run(&path("table.npy"), &[]);
    assert!(ok && !lambda.exists(), "{err}");
    // Errors name the file and its row, and leave nothing behind.
    let never = path("never.npy");
    let fails = |z: &Path, extra: &[&str]| {
        let mut all = vec!["dynamics", "--robot", "panda", "--algo", "constrained-aba", "--q", s(&qp)];
        all.extend([
            "--constraint",
            s(z),
            "--out",
            s(&never),
            "--lambda-out",
            s(&lambda),
            "--block-rows",
            "7",
        ]);
        all.extend_from_slice(extra);
        let (ok, _, err) = screwbatch(&all);
        assert!(!ok && !never.exists() && !lambda.exists(), "{err}");
        err
    };
    let mut bad = z.clone();
    bad[12 * 13 + 8] = f64::NAN;
    npy::write(&path("nan.npy"), &[n, 2, 6], &bad).unwrap();
    let err = fails(&path("nan.npy"), &[]);
    assert!(err.contains("nan.npy: row 13, wrench 1, entry 2: NaN is not finite"), "{err}");
    let mut twice = z.clone();
    let (first, second) = twice[12 * 11..12 * 12].split_at_mut(6);
    second.copy_from_slice(first);
    npy::write(&path("twice.npy"), &[n, 2, 6], &twice).unwrap();
    let err = fails(&path("twice.npy"), &[]);
    assert!(err.contains("twice.npy: row 11: ") && err.contains("singular"), "{err}");
    npy::write(&path("flat.npy"), &[n, 12], &z).unwrap();
    assert!(fails(&path("flat.npy"), &[]).contains("expected (N, k, 6)"));
    npy::write(&path("three.npy"), &[3, 2, 6], &z[..36]).unwrap();
    assert!(fails(&path("three.npy"), &[]).contains("3 contacts, but the configurations have 20"));
    assert!(fails(&zp, &["--qdd", s(&qdp)]).contains("--qdd does not apply"));
    // The contact belongs to constrained-aba, and constrained-aba needs one.
    let (ok, _, err) =
        screwbatch(&["dynamics", "--algo", "aba", "--q", s(&qp), "--constraint", s(&zp), "--out", s(&never)]);
    assert!(!ok && err.contains("--constraint applies to --algo constrained-aba"), "{err}");
    let (ok, _, err) =
        screwbatch(&["dynamics", "--algo", "constrained-aba", "--q", s(&qp), "--out", s(&never)]);
    assert!(!ok && err.contains("give --constraint Z.npy"), "{err}");
    assert!(!never.exists());
}

#[test]
fn bodies_with_springs_and_dampers_report_their_energy_balance() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut all =
            vec!["bodies", "--bodies", "37", "--steps", "500", "--dt", "0.0005", "--gravity", "0 0 -9.81"];
        all.extend_from_slice(extra);
        all.extend(["--out", s(&out)]);
        let (ok, text, err) = screwbatch(&all);
        assert!(ok, "{err}");
        assert!(text.contains("networks: 37 (37 bodies) × 500 steps"), "{text}");
        for plot in ["energy_balance.png", "balance_residual.png"] {
            assert!(std::fs::metadata(out.join(plot)).unwrap().len() > 1000, "{plot}");
        }
        read_summary(&out)
    };
    // Springs alone keep the energy to the integrator's error, second order in ω Δt: at 0.5 ms,
    // measured 2.2e-5 of the energy at worst without dampers and 2.8e-4 with them (5.4e-3 at
    // 2 ms, the lightest random bodies turning fastest on the 2 N·m/rad spring).
    let kept = run("springs", &["--spring", "2 100"]);
    assert!(kept["balance_residual_max"].as_f64().unwrap() < 2e-4, "{kept}");
    assert_eq!(kept["dissipated_median_j"].as_f64().unwrap(), 0.0);
    assert_eq!(kept["spring"], serde_json::json!([2.0, 100.0]));
    // With dampers, energy goes into them and the balance still holds.
    let damped = run("damped", &["--spring", "2 100", "--damper", "0.5,5"]);
    let (start, end) =
        (damped["energy_start_median_j"].as_f64().unwrap(), damped["energy_end_median_j"].as_f64().unwrap());
    assert!(end < start && damped["dissipated_median_j"].as_f64().unwrap() > 0.0, "{damped}");
    assert!(damped["balance_residual_max"].as_f64().unwrap() < 2e-3, "{damped}");
    // Bad values are named, and nothing is written.
    let never = dir.path().join("never");
    for (flag, value) in [("--spring", "2"), ("--damper", "-1 1"), ("--spring", "1 nan")] {
        let (ok, _, err) = screwbatch(&["bodies", "--bodies", "3", flag, value, "--out", s(&never)]);
        assert!(!ok && err.contains(flag), "{flag} {value}: {err}");
    }
    assert!(!never.exists());
}

#[test]
fn bodies_run_the_networks_of_a_file_as_the_library_does() {
    use screwbatch::dynamics::network::{NetworkSteps, simulate_batch};
    let dir = tempfile::tempdir().unwrap();
    // Two networks: two bodies on a coupled spring, one held by a spring to a supervisor that
    // turns (it does work); a damped body on a spring to a fixed frame, under gravity.
    let text = r#"[
      {"bodies": [
         {"name": "a", "mass": 2, "com": [0.01, 0, 0], "inertia": [0.02, 0.03, 0.04],
          "pose": [0, 0, 0.5, 1, 0, 0, 0], "twist": [0, 0, 1, 0.1, 0, 0]},
         {"name": "b", "mass": 1, "inertia": [[0.01, 0.001, 0], [0.001, 0.02, 0], [0, 0, 0.03]],
          "pose": [0.3, 0, 0.5, 0.7071067811865476, 0, 0, 0.7071067811865476]}],
       "springs": [
         {"a": "a", "b": {"body": "b", "offset": [-0.3, 0, 0, 1, 0, 0, 0]}, "k_rot": 3, "k_trans": 50, "k_coupling": [[0, 1, 0], [1, 0, 0], [0, 0, 0]]},
         {"a": "b", "b": "supervisor", "k_trans": 20}],
       "supervisor": {"pose": [0.3, 0, 0.5, 1, 0, 0, 0], "twist": [0, 0, 0.5, 0.1, 0, 0]}},
      {"bodies": [{"name": "c", "mass": 0.5, "inertia": [0.001, 0.001, 0.002], "twist": [1, 0, 0, 0, 0, 0]}],
       "springs": [{"a": "c", "b": {"fixed": [0, 0, 0.1, 1, 0, 0, 0]}, "k_rot": 1, "k_trans": 30}],
       "dampers": [{"body": "c", "c_rot": 0.01, "c_trans": 0.5}],
       "gravity": [0, 0, -9.81]}
    ]"#;
    let file = dir.path().join("net.json");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("out");
    let (ok, said, err) =
        screwbatch(&["bodies", "--network", s(&file), "--steps", "2000", "--dt", "0.0005", "--out", s(&out)]);
    assert!(ok, "{err}");
    assert!(said.contains("networks: 2 (3 bodies) × 2000 steps"), "{said}");
    let summary = read_summary(&out);
    assert_eq!((summary["networks"].as_u64(), summary["bodies"].as_u64()), (Some(2), Some(3)), "{summary}");
    assert_eq!(summary["network"].as_str(), Some(s(&file)));
    // The same numbers as the library's run of the parsed file.
    let networks = screwbatch::io::network::networks_from_str(text, "net.json").unwrap();
    let runs = simulate_batch(&networks, &NetworkSteps { dt: 0.0005, steps: 2000, record_every: 0 }).unwrap();
    let median = |mut x: Vec<f64>| {
        x.sort_by(f64::total_cmp);
        x[x.len() / 2]
    };
    let last = |k: usize| {
        runs.iter()
            .map(|r| *r.balances.last().unwrap())
            .map(|b| [b.total(), b.dissipated, b.work][k])
            .collect()
    };
    for (key, k) in [("energy_end_median_j", 0), ("dissipated_median_j", 1), ("work_median_j", 2)] {
        assert_eq!(summary[key].as_f64().unwrap(), median(last(k)), "{key}");
    }
    // The turning supervisor does work, the damper takes energy, and the balance holds.
    assert!(
        runs[0].balances.last().unwrap().work.abs() > 1e-6
            && runs[1].balances.last().unwrap().dissipated > 0.0
    );
    assert!(summary["balance_residual_max"].as_f64().unwrap() < 1e-4, "{summary}");
    // Bad files are named by their entry, and nothing is written.
    let never = dir.path().join("never");
    for (bad, want) in [
        (
            r#"{"bodies": [{"name": "a", "mass": 1, "inertia": [1, 1, 1], "pose": [0, 0, 0, 0.9, 0, 0, 0]}]}"#,
            "bodies[0] ('a').pose: its quaternion",
        ),
        (
            r#"{"bodies": [{"name": "a", "mass": 1, "inertia": [1, 1, 1]}], "springs": [{"a": "a", "b": "lid"}]}"#,
            "springs[0].b: no body named 'lid'",
        ),
        (
            r#"{"bodies": [{"name": "a", "mass": 1, "inertia": [1, 1, 1], "colour": "red"}]}"#,
            "unknown field `colour`",
        ),
        (r#"{"bodies": [{"name": "a", "mass": -1, "inertia": [1, 1, 1]}]}"#, "bodies[0] ('a')"),
        (
            r#"[{"bodies": [{"name": "a", "mass": 1, "inertia": [1, 1, 1]}], "dampers": [{"body": "a"}]}]"#,
            "networks[0].dampers[0]: give c_rot and c_trans",
        ),
        (
            r#"{"bodies": [{"name": "a", "mass": 1, "inertia": [1, 1, 1]}, {"name": "a", "mass": 1, "inertia": [1, 1, 1]}]}"#,
            "the name 'a' is taken",
        ),
        ("[]", "an empty array"),
        (
            r#"{"bodies": [{"name": "a", "mass": 1, "inertia": [1, 1, 1]}], "springs": [{"a": "a", "b": {"bdy": "a"}}]}"#,
            "springs[0].b: {\"bdy\":\"a\"} is not an end",
        ),
    ] {
        std::fs::write(&file, bad).unwrap();
        let (ok, _, err) =
            screwbatch(&["bodies", "--network", s(&file), "--steps", "10", "--out", s(&never)]);
        assert!(!ok && err.contains("net.json") && err.contains(want), "{bad}: {err}");
    }
    // The file's networks carry their own gravity; the folder never replaces the file.
    let (ok, _, err) =
        screwbatch(&["bodies", "--network", s(&file), "--gravity", "0 0 -1", "--out", s(&never)]);
    assert!(!ok && err.contains("--gravity"), "{err}");
    assert!(!never.exists());
    std::fs::write(out.join("net.json"), text).unwrap();
    let (ok, _, err) = screwbatch(&["bodies", "--network", s(&out.join("net.json")), "--out", s(&out)]);
    assert!(!ok && err.contains("holds the --network file"), "{err}");
    assert!(out.join("net.json").exists());
}

#[test]
fn ipc_runs_a_batch_and_says_it_stayed_passive() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ipc");
    let (ok, text, err) = screwbatch(&[
        "ipc",
        "--robot",
        "panda",
        "--batch",
        "3",
        "--steps",
        "400",
        "--dt",
        "0.002",
        "--offset",
        "0.03 0 -0.02",
        "--sweep",
        "damping=10..40",
        "--out",
        s(&out),
    ]);
    assert!(ok, "{err}");
    assert!(text.contains("passive: every item (3 of 3)"), "{text}");
    let summary = read_summary(&out);
    assert_eq!(summary["all_passive"], true);
    let items = summary["items"].as_array().unwrap();
    let damping: Vec<f64> = items.iter().map(|i| i["gains"][4].as_f64().unwrap()).collect();
    assert_eq!(damping, vec![10.0, 25.0, 40.0]);
    for i in items {
        // The offset stores energy; the dampers take some of it, and none is made.
        assert!(
            i["energy_start_j"].as_f64().unwrap() > 0.0 && i["dissipated_j"].as_f64().unwrap() > 0.0,
            "{i}"
        );
        assert!(i["energy_end_j"].as_f64().unwrap() < i["energy_start_j"].as_f64().unwrap(), "{i}");
    }
    let (energy, tips) =
        (npy::read(&out.join("energy.npy")).unwrap(), npy::read(&out.join("tips.npy")).unwrap());
    let records = npy::read(&out.join("time.npy")).unwrap().shape[0];
    assert_eq!((energy.shape.clone(), tips.shape.clone()), (vec![records, 3, 5], vec![records, 3, 1, 3]));
    assert!(std::fs::metadata(out.join("energy.png")).unwrap().len() > 1000);
    assert!(std::fs::metadata(out.join("tips.png")).unwrap().len() > 1000);
    // Bad input is named, and nothing is written.
    let never = dir.path().join("never");
    for (flag, value, named) in [
        ("--sweep", "stiffness=1..2", "--sweep"),
        ("--tips", "no_such_link", "no_such_link"),
        ("--offset", "1 2", "--offset"),
    ] {
        let (ok, _, err) =
            screwbatch(&["ipc", "--batch", "2", "--steps", "5", flag, value, "--out", s(&never)]);
        assert!(!ok && err.contains(named), "{flag} {value}: {err}");
    }
    let (ok, _, err) =
        screwbatch(&["ipc", "--batch", "2", "--steps", "5", "--mass", "0", "--out", s(&never)]);
    assert!(!ok && err.contains("mass"), "{err}");
    assert!(!never.exists());
}

#[test]
fn bodies_summary_plot_and_demo() {
    let dir = tempfile::tempdir().unwrap();
    let backends: &[&str] =
        if common::gpu::context().is_some() { &["cpu-ref", "cpu", "gpu"] } else { &["cpu-ref", "cpu"] };
    for backend in backends {
        let out = dir.path().join(format!("bodies-{backend}"));
        let (ok, text, err) = screwbatch(&[
            "bodies",
            "--bodies",
            "130",
            "--steps",
            "400",
            "--dt",
            "0.001",
            "--backend",
            backend,
            "--fallback",
            "--out",
            s(&out),
        ]);
        assert!(ok, "{err}");
        assert!(text.contains("body-steps/s"), "{text}");
        let summary = read_summary(&out);
        let integrators = summary["integrators"].as_array().unwrap();
        assert_eq!(integrators.len(), 3);
        for i in integrators {
            // The rate is every body's steps over the wall time.
            let (rate, wall) = (i["body_steps_per_s"].as_f64().unwrap(), i["wall_s"].as_f64().unwrap());
            assert!(wall > 0.0 && (rate * wall / (130.0 * 400.0) - 1.0).abs() < 1e-9, "{i}");
            assert!(i["energy_drift_max"].as_f64().unwrap().is_finite());
        }
        // The midpoint scheme keeps the energy best.
        let drift = |name: &str| {
            integrators.iter().find(|i| i["integrator"] == name).unwrap()["energy_drift_max"]
                .as_f64()
                .unwrap()
        };
        assert!(drift("midpoint") < drift("lie-euler"), "{summary}");
        assert!(std::fs::metadata(out.join("energy_error.png")).unwrap().len() > 1000);
    }
    let demo = dir.path().join("dzh");
    let (ok, text, err) =
        screwbatch(&["bodies", "--demo", "dzhanibekov", "--backend", "cpu", "--out", s(&demo)]);
    assert!(ok, "{err}");
    assert!(text.contains("changed sign 4 times in 20.0 s"), "{text}");
    let summary = read_summary(&demo);
    // Euler's equations for J = diag(1, 2, 3) from ω = (0.01, 5, 0.01) have the period
    // T = 4 K(k) / √((J3 − J2)(L² − 2E J1) / (J1 J2 J3)) = 10.05 s (k² = 0.999992; Landau and
    // Lifshitz §37): ω2 changes sign at about T/4, 3T/4, 5T/4 and 7T/4 (2.5 to 17.6 s), four
    // times in the demo's 20 s, the nearest crossing 2.4 s from either end.
    assert_eq!(summary["sign_changes_of_omega2"], 4, "{summary}");
    assert_eq!(summary["moments"], serde_json::json!([1.0, 2.0, 3.0]));
    assert!(demo.join("dzhanibekov.png").exists());
    let (ok, _, err) =
        screwbatch(&["bodies", "--integrator", "euler", "--backend", "cpu", "--out", s(&demo)]);
    assert!(!ok && err.contains("lie-euler"), "{err}");
    let (ok, _, err) = screwbatch(&["bodies", "--dt", "0", "--backend", "cpu", "--out", s(&demo)]);
    assert!(!ok && err.contains("--dt 0: the time step"), "the library's dt is the CLI's --dt: {err}");
    let (ok, _, err) =
        screwbatch(&["workspace", "--voxel", "0", "--backend", "cpu", "--samples", "10", "--out", s(&demo)]);
    assert!(!ok && err.contains("--voxel 0: the voxel size"), "{err}");
    // Bodies from a file: mass, com, J_com (xx yy zz xy xz yz), R, p, ω, v.
    let row = |mass: f64, jxx: f64| -> Vec<f64> {
        let mut r = vec![mass, 0.01, -0.03, 0.02, jxx, 0.02, 0.03, 0.002, -0.001, 0.003];
        r.extend([
            0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.1, 0.2, 0.3, 0.5, 2.0, 0.1, 0.4, 0.3, -0.2,
        ]);
        r
    };
    let input = dir.path().join("bodies.npy");
    npy::write(&input, &[2, 28], &[row(1.0, 0.015), row(2.0, 0.025)].concat()).unwrap();
    let out = dir.path().join("from-file");
    let (ok, _, err) = screwbatch(&[
        "bodies",
        "--input",
        s(&input),
        "--steps",
        "100",
        "--integrator",
        "lie-euler",
        "--gravity",
        "0.5 -1 -9.81",
        "--backend",
        "cpu-ref",
        "--out",
        s(&out),
    ]);
    assert!(ok, "{err}");
    let summary = read_summary(&out);
    assert_eq!(summary["bodies"], 2);
    // The file's bodies, each number in its column: their drifts are the library's on the same
    // bodies, to rounding.
    use screwbatch::dynamics::rigid::{self, BodyState, Integrator, Steps};
    use screwbatch::lie::{Pose, SpatialInertia, Twist};
    let v = |x: f64, y: f64, z: f64| nalgebra::Vector3::new(x, y, z);
    let j = |jxx: f64| nalgebra::Matrix3::new(jxx, 0.002, -0.001, 0.002, 0.02, 0.003, -0.001, 0.003, 0.03);
    let rz = nalgebra::Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let bodies: Vec<SpatialInertia> = [(1.0, 0.015), (2.0, 0.025)]
        .map(|(m, jxx)| SpatialInertia::new(m, v(0.01, -0.03, 0.02), j(jxx)).unwrap())
        .into();
    let state = BodyState {
        pose: Pose::new(rz, v(0.1, 0.2, 0.3)),
        twist: Twist::new(v(0.5, 2.0, 0.1), v(0.4, 0.3, -0.2)),
    };
    let g = v(0.5, -1.0, -9.81);
    let steps = Steps { integrator: Integrator::LieEuler, dt: 1e-3, steps: 100, record_every: 0 };
    let (finals, _) = rigid::simulate_batch(&bodies, &[state; 2], &[], &g, &steps).unwrap();
    let (e, n): (Vec<f64>, Vec<f64>) =
        bodies.iter().zip(&finals).map(|(b, s1)| rigid::drift(b, &state, s1, &g)).unzip();
    let got = &summary["integrators"][0];
    for (key, want) in [("energy_drift_max", e[0].max(e[1])), ("momentum_drift_max", n[0].max(n[1]))] {
        let x = got[key].as_f64().unwrap();
        assert!(want > 1e-12 && (x / want - 1.0).abs() < 1e-9, "{key}: {x:e}, the library's {want:e}");
    }
    // J_xx = 0.1 breaks the triangle inequality with 0.02 and 0.03: row 1 is named.
    npy::write(&input, &[2, 28], &[row(1.0, 0.015), row(2.0, 0.1)].concat()).unwrap();
    let (ok, _, err) = screwbatch(&["bodies", "--input", s(&input), "--backend", "cpu", "--out", s(&out)]);
    assert!(!ok && err.contains("row 1") && err.contains("triangle"), "{err}");
}

#[test]
fn ik_solves_files_of_targets_on_cpu_and_gpu() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = common::Rng::fresh("cli_ik");
    let chain = screwbatch::model::load("panda", None).unwrap();
    let n = 70;
    let poses: Vec<f64> = (0..n)
        .flat_map(|_| {
            let m = screwbatch::kinematics::fk_space(&chain, &rng.configuration(&chain)).to_matrix();
            m.transpose().iter().copied().collect::<Vec<_>>()
        })
        .collect();
    let t = dir.path().join("targets.npy");
    npy::write(&t, &[n, 4, 4], &poses).unwrap();
    let mut runs = vec![
        (vec!["--backend", "cpu-ref"], 1e-10, 1e-10),
        (vec!["--backend", "cpu"], 1e-5, 1e-4),
        (vec!["--backend", "cpu", "--refine"], 1e-10, 1e-10),
    ];
    if common::gpu::context().is_some() {
        runs.push((vec!["--backend", "gpu", "--fallback"], 1e-5, 1e-4));
        runs.push((vec!["--backend", "gpu", "--fallback", "--refine"], 1e-10, 1e-10));
    }
    for (extra, tol_p, tol_r) in runs {
        let (sol, status) = (dir.path().join("sol.npy"), dir.path().join("status.npy"));
        let mut args = vec![
            "ik",
            "--robot",
            "panda",
            "--targets",
            s(&t),
            "--seeds",
            "16",
            "--out",
            s(&sol),
            "--status-out",
            s(&status),
        ];
        args.extend(extra.iter());
        let (ok, text, err) = screwbatch(&args);
        assert!(ok, "{extra:?}: {err}");
        assert!(text.contains("targets reached"), "{text}");
        let q = npy::read(&sol).unwrap();
        let st = npy::read(&status).unwrap();
        assert_eq!((q.shape.clone(), st.shape.clone()), (vec![n, 7], vec![n, 3]));
        for i in 0..n {
            if st.data[3 * i] == 1.0 {
                let target = screwbatch::lie::Pose::from_matrix(&nalgebra::Matrix4::from_row_slice(
                    &poses[16 * i..16 * i + 16],
                ));
                let e = screwbatch::kinematics::ik::pose_error(
                    &screwbatch::kinematics::fk_space(&chain, &q.data[7 * i..7 * i + 7]),
                    &target,
                );
                let (p, r) = (e.fixed_rows::<3>(3).norm(), e.fixed_rows::<3>(0).norm());
                assert!(p <= tol_p && r <= tol_r, "{extra:?} target {i}: {e}");
                // The status holds the errors of the solution written, in its columns: within
                // the f64 check's view of an f32 solve (the batched API's own 1e-6).
                let (sp, sr) = (st.data[3 * i + 1], st.data[3 * i + 2]);
                assert!(
                    (sp - p).abs() <= 1e-6 && (sr - r).abs() <= 1e-6,
                    "{extra:?} target {i}: {sp:e} {sr:e}"
                );
            }
        }
        let reached = (0..n).filter(|i| st.data[3 * i] == 1.0).count();
        assert!(reached >= n - 1, "{extra:?}: {reached}/{n}");
    }
    // --seed draws other seeds, the same ones each time: the 7-joint arm lands elsewhere on its
    // self-motion.
    let seeded = |seed: &str| {
        let sol = dir.path().join(format!("seeded-{seed}.npy"));
        let (ok, _, err) = screwbatch(&[
            "ik",
            "--robot",
            "panda",
            "--targets",
            s(&t),
            "--seeds",
            "4",
            "--seed",
            seed,
            "--backend",
            "cpu-ref",
            "--out",
            s(&sol),
        ]);
        assert!(ok, "{err}");
        npy::read(&sol).unwrap().data
    };
    let (a, b) = (seeded("3"), seeded("3"));
    assert_eq!(a, b);
    assert!(common::max_abs_diff(&a, &seeded("0")) > 0.1);
    // The targets stream in blocks (--block-rows): each target keeps the seeds of its index in
    // the file, so blocks of 3 (70 = 23 · 3 + 1) give the one block's solutions, bit for bit.
    let blocked = dir.path().join("blocked.npy");
    let args = ["ik", "--targets", s(&t), "--seeds", "4", "--seed", "3", "--backend", "cpu-ref"];
    let (ok, _, err) = screwbatch(&[&args[..], &["--block-rows", "3", "--out", s(&blocked)]].concat());
    assert!(ok, "{err}");
    assert_eq!(npy::read(&blocked).unwrap().data, a);
    // A target 3 m out of reach: not converged, and its errors, in their columns, are those of
    // the solution written (metres apart from radians).
    let mut far = poses[..16].to_vec();
    far[3] += 3.0;
    npy::write(&t, &[1, 4, 4], &far).unwrap();
    let (sol, status) = (dir.path().join("far.npy"), dir.path().join("far-status.npy"));
    let args = ["ik", "--targets", s(&t), "--seeds", "4", "--backend", "cpu-ref", "--out", s(&sol)];
    let (ok, text, err) = screwbatch(&[&args[..], &["--status-out", s(&status)]].concat());
    assert!(ok && text.contains("0/1 targets reached"), "{text} {err}");
    let (q, st) = (npy::read(&sol).unwrap().data, npy::read(&status).unwrap().data);
    let target = screwbatch::lie::Pose::from_matrix(&nalgebra::Matrix4::from_row_slice(&far));
    let e = screwbatch::kinematics::ik::pose_error(&screwbatch::kinematics::fk_space(&chain, &q), &target);
    let (p, r) = (e.fixed_rows::<3>(3).norm(), e.fixed_rows::<3>(0).norm());
    assert!(p > 1.5 && (p - r).abs() > 0.1, "{e}");
    assert!(st[0] == 0.0 && (st[1] - p).abs() < 1e-9 && (st[2] - r).abs() < 1e-9, "{st:?}: {p} m, {r} rad");
    // A status file that cannot be written: refused by its path, and no solutions file is left.
    let (out, missing) = (dir.path().join("never.npy"), dir.path().join("no-such-dir/status.npy"));
    let (ok, _, err) = screwbatch(&[&args[..7], &["--out", s(&out), "--status-out", s(&missing)]].concat());
    assert!(!ok && err.contains("no-such-dir"), "{err}");
    assert!(!out.exists());
    // A target that is not a rigid transform is named.
    let mut bad = poses.clone();
    bad[16 * 5] = 2.0;
    npy::write(&t, &[n, 4, 4], &bad).unwrap();
    let (ok, _, err) = screwbatch(&["ik", "--targets", s(&t), "--out", s(&out)]);
    assert!(!ok && err.contains("pose 5") && err.contains("rotation"), "{err}");
    // Other shapes are refused by their shape, even where the numbers would fill whole poses.
    for shape in [[n, 16].as_slice(), &[4, 3, 4], &[4, 4, 3]] {
        let len = shape.iter().product();
        npy::write(&t, shape, &poses[..len]).unwrap();
        let (ok, _, err) = screwbatch(&["ik", "--targets", s(&t), "--out", s(&out)]);
        assert!(!ok && err.contains("expected (N, 4, 4)"), "{shape:?}: {err}");
    }
    assert!(!out.exists());
}

#[test]
fn redundancy_writes_its_study() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("red");
    let run = |backend: &str, out: &std::path::Path| {
        screwbatch(&[
            "redundancy",
            "--robot",
            "panda",
            "--target-q",
            "0 -0.5 0 -2.0 0 1.6 0.8",
            "--seeds",
            "300",
            "--backend",
            backend,
            "--out",
            s(out),
        ])
    };
    let (ok, text, err) = run("cpu", &out);
    assert!(ok, "{err}");
    assert!(text.contains("branch"), "{text}");
    // The reference solves the same seeds and finds the self-motion too.
    let (ok, text_ref, err) = run("cpu-ref", &dir.path().join("red-ref"));
    assert!(ok && text_ref.contains("branch"), "{err}");
    let summary = read_summary(&out);
    assert!(summary["branches"].as_u64().unwrap() >= 1);
    let range = summary["arm_angle_range_rad"].as_array().unwrap();
    assert!(range[1].as_f64().unwrap() > range[0].as_f64().unwrap());
    for key in
        ["manipulability_best", "manipulability_worst", "joint_limit_margin_range_rad", "samples_columns"]
    {
        assert!(!summary[key].is_null(), "{key}");
    }
    let samples = npy::read(&out.join("samples.npy")).unwrap();
    assert_eq!(samples.shape[1], summary["samples_columns"].as_array().unwrap().len());
    for png in ["joints_vs_arm_angle.png", "dexterity_vs_arm_angle.png", "resolution_vs_arm_angle.png"] {
        assert!(std::fs::metadata(out.join(png)).unwrap().len() > 1000, "{png}");
    }
    // A target given as a pose, "x y z qw qx qy qz" (a configuration's tip, all seven numbers
    // distinct): the study's target is the one given, to the printed digits, and the
    // self-motion is found there.
    let chain = screwbatch::model::load("panda", None).unwrap();
    let h = screwbatch::kinematics::fk_space(&chain, &[0.4, -0.5, 0.3, -2.0, 0.2, 1.3, 0.8]);
    let quat = nalgebra::UnitQuaternion::from_matrix(&h.r);
    let pose = [h.p.x, h.p.y, h.p.z, quat.w, quat.i, quat.j, quat.k];
    assert!(
        pose.iter().all(|x| x.abs() > 0.01) && (h.p.x - h.p.y).abs() * (h.p.y - h.p.z).abs() > 1e-4,
        "{pose:?}"
    );
    let text: Vec<String> = pose.iter().map(|x| format!("{x:.12}")).collect();
    let by_pose = dir.path().join("red-pose");
    let (ok, text, err) = screwbatch(&[
        "redundancy",
        "--robot",
        "panda",
        "--target",
        &text.join(" "),
        "--seeds",
        "300",
        "--backend",
        "cpu",
        "--out",
        s(&by_pose),
    ]);
    assert!(ok && text.contains("branch"), "{err}");
    let summary = read_summary(&by_pose);
    let target = &summary["target"];
    let read = |key: &str| -> Vec<f64> {
        target[key].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
    };
    assert!(common::max_abs_diff(&read("position"), &pose[..3]) < 1e-11, "{target}");
    // q and −q are the same rotation.
    let q = read("quaternion_wxyz");
    let sign = q[0].signum() * quat.w.signum();
    let back: Vec<f64> = q.iter().map(|x| sign * x).collect();
    assert!(common::max_abs_diff(&back, &pose[3..]) < 1e-11, "{target}");
    assert!(summary["branches"].as_u64().unwrap() >= 1);
    // A 6-joint arm has no self-motion; a quaternion must be a unit one.
    let (ok, _, err) =
        screwbatch(&["redundancy", "--robot", "ur5e", "--target-q", "0 0 0 0 0 0", "--out", s(&out)]);
    assert!(!ok && err.contains("more than 6"), "{err}");
    let (ok, _, err) =
        screwbatch(&["redundancy", "--target", "0.5 0 0.5 2 0 0 0", "--out", s(&out), "--backend", "cpu"]);
    assert!(!ok && err.contains("quaternion"), "{err}");
    // Without --backend, where the adapter asked for does not open, the study runs on the CPU
    // and says why.
    let fell = dir.path().join("red-fallback");
    let (ok, _, err) = screwbatch(&[
        "redundancy",
        "--target-q",
        "0 -0.5 0 -2.0 0 1.6 0.8",
        "--seeds",
        "50",
        "--adapter",
        "no-such-adapter",
        "--out",
        s(&fell),
    ]);
    assert!(ok && err.contains("warning: ") && err.contains("'no-such-adapter'"), "{err}");
    assert!(err.contains("running on the CPU"), "{err}");
    let summary = read_summary(&fell);
    assert_eq!(summary["backend"], "cpu");
}

/// Fortran order (NumPy's `q.T`, `q[:, perm]`) and big-endian files read as the same array;
/// their dtype sets the default precision, and any dtype but float32 and float64 is named.
#[test]
fn npy_in_either_order_and_byte_order() {
    let dir = tempfile::tempdir().unwrap();
    let (n, dof) = (3, 7);
    let q: Vec<f64> = (0..n * dof)
        .map(|k| [0.1, 0.2, 0.3, -1.0, 0.5, 1.0, 0.0][k % dof] + 0.01 * (k / dof) as f64)
        .collect();
    let c = dir.path().join("c.npy");
    npy::write(&c, &[n, dof], &q).unwrap();
    let column_major: Vec<f64> =
        (0..dof).flat_map(|j| (0..n).map(move |i| (i, j))).map(|(i, j)| q[i * dof + j]).collect();
    let cases = [
        ("f_le.npy", "<f8", true, column_major.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>()),
        ("c_be.npy", ">f8", false, q.iter().flat_map(|x| x.to_be_bytes()).collect()),
        ("f_be.npy", ">f8", true, column_major.iter().flat_map(|x| x.to_be_bytes()).collect()),
    ];
    let expected = npy::read(&c).unwrap();
    for (name, descr, fortran, payload) in cases {
        let path = dir.path().join(name);
        raw_npy(&path, descr, fortran, &[n as u64, dof as u64], &payload);
        let a = npy::read(&path).unwrap();
        assert_eq!((a.shape.clone(), a.dtype), (vec![n, dof], npy::Dtype::F64), "{name}");
        assert_eq!(a.data, expected.data, "{name}");
        let out = dir.path().join(format!("p_{name}"));
        let (ok, _, err) = screwbatch(&["fk", "--q", s(&path), "--out", s(&out)]);
        assert!(ok, "{name}: {err}");
    }
    let f4 = dir.path().join("be_f4.npy");
    raw_npy(
        &f4,
        ">f4",
        true,
        &[n as u64, dof as u64],
        &column_major.iter().flat_map(|&x| (x as f32).to_be_bytes()).collect::<Vec<u8>>(),
    );
    let a = npy::read(&f4).unwrap();
    assert_eq!(a.dtype, npy::Dtype::F32);
    assert!(a.data.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-7));
    // Three axes in Fortran order (NumPy's `asfortranarray` of poses): element (i, j, k), whose
    // value here is its C index 16i + 4j + k, at i + 2j + 8k.
    let c_order: Vec<f64> = (0..32).map(f64::from).collect();
    let fortran: Vec<f64> = (0..4)
        .flat_map(|k| (0..4).flat_map(move |j| (0..2).map(move |i| f64::from(16 * i + 4 * j + k))))
        .collect();
    let f3 = dir.path().join("f3.npy");
    raw_npy(&f3, "<f8", true, &[2, 4, 4], &fortran.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>());
    let a = npy::read(&f3).unwrap();
    assert_eq!((a.shape, a.data), (vec![2, 4, 4], c_order));
    let half = dir.path().join("half.npy");
    raw_npy(&half, "<f2", false, &[1, 1], &[0, 0]);
    let (ok, _, err) = screwbatch(&["fk", "--q", s(&half), "--out", s(&dir.path().join("x.npy"))]);
    assert!(!ok && err.contains("half.npy") && err.contains("<f2"), "{err}");
}

/// The file commands stream: blocks of any size (one row, sizes that divide nothing, the
/// default of one block) give the same bytes as each other, and the same values as the whole
/// batch through the library; a Fortran-order big-endian input streams as its C twin does; an
/// error in a later block names the row in the file, and leaves no file behind.
#[test]
fn file_commands_stream_in_blocks() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name);
    let mut rng = common::Rng::fresh("cli_stream");
    let chain = screwbatch::model::load("panda", None).unwrap();
    let (n, dof) = (1001, 7);
    let q: Vec<f64> = (0..n).flat_map(|_| rng.configuration(&chain)).collect();
    let qd: Vec<f64> = (0..n * dof).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let qdd: Vec<f64> = (0..n * dof).map(|_| rng.uniform(-3.0, 3.0)).collect();
    npy::write(&path("q.npy"), &[n, dof], &q).unwrap();
    npy::write(&path("qdd.npy"), &[n, dof], &qdd).unwrap();
    // q̇ in Fortran order, big-endian: read a column segment per block.
    let column_major: Vec<u8> =
        (0..dof).flat_map(|j| (0..n).map(move |i| i * dof + j)).flat_map(|k| qd[k].to_be_bytes()).collect();
    raw_npy(&path("qd_f.npy"), ">f8", true, &[n as u64, dof as u64], &column_major);

    let run = |args: &[&str]| {
        let (ok, _, err) = screwbatch(args);
        assert!(ok, "{args:?}: {err}");
    };
    let bytes = |p: &Path| std::fs::read(p).unwrap();
    let mut first: Option<[Vec<u8>; 4]> = None;
    for block in ["1", "7", "333", "1001", "default"] {
        let b = |name: &str| path(&format!("{name}_{block}.npy"));
        let mut extra = vec![];
        if block != "default" {
            extra = vec!["--block-rows", block];
        }
        let with = |mut args: Vec<&str>| {
            args.extend_from_slice(&extra);
            run(&args)
        };
        let (p, j, tau, m) = (b("p"), b("j"), b("tau"), b("m"));
        with(vec![
            "fk",
            "--backend",
            "cpu-ref",
            "--q",
            s(&path("q.npy")),
            "--out",
            s(&p),
            "--jacobian",
            "space",
            "--jacobian-out",
            s(&j),
        ]);
        let (qp, qdp, qddp) = (path("q.npy"), path("qd_f.npy"), path("qdd.npy"));
        with(vec![
            "dynamics",
            "--algo",
            "rnea",
            "--backend",
            "cpu-ref",
            "--q",
            s(&qp),
            "--qd",
            s(&qdp),
            "--qdd",
            s(&qddp),
            "--out",
            s(&tau),
        ]);
        with(vec!["dynamics", "--algo", "crba", "--backend", "cpu-ref", "--q", s(&qp), "--out", s(&m)]);
        let files = [bytes(&p), bytes(&j), bytes(&tau), bytes(&m)];
        match &first {
            None => first = Some(files),
            Some(want) => {
                for (k, (a, w)) in files.iter().zip(want).enumerate() {
                    assert!(a == w, "block {block}: file {k} differs from one row at a time");
                }
            }
        }
    }
    // The same values as the whole batch through the library (the reference, f64).
    let robot = screwbatch::batch::Robot::new(&chain, &screwbatch::batch::Backend::Reference).unwrap();
    let rows = |x: &[f64]| screwbatch::batch::Joints::new(x.to_vec(), dof).unwrap();
    let (poses, jac) = robot.jacobian(&rows(&q), screwbatch::Frame::Space).unwrap();
    assert_eq!(npy::read(&path("p_7.npy")).unwrap().data, poses.as_slice());
    assert_eq!(npy::read(&path("j_7.npy")).unwrap().data, jac.as_slice());
    let g = nalgebra::Vector3::new(0.0, 0.0, -9.81);
    let tau = robot.rnea(&rows(&q), &rows(&qd), &rows(&qdd), &g).unwrap();
    assert_eq!(npy::read(&path("tau_7.npy")).unwrap().data, tau.as_slice());
    assert_eq!(npy::read(&path("m_7.npy")).unwrap().data, robot.crba(&rows(&q)).unwrap().as_slice());

    // A bad value in a later block is named by its row in the file; nothing is left behind.
    let dir2 = tempfile::tempdir().unwrap();
    let mut bad = qd.clone();
    bad[dof * 500 + 3] = f64::NAN;
    let bad_path = dir2.path().join("bad_qd.npy");
    npy::write(&bad_path, &[n, dof], &bad).unwrap();
    let mut q_bad = q.clone();
    q_bad[dof * 998 + 1] = 2e5;
    let q_bad_path = dir2.path().join("far_q.npy");
    npy::write(&q_bad_path, &[n, dof], &q_bad).unwrap();
    let out = dir2.path().join("out.npy");
    let (jout, qp) = (dir2.path().join("j.npy"), path("q.npy"));
    let (ok, _, err) = screwbatch(&[
        "dynamics",
        "--algo",
        "aba",
        "--q",
        s(&qp),
        "--qd",
        s(&bad_path),
        "--out",
        s(&out),
        "--block-rows",
        "64",
    ]);
    assert!(!ok && err.contains("bad_qd.npy: row 500, joint 'panda_joint4'"), "{err}");
    let (ok, _, err) = screwbatch(&[
        "fk",
        "--q",
        s(&q_bad_path),
        "--out",
        s(&out),
        "--jacobian",
        "body",
        "--jacobian-out",
        s(&jout),
        "--block-rows",
        "100",
    ]);
    assert!(
        !ok && err.contains("far_q.npy: row 998, joint 'panda_joint2'") && err.contains("limits"),
        "{err}"
    );
    // Beyond the f32 kernels' range (2e5 rad, past the limits, which are waived): named as the
    // file's row, not the block's, on the fast path in f32.
    for command in [&["fk"][..], &["dynamics", "--algo", "crba"]] {
        let mut args = command.to_vec();
        args.extend(["--q", s(&q_bad_path), "--out", s(&out), "--backend", "cpu", "--precision", "f32"]);
        args.extend(["--ignore-limits", "--block-rows", "100"]);
        let (ok, _, err) = screwbatch(&args);
        assert!(
            !ok && err.contains("far_q.npy: row 998, joint 'panda_joint2'") && err.contains("modulo 2π"),
            "{command:?}: {err}"
        );
    }
    let left: Vec<_> = std::fs::read_dir(dir2.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left.len(), 2, "only the two inputs: {left:?}");
    let (ok, _, err) = screwbatch(&["fk", "--q", s(&qp), "--out", s(&out), "--block-rows", "0"]);
    assert!(!ok && err.contains("--block-rows"), "{err}");
}

/// `--precision` holds on every backend: a float64 input is computed in f64 on the CPU by
/// default (the f32 fast path would be ~1e-7 away), and f32 only when asked for.
#[test]
fn precision_is_what_was_asked_for() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = common::Rng::fresh("cli_precision");
    let chain = screwbatch::model::load("panda", None).unwrap();
    let q: Vec<f64> = (0..50).flat_map(|_| rng.configuration(&chain)).collect();
    let qf = dir.path().join("q.npy");
    npy::write(&qf, &[50, 7], &q).unwrap();
    let run = |backend: &str, extra: &[&str]| {
        let (out, jac) = (dir.path().join("p.npy"), dir.path().join("j.npy"));
        let mut args =
            vec!["fk", "--q", s(&qf), "--out", s(&out), "--jacobian", "body", "--jacobian-out", s(&jac)];
        args.extend_from_slice(&["--backend", backend]);
        args.extend_from_slice(extra);
        let (ok, _, err) = screwbatch(&args);
        assert!(ok, "{err}");
        let (p, j) = (npy::read(&out).unwrap().data, npy::read(&jac).unwrap().data);
        p.into_iter().chain(j).collect::<Vec<f64>>()
    };
    let reference = run("cpu-ref", &[]);
    let diff = |a: &[f64]| common::max_abs_diff(a, &reference);
    assert!(diff(&run("cpu", &[])) < 1e-14, "float64 in, f64 on the CPU by default");
    assert!(diff(&run("cpu", &["--precision", "f64"])) < 1e-14);
    let f32_err = diff(&run("cpu", &["--precision", "f32"]));
    assert!(f32_err > 1e-9 && f32_err < 1e-5, "f32 asked for: {f32_err:e}");
    if common::gpu::context().is_some_and(common::gpu::has_f64) {
        let gpu = diff(&run("gpu", &[]));
        assert!(gpu < 1e-12, "float64 in, f64 on the GPU by default: {gpu:e}");
    }
    // The workspace study's GPU kernel is f32 only: f64 there is refused before any adapter is
    // opened, naming the flag; f64 on the CPU is the reference.
    let out = dir.path().join("ws");
    let (ok, _, err) = small_workspace(&out, &["--backend", "gpu", "--precision", "f64"]);
    assert!(!ok && err.contains("--precision f64") && err.contains("cpu-ref"), "{err}");
    let (ok, text, err) =
        small_workspace(&out, &["--voxel", "0.1", "--backend", "cpu", "--precision", "f64"]);
    assert!(ok && text.contains("f64 reference"), "{text}{err}");
}

/// The corpus' PR2: its gripper's mimic on the chain, FK and Jacobians on every backend agree;
/// its non-physical inertias are warnings in `info` (text and JSON) and, once, in `dynamics`,
/// and errors with `--strict-inertia`.
#[test]
fn real_files_with_mimics_and_odd_inertias() {
    let dir = tempfile::tempdir().unwrap();
    let pr2 = format!("{}/tests/data/urdf/pr2.urdf", env!("CARGO_MANIFEST_DIR"));
    let tip = "r_gripper_l_finger_tip_link";
    let (ok, text, err) = screwbatch(&["info", "--robot", &pr2, "--tip", tip]);
    assert!(ok, "{err}");
    assert!(
        text.contains("r_gripper_l_finger_tip_joint") && text.contains("follows r_gripper_l_finger_joint"),
        "{text}"
    );
    assert!(text.contains("warning: link 'sensor_mount_link'") && text.contains("triangle"), "{text}");
    assert!(text.contains("unlimited: continuous"), "{text}");
    let (ok, json, _) = screwbatch(&["info", "--robot", &pr2, "--tip", tip, "--json"]);
    assert!(ok);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["dof"], 9);
    assert_eq!(v["chain_joints"].as_array().unwrap().len(), 10);
    assert_eq!(v["chain_joints"][9]["mimic"]["joint"], "r_gripper_l_finger_joint");
    assert!(v["inertia_warnings"].as_array().unwrap().iter().any(|w| w["link"] == "sensor_mount_link"));
    // The right finger mimics the left one's joint from off the chain: a branch of the dynamics.
    let branches = v["branches"].as_array().unwrap();
    assert_eq!(branches.len(), 4);
    assert!(branches.iter().any(|b| b["link"] == "r_gripper_r_finger_link"
        && b["joints"][0]["name"] == "r_gripper_r_finger_joint"
        && b["joints"][0]["coordinate"] == 8));
    assert!(text.contains("links off the chain that its coordinates move"), "{text}");
    assert!(
        text.contains("through r_gripper_r_parallel_root_joint follows r_gripper_l_finger_joint (#9) × -1\n"),
        "{text}"
    );

    let chain = screwbatch::model::urdf::chain_from_file(Path::new(&pr2), Some(tip)).unwrap();
    let mut rng = common::Rng::fresh("cli_pr2");
    let q: Vec<f64> = (0..20).flat_map(|_| rng.configuration(&chain)).collect();
    let qf = dir.path().join("q.npy");
    npy::write(&qf, &[20, 9], &q).unwrap();
    let gpu = common::gpu::context().is_some();
    let mut results = Vec::new();
    for backend in ["cpu-ref", "cpu", "gpu"].into_iter().filter(|b| gpu || *b != "gpu") {
        let (out, jac) = (dir.path().join("p.npy"), dir.path().join("j.npy"));
        let (ok, _, err) = screwbatch(&[
            "fk",
            "--robot",
            &pr2,
            "--tip",
            tip,
            "--q",
            s(&qf),
            "--out",
            s(&out),
            "--jacobian",
            "space",
            "--jacobian-out",
            s(&jac),
            "--backend",
            backend,
            "--precision",
            "f32",
        ]);
        assert!(ok, "{backend}: {err}");
        let j = npy::read(&jac).unwrap();
        assert_eq!(j.shape, vec![20, 6, 9]);
        results.push(npy::read(&out).unwrap().data.into_iter().chain(j.data).collect::<Vec<f64>>());
    }
    for r in &results[1..] {
        let d = common::max_abs_diff(r, &results[0]);
        assert!(d < 1e-5, "backends differ by {d:e}");
    }

    let tau = dir.path().join("tau.npy");
    let crba = |extra: &[&str]| {
        let mut args = vec!["dynamics", "--robot", &pr2, "--tip", tip, "--algo", "crba", "--q", s(&qf)];
        args.extend_from_slice(&["--out", s(&tau)]);
        args.extend_from_slice(extra);
        screwbatch(&args)
    };
    let (ok, _, err) = crba(&[]);
    assert!(ok, "{err}");
    assert_eq!(err.matches("sensor_mount_link").count(), 1, "the warning once: {err}");
    assert_eq!(npy::read(&tau).unwrap().shape, vec![20, 9, 9]);
    let (ok, _, err) = crba(&["--strict-inertia"]);
    assert!(!ok && err.contains("strict"), "{err}");
    // Kinematics ignore inertias altogether.
    let (_, _, err) = screwbatch(&["fk", "--robot", &pr2, "--tip", tip, "--q", s(&qf), "--out", s(&tau)]);
    assert!(!err.contains("inertia"), "{err}");
}

/// A machine without a display prints nothing but what we print (Mesa's device-select layer
/// would add `error: XDG_RUNTIME_DIR is invalid ...` per Vulkan instance).
#[test]
fn no_stray_lines_on_a_headless_machine() {
    if common::gpu::context().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let qf = dir.path().join("q.npy");
    npy::write(&qf, &[1, 7], &[0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0]).unwrap();
    for args in [
        vec!["fk", "--q", s(&qf), "--out", s(&dir.path().join("p.npy")), "--backend", "gpu", "--fallback"],
        vec!["info", "--adapters"],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_screwbatch"))
            .args(&args)
            .env_remove("XDG_RUNTIME_DIR")
            .env_remove("WAYLAND_DISPLAY")
            .env_remove("DISPLAY")
            .env_remove("NODEVICE_SELECT")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{err}");
        assert!(err.lines().all(|l| l.starts_with("adapter: ")), "stray lines on stderr: {err}");
    }
}

/// On an adapter without SHADER_F64 (Mesa's GL driver), an explicit `--precision f64` is an error
/// that suggests f32, and the f64 a float64 input asks for runs in f32 and says so.
#[test]
fn f64_on_an_adapter_without_it() {
    let gl = Command::new(env!("CARGO_BIN_EXE_screwbatch"))
        .args(["info", "--adapters"])
        .env("WGPU_BACKEND", "gl")
        .output()
        .unwrap();
    let listing = String::from_utf8_lossy(&gl.stdout);
    if !listing.contains("f64: no") {
        let what = format!("no GL adapter, which lacks SHADER_F64 (WGPU_BACKEND=gl lists: {listing:?})");
        common::gpu::missing(&what, "install libegl-mesa0 and libgl1-mesa-dri for Mesa's GL driver");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let qf = dir.path().join("q.npy");
    npy::write(&qf, &[1, 7], &[0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0]).unwrap();
    let out = dir.path().join("p.npy");
    let run = |extra: &[&str]| {
        let mut args = vec!["fk", "--q", s(&qf), "--out", s(&out), "--backend", "gpu"];
        args.extend_from_slice(extra);
        let o = Command::new(env!("CARGO_BIN_EXE_screwbatch"))
            .args(&args)
            .env("WGPU_BACKEND", "gl")
            .output()
            .unwrap();
        (o.status.success(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let (ok, err) = run(&["--precision", "f64"]);
    assert!(!ok && err.contains("SHADER_F64") && err.contains("--precision f32"), "{err}");
    let (ok, err) = run(&[]);
    assert!(ok && err.contains("lacks SHADER_F64: computing in f32"), "{err}");
    let (ok, err) = run(&["--precision", "f32"]);
    assert!(ok && !err.contains("SHADER_F64"), "{err}");
}

/// The workspace study refines its boundary by default: the summary says how (the uniform-only
/// volume, the rounds, whether it converged), the voxel table has the voxels refinement found;
/// `--no-refine` is the uniform study, whose volume is the refined one's uniform figure.
#[test]
fn workspace_refines_by_default_and_no_refine_is_uniform() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec!["workspace", "--robot", "ur5e", "--samples", "20000", "--voxel", "0.1"];
        args.extend_from_slice(&["--backend", "cpu", "--quiet", "--out", s(&out)]);
        args.extend_from_slice(extra);
        let (ok, text, err) = screwbatch(&args);
        assert!(ok, "{err}");
        let summary = read_summary(&out);
        (text, summary, npy::read(&out.join("voxels.npy")).unwrap())
    };
    let (text, refined, voxels) = run("refined", &[]);
    let r = &refined["refinement"];
    assert!(text.contains("refined in") && text.contains("uniform samples alone"), "{text}");
    assert!(r["rounds"].as_array().is_some_and(|a| !a.is_empty()) && r["converged"].is_boolean(), "{r}");
    assert!(r["note"].as_str().unwrap().contains("uniform samples alone"));
    assert_eq!(voxels.shape, vec![refined["occupied_voxels"].as_u64().unwrap() as usize, 11]);
    let (text, uniform, _) = run("uniform", &["--no-refine"]);
    assert!(text.contains("--no-refine") && uniform.get("refinement").is_none(), "{text}");
    assert_eq!(uniform["reachable_volume_m3"], r["uniform_volume_m3"]);
    assert!(refined["reachable_volume_m3"].as_f64() > uniform["reachable_volume_m3"].as_f64());
    for (flag, value) in [("--tolerance", "0"), ("--max-samples", "100")] {
        let out = dir.path().join("bad");
        let (ok, _, err) = small_workspace(&out, &["--backend", "cpu", flag, value]);
        assert!(!ok && err.contains(&format!("{flag} {value}")), "{err}");
        assert!(!out.join("summary.json").exists(), "nothing written on an error");
    }
    // A switch is named without a value; --adapters all is the GPU's, on any machine.
    let out = dir.path().join("bad");
    let (ok, _, err) = screwbatch(&[
        "workspace",
        "--samples",
        "100000000",
        "--save-samples",
        "--backend",
        "cpu",
        "--out",
        s(&out),
    ]);
    assert!(!ok && err.contains("--save-samples: 100000000 samples would hold"), "{err}");
    for backend in ["cpu", "cpu-ref"] {
        let (ok, _, err) = small_workspace(&out, &["--backend", backend, "--adapters", "all"]);
        assert!(!ok && err.contains(&format!("does not run on --backend {backend}")), "{err}");
    }
    assert!(!out.join("summary.json").exists(), "nothing written on an error");
}

/// `screwbatch workspace` on the UR5e with 1000 samples into `out`, quiet, with `extra`.
fn small_workspace(out: &Path, extra: &[&str]) -> (bool, String, String) {
    let mut args = vec!["workspace", "--robot", "ur5e", "--samples", "1000", "--quiet", "--out", s(out)];
    args.extend_from_slice(extra);
    screwbatch(&args)
}

/// `capability` writes a whole map, and `reach` answers from it: the study's own samples are
/// reached with their voxel's D, a pose off the map is (0, 0). Bad flags are named.
#[test]
fn capability_writes_a_map_that_reach_queries() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("map");
    let args = ["capability", "--robot", "ur5e", "--samples", "20000", "--max-samples", "20000"];
    let more =
        ["--orientations", "48x6", "--voxel", "0.1", "--backend", "cpu-ref", "--quiet", "--out", s(&map)];
    let (ok, text, err) = screwbatch(&[&args[..], &more[..]].concat());
    assert!(ok, "{err}");
    assert!(text.contains("mean D") && text.contains("not converged"), "{text}");
    for f in
        ["summary.json", "reachability.npy", "bitsets.npy", "index_xz.png", "index_yz.png", "index_xy.png"]
    {
        assert!(map.join(f).exists(), "{f}");
    }
    let summary = read_summary(&map);
    assert_eq!(summary["orientations"]["cells"], 288);
    assert_eq!(summary["convergence"].as_array().unwrap().len(), 3);
    let table = npy::read(&map.join("reachability.npy")).unwrap();
    assert_eq!(table.shape, vec![summary["reached_voxels"].as_u64().unwrap() as usize, 10]);

    let chain = screwbatch::Chain::builtin("ur5e").unwrap();
    let plan =
        screwbatch::studies::workspace::Plan::new(&chain, screwbatch::sampling::Sampler::Random, 0).unwrap();
    let mut poses = Vec::new();
    let mut q = vec![0.0; 6];
    for i in 0..10 {
        plan.configuration(i, &mut q);
        let h = screwbatch::kinematics::fk_space(&chain, &q);
        for r in 0..3 {
            poses.extend([h.r[(r, 0)], h.r[(r, 1)], h.r[(r, 2)], h.p[r]]);
        }
        poses.extend([0.0, 0.0, 0.0, 1.0]);
    }
    poses.extend([1.0, 0.0, 0.0, 9.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    let (pp, rp) = (dir.path().join("P.npy"), dir.path().join("R.npy"));
    npy::write(&pp, &[11, 4, 4], &poses).unwrap();
    let (ok, text, err) = screwbatch(&["reach", "--map", s(&map), "--poses", s(&pp), "--out", s(&rp)]);
    assert!(ok, "{err}");
    assert!(text.contains("10/11 poses"), "{text}");
    let r = npy::read(&rp).unwrap();
    assert_eq!(r.shape, vec![11, 2]);
    for row in r.data.chunks_exact(2).take(10) {
        assert!(row[0] == 1.0 && row[1] > 0.0 && row[1] <= 1.0, "{row:?}");
    }
    assert_eq!(&r.data[20..], &[0.0, 0.0]);

    let (ok, _, err) = screwbatch(&["reach", "--map", s(dir.path()), "--poses", s(&pp), "--out", s(&rp)]);
    assert!(!ok && err.contains("summary.json"), "{err}");
    let (ok, _, err) = screwbatch(&["capability", "--orientations", "100x12", "--out", s(&map)]);
    assert!(!ok && err.contains("--orientations 100x12"), "{err}");
}

/// `place` on a small map: the scores of every candidate of the grid (the GPU's the fast
/// path's, to the bit on a software adapter), the best in the summary, the heat map; candidates
/// from a file; and the inputs it refuses, named, with nothing written.
#[test]
fn place_scores_candidates_and_names_bad_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("map");
    let args = ["capability", "--robot", "ur5e", "--samples", "100000", "--max-samples", "100000"];
    let more = ["--orientations", "48x6", "--voxel", "0.1", "--backend", "cpu", "--quiet", "--out", s(&map)];
    let (ok, _, err) = screwbatch(&[&args[..], &more[..]].concat());
    assert!(ok, "{err}");
    // Tasks: the tips of ten configurations as seen from a base at (1, -0.5).
    let chain = screwbatch::Chain::builtin("ur5e").unwrap();
    let plan =
        screwbatch::studies::workspace::Plan::new(&chain, screwbatch::sampling::Sampler::Random, 7).unwrap();
    let mut q = vec![0.0; 6];
    let at = screwbatch::kinematics::capability::placement::base(1.0, -0.5, 0.0, 0.0);
    let tasks: Vec<f64> = (0..10)
        .flat_map(|i| {
            plan.configuration(i, &mut q);
            (at * screwbatch::kinematics::fk_space(&chain, &q)).to_matrix().transpose().as_slice().to_vec()
        })
        .collect();
    let tp = dir.path().join("T.npy");
    npy::write(&tp, &[10, 4, 4], &tasks).unwrap();
    let place = |out: &Path, extra: &[&str]| {
        let base = ["place", "--map", s(&map), "--tasks", s(&tp), "--quiet", "--out", s(out)];
        screwbatch(&[&base[..], extra].concat())
    };
    let (cpu, gpu) = (dir.path().join("cpu"), dir.path().join("gpu"));
    let grid = ["--step", "0.2", "--yaws", "3"];
    let (ok, text, err) = place(&cpu, &[&grid[..], &["--backend", "cpu"]].concat());
    assert!(ok, "{err}");
    assert!(text.contains("best: x") && text.contains("tasks reached"), "{text}");
    for f in ["scores.npy", "candidates.npy", "tasks.npy", "summary.json", "placement.png"] {
        assert!(cpu.join(f).exists(), "{f}");
    }
    let summary = read_summary(&cpu);
    let (nx, ny) = (
        summary["candidate_grid"]["dims"][0].as_u64().unwrap(),
        summary["candidate_grid"]["dims"][1].as_u64().unwrap(),
    );
    let scores = npy::read(&cpu.join("scores.npy")).unwrap();
    assert_eq!(scores.shape, vec![(nx * ny * 3) as usize, 6]);
    assert_eq!(summary["kind"], "placement");
    assert_eq!(summary["best"].as_array().unwrap().len(), 10);
    let best = &summary["best"][0];
    let k = best["candidate"].as_u64().unwrap() as usize;
    assert_eq!(scores.data[6 * k + 3], best["reachable"].as_f64().unwrap());
    assert!(scores.data.chunks_exact(6).all(|r| r[3] <= scores.data[6 * k + 3]));
    assert_eq!(npy::read(&cpu.join("tasks.npy")).unwrap().data, tasks);
    let (ok, _, err) = place(&gpu, &[&grid[..], &["--backend", "gpu"]].concat());
    assert!(ok, "{err}");
    // The GPU's scores are the fast path's on a software adapter, but for a rare lookup (about
    // one in ten million: tests/placement.rs).
    let on_gpu = npy::read(&gpu.join("scores.npy")).unwrap();
    assert_eq!(on_gpu.shape, scores.shape);
    let differ = on_gpu.data.chunks_exact(6).zip(scores.data.chunks_exact(6)).filter(|(a, b)| a != b).count();
    assert!(differ <= 1, "{differ} candidates' scores differ on the GPU");

    // Verified by IK: the two best, every task from each.
    let verified = dir.path().join("verified");
    let (ok, text, err) =
        place(&verified, &[&grid[..], &["--backend", "cpu", "--verify", "2", "--seeds", "8"]].concat());
    assert!(ok, "{err}");
    assert!(text.contains("verified by IK"), "{text}");
    assert_eq!(npy::read(&verified.join("ik_solutions.npy")).unwrap().shape, vec![2, 10, 6]);
    assert_eq!(npy::read(&verified.join("ik_solved.npy")).unwrap().shape, vec![2, 10]);
    let v = &read_summary(&verified)["verified"];
    assert_eq!(v["candidates"][0]["candidate"], summary["best"][0]["candidate"]);
    let counted =
        ["both", "map_only", "ik_only", "neither"].iter().map(|k| v[k].as_u64().unwrap()).sum::<u64>();
    assert_eq!(counted, 20);

    // With a workspace study: a seventh column, the mean manipulability at the tasks.
    let ws = dir.path().join("ws");
    let args = ["workspace", "--robot", "ur5e", "--samples", "20000", "--voxel", "0.1", "--no-refine"];
    let (ok, _, err) = screwbatch(&[&args[..], &["--backend", "cpu", "--quiet", "--out", s(&ws)]].concat());
    assert!(ok, "{err}");
    let with = dir.path().join("with-ws");
    let (ok, _, err) = place(&with, &[&grid[..], &["--backend", "cpu", "--workspace", s(&ws)]].concat());
    assert!(ok, "{err}");
    let seven = npy::read(&with.join("scores.npy")).unwrap();
    assert_eq!(seven.shape, vec![scores.shape[0], 7]);
    assert_eq!(read_summary(&with)["columns"][6], "mean_manipulability");
    assert!(seven.data.chunks_exact(7).any(|r| r[6] > 0.0));
    let six: Vec<f64> = seven.data.chunks_exact(7).flat_map(|r| r[..6].to_vec()).collect();
    assert_eq!(six, scores.data, "the first six columns as without the study");

    // Candidates from a file: no grid, no heat map.
    let cp = dir.path().join("C.npy");
    let identity = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let mut moved = identity;
    (moved[3], moved[7]) = (1.0, -0.5);
    npy::write(&cp, &[2, 4, 4], &[identity, moved].concat()).unwrap();
    let given = dir.path().join("given");
    let (ok, _, err) = place(&given, &["--candidates", s(&cp), "--backend", "cpu-ref"]);
    assert!(ok, "{err}");
    let scores = npy::read(&given.join("scores.npy")).unwrap();
    assert_eq!(scores.shape, vec![2, 6]);
    assert!(scores.data[6 + 3] > scores.data[3], "{:?}", scores.data);
    assert!(!given.join("placement.png").exists() && read_summary(&given).get("candidate_grid").is_none());

    // Refused, each named, and nothing written.
    let panda_ws = dir.path().join("panda-ws");
    let args = ["workspace", "--robot", "panda", "--samples", "5000", "--voxel", "0.2", "--no-refine"];
    let (ok, _, err) =
        screwbatch(&[&args[..], &["--backend", "cpu", "--quiet", "--out", s(&panda_ws)]].concat());
    assert!(ok, "{err}");
    let mut bad = tasks.clone();
    bad[16] = 2.0; // task 1's rotation scaled
    let bp = dir.path().join("bad.npy");
    npy::write(&bp, &[10, 4, 4], &bad).unwrap();
    npy::write(&dir.path().join("none.npy"), &[0, 4, 4], &[]).unwrap();
    let refused = dir.path().join("refused");
    for (extra, said) in [
        (vec!["--tasks", s(&bp)], "bad.npy: pose 1"),
        (vec!["--candidates", s(&dir.path().join("none.npy"))], "no candidate bases"),
        (vec!["--area", "1 0 0 1"], "--area 1 0 0 1"),
        (vec!["--area", "-1 -2 0 1"], "--area -1 -2 0 1"),
        (vec!["--yaws", "0"], "--yaws 0"),
        (vec!["--map", s(&cpu)], "a base placement's summary, not a capability map's"),
        (vec!["--verify", "1", "--robot", "panda"], "the map is of ur5e"),
        (vec!["--workspace", s(&map)], "a capability map's summary, not a workspace study's"),
        (vec!["--workspace", s(&panda_ws)], "a study of panda to panda_hand, and the map is of ur5e"),
        (vec!["--verify", "1", "--tolerance", "0 1"], "--tolerance 0: the position tolerance"),
    ] {
        let mut args = vec!["place", "--map", s(&map), "--tasks", s(&tp), "--quiet", "--out", s(&refused)];
        for pair in extra.chunks(2) {
            match args.iter().position(|a| *a == pair[0]) {
                Some(i) => args[i + 1] = pair[1],
                None => args.extend(pair),
            }
        }
        let (ok, _, err) = screwbatch(&args);
        assert!(!ok && err.contains(said), "{extra:?}: {err}");
        assert!(!refused.exists(), "{extra:?} left {}", refused.display());
    }
}

/// Shards of one map, run as three processes at once and merged, are the single run's map,
/// exactly: the same voxel table (counts included) and the same bitsets. A merge refuses a
/// shard given twice, a missing shard, and a folder that is not a shard.
#[test]
fn shards_run_in_parallel_merge_into_the_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name);
    let common = ["--robot", "ur5e", "--samples", "30001", "--voxel", "0.1", "--orientations", "48x6"];
    let single =
        [&["capability"][..], &common, &["--max-samples", "30001", "--backend", "cpu", "--quiet"]].concat();
    let (ok, _, err) = screwbatch(&[&single[..], &["--out", s(&d("single"))]].concat());
    assert!(ok, "{err}");
    run_shards(&single, 3, dir.path());
    let (ok, text, err) =
        screwbatch(&["merge", "--out", s(&d("merged")), s(&d("shard2")), s(&d("shard1")), s(&d("shard3"))]);
    assert!(ok, "{err}");
    assert!(text.contains("merged from 3 shards"), "{text}");
    same_files(&d("single"), &d("merged"), &["reachability.npy", "bitsets.npy"]);
    let (one, merged) = (read_summary(&d("single")), read_summary(&d("merged")));
    for k in ["samples", "reached_voxels", "mean_index", "max_index", "mean_direction_coverage", "grid"] {
        assert_eq!(one[k], merged[k], "{k}");
    }
    assert_eq!(merged["merged_from"].as_array().unwrap().len(), 3);

    let (ok, _, err) = screwbatch(&["merge", "--out", s(&d("m2")), s(&d("shard1")), s(&d("shard1"))]);
    assert!(!ok && err.contains("twice"), "{err}");
    let (ok, _, err) = screwbatch(&["merge", "--out", s(&d("m3")), s(&d("shard1")), s(&d("shard3"))]);
    assert!(!ok && err.contains("[2]") && err.contains("missing"), "{err}");
    let (ok, _, err) = screwbatch(&["merge", "--out", s(&d("m4")), s(&d("single"))]);
    assert!(!ok && err.contains("not a shard"), "{err}");
    // A shard of another seed's study (its summary says so) is named, beside the first folder.
    copy_folder(&d("shard2"), &d("other"));
    let mut other = read_summary(&d("other"));
    other["seed"] = serde_json::json!(7);
    std::fs::write(d("other").join("summary.json"), other.to_string()).unwrap();
    let (ok, _, err) = screwbatch(&["merge", "--out", s(&d("m5")), s(&d("shard1")), s(&d("other"))]);
    assert!(!ok && err.contains("other/summary.json") && err.contains("another study than"), "{err}");
    assert!(err.contains(&format!("{}'s", d("shard1").display())), "{err}");
    let (ok, _, err) = screwbatch(&[&single[..], &["--shard", "4/3", "--out", s(&d("bad"))]].concat());
    assert!(!ok && err.contains("--shard 4/3"), "{err}");
}

/// Shards of a uniform workspace study, run as four processes at once and merged, are the
/// single run, exactly: the same voxel table, fixed-point voxel sums and histogram, byte for
/// byte, and the same measures; the volume read after each shard meets the single run's at N/4,
/// N/2 and N. A merge of a study that is not a shard is refused.
///
/// Refined shards (four processes at once) merge too: the merged histogram is the uniform
/// single run's byte for byte and so are the uniform counts of every voxel (the refinement feeds
/// only occupancy and maxima), the volume is at least every shard's and the uniform run's, and
/// the summary lists each shard's rounds. A refined shard beside uniform ones is refused.
#[test]
fn workspace_shards_merge_into_the_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name);
    let single = [
        "workspace",
        "--robot",
        "ur5e",
        "--samples",
        "40001",
        "--voxel",
        "0.1",
        "--backend",
        "cpu",
        "--no-refine",
        "--quiet",
    ];
    let (ok, _, err) = screwbatch(&[&single[..], &["--out", s(&d("single"))]].concat());
    assert!(ok, "{err}");
    run_shards(&single, 4, dir.path());
    let (merged_dir, parts) = (d("merged"), [d("shard3"), d("shard1"), d("shard4"), d("shard2")]);
    let mut args = vec!["merge", "--out", s(&merged_dir)];
    args.extend(parts.iter().map(|p| s(p)));
    let (ok, text, err) = screwbatch(&args);
    assert!(ok, "{err}");
    assert!(text.contains("merged 4 shards"), "{text}");
    same_files(&d("single"), &d("merged"), &["voxels.npy", "voxel_sums.npy", "histogram.npy"]);
    let (one, merged) = (read_summary(&d("single")), read_summary(&d("merged")));
    for k in [
        "samples",
        "grid",
        "occupied_voxels",
        "reachable_volume_m3",
        "bounding_box",
        "reach_min_m",
        "reach_max_m",
        "manipulability",
        "near_singular",
        "samples_outside_grid",
    ] {
        assert_eq!(one[k], merged[k], "{k}");
    }
    let at = |j: &serde_json::Value| -> Vec<(u64, f64)> {
        j["volume_convergence"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| (v["samples"].as_u64().unwrap(), v["reachable_volume_m3"].as_f64().unwrap()))
            .collect()
    };
    let (one_at, merged_at) = (at(&one), at(&merged));
    assert_eq!(merged_at.len(), 4);
    for point in &one_at {
        assert!(merged_at.contains(point), "{point:?} of the single run, not among {merged_at:?}");
    }
    assert_eq!(merged["merged_from"].as_array().unwrap().len(), 4);
    assert!(merged.get("shard").is_none());

    let (ok, _, err) = screwbatch(&["merge", "--out", s(&d("m2")), s(&d("shard1")), s(&d("shard2"))]);
    assert!(!ok && err.contains("[3, 4]") && err.contains("missing"), "{err}");
    let (ok, _, err) = screwbatch(&["merge", "--out", s(&d("m3")), s(&d("single"))]);
    assert!(!ok && err.contains("not a shard"), "{err}");

    let refined_dir = d("refined");
    std::fs::create_dir(&refined_dir).unwrap();
    let refined: Vec<&str> = single.iter().copied().filter(|a| *a != "--no-refine").collect();
    run_shards(&refined, 4, &refined_dir);
    let r = |name: &str| refined_dir.join(name);
    let (ok, text, err) = screwbatch(&[
        "merge",
        "--out",
        s(&r("merged")),
        s(&r("shard2")),
        s(&r("shard4")),
        s(&r("shard1")),
        s(&r("shard3")),
    ]);
    assert!(ok, "{err}");
    assert!(text.contains("merged 4 shards") && text.contains("refined"), "{text}");
    same_files(&d("single"), &r("merged"), &["histogram.npy"]);
    let merged = read_summary(&r("merged"));
    let refinement = &merged["refinement"];
    let shards = refinement["shards"].as_array().unwrap();
    assert_eq!(shards.iter().map(|x| x["index"].as_u64().unwrap()).collect::<Vec<_>>(), [1, 2, 3, 4]);
    let volume = merged["reachable_volume_m3"].as_f64().unwrap();
    for (k, shard) in shards.iter().enumerate() {
        let own = read_summary(&r(&format!("shard{}", k + 1)));
        assert_eq!(shard["rounds"], own["refinement"]["rounds"]);
        assert!(volume >= own["reachable_volume_m3"].as_f64().unwrap());
        assert!(!shard["rounds"].as_array().unwrap().is_empty(), "shard {}: no refinement round", k + 1);
    }
    assert_eq!(refinement["uniform_volume_m3"], one["reachable_volume_m3"]);
    assert!(volume > one["reachable_volume_m3"].as_f64().unwrap(), "refinement found no voxel");
    let spent: u64 = shards.iter().map(|x| x["refinement_samples"].as_u64().unwrap()).sum();
    assert_eq!(refinement["refinement_samples"].as_u64(), Some(spent));
    assert_eq!(refinement["max_samples"].as_u64(), Some(80_002), "the shards' budgets add up to the study's");
    // The uniform counts and means of every voxel are the uniform single run's.
    let counts = |dir: &Path| -> Vec<[u64; 5]> {
        let table = npy::read(&dir.join("voxels.npy")).unwrap().data;
        let mut rows: Vec<[u64; 5]> = table
            .chunks_exact(11)
            .filter(|row| row[6] > 0.0)
            .map(|row| [row[0] as u64, row[1] as u64, row[2] as u64, row[6] as u64, row[8].to_bits()])
            .collect();
        rows.sort_unstable();
        rows
    };
    assert_eq!(counts(&d("single")), counts(&r("merged")));
    let (m4, mixed) = (d("m4"), [r("shard1"), d("shard2"), d("shard3"), d("shard4")]);
    let mut args = vec!["merge", "--out", s(&m4)];
    args.extend(mixed.iter().map(|p| s(p)));
    let (ok, _, err) = screwbatch(&args);
    assert!(!ok && err.contains("shard 2 is uniform"), "{err}");
}

/// Runs `args` as shards `1/n` to `n/n` in `n` processes at once, into `dir/shard<k>`.
fn run_shards(args: &[&str], n: u32, dir: &Path) {
    let children: Vec<_> = (1..=n)
        .map(|k| {
            let (shard, out) = (format!("{k}/{n}"), dir.join(format!("shard{k}")));
            Command::new(env!("CARGO_BIN_EXE_screwbatch"))
                .args(args)
                .args(["--shard", &shard, "--out", s(&out)])
                .output_async()
        })
        .collect();
    for child in children {
        let out = child.wait_with_output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
}

/// The files of folder `a` and folder `b` are the same, byte for byte.
fn copy_folder(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
    }
}

fn same_files(a: &Path, b: &Path, files: &[&str]) {
    for f in files {
        let same = std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap();
        assert!(same, "{f}: the merge differs from the single run");
    }
}

fn read_summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

trait Spawn {
    fn output_async(&mut self) -> std::process::Child;
}

impl Spawn for Command {
    /// Starts the command with its output captured, to be waited on later.
    fn output_async(&mut self) -> std::process::Child {
        self.stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped()).spawn().unwrap()
    }
}

/// `--adapters all` splits a study over every adapter (lavapipe and GL's llvmpipe here) and says
/// which in its summary; the uniform workspace study gives the one-adapter study's volume at
/// every checkpoint (the voxels of its tips), and the capability map its reached voxels. Another
/// backend, f64, or a named adapter beside it is refused.
#[test]
fn studies_split_over_every_adapter() {
    if common::gpu::context().is_none() {
        eprintln!("no GPU adapter: skipped");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name);
    let ws =
        ["workspace", "--robot", "ur5e", "--samples", "20011", "--voxel", "0.1", "--no-refine", "--quiet"];
    let (ok, _, err) = screwbatch(&[&ws[..], &["--adapters", "all", "--out", s(&d("split"))]].concat());
    assert!(ok, "{err}");
    let adapters = err.lines().filter(|l| l.starts_with("adapter: ")).count();
    assert!(adapters >= 1, "{err}");
    let (ok, _, err) = screwbatch(&[&ws[..], &["--backend", "gpu", "--out", s(&d("one"))]].concat());
    assert!(ok, "{err}");
    let (split, one) = (read_summary(&d("split")), read_summary(&d("one")));
    assert_eq!(split["backend"], "gpu");
    assert_eq!(
        split["adapter"].as_str().unwrap().matches(" + ").count(),
        adapters - 1,
        "{}",
        split["adapter"]
    );
    assert_eq!(split["volume_convergence"].as_array().unwrap().len(), 3);
    assert_eq!(split["volume_convergence"], one["volume_convergence"]);
    assert_eq!(split["samples_outside_grid"], one["samples_outside_grid"]);

    let cap = ["capability", "--robot", "ur5e", "--samples", "40000", "--max-samples", "40000", "--quiet"];
    let (ok, _, err) = screwbatch(&[&cap[..], &["--adapters", "all", "--out", s(&d("cap"))]].concat());
    assert!(ok, "{err}");
    let (ok, _, err) = screwbatch(&[&cap[..], &["--backend", "gpu", "--out", s(&d("cap1"))]].concat());
    assert!(ok, "{err}");
    let (split, one) = (read_summary(&d("cap")), read_summary(&d("cap1")));
    assert_eq!(split["reached_voxels"].as_u64().unwrap(), one["reached_voxels"].as_u64().unwrap());
    assert_eq!(split["convergence"][2]["samples"].as_u64(), Some(40_000));

    for bad in [&["--backend", "cpu"][..], &["--precision", "f64"], &["--adapter", "llvmpipe"]] {
        let (ok, _, err) =
            screwbatch(&[&ws[..], &["--adapters", "all", "--out", s(&d("bad"))], bad].concat());
        assert!(!ok && err.contains("adapter"), "{bad:?}: {err}");
    }
}

/// Words of a shell line, with "double" and 'single' quotes, as the README writes them.
fn shell_words(line: &str) -> Vec<String> {
    let (mut words, mut word, mut quote, mut any) = (Vec::new(), String::new(), None, false);
    for c in line.chars() {
        match (quote, c) {
            (None, '"' | '\'') => (quote, any) = (Some(c), true),
            (Some(q), c) if c == q => quote = None,
            (None, c) if c.is_whitespace() => {
                if any {
                    words.push(std::mem::take(&mut word));
                }
                any = false;
            }
            (_, c) => {
                word.push(c);
                any = true;
            }
        }
    }
    if any {
        words.push(word);
    }
    words
}

/// The README and every page of docs/, each with its path from the repository's root.
fn documentation() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut pages: Vec<_> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    pages.sort();
    pages.insert(0, root.join("README.md"));
    pages
        .iter()
        .map(|p| (p.strip_prefix(root).unwrap().display().to_string(), std::fs::read_to_string(p).unwrap()))
        .collect()
}

/// Every command line that the README and the pages of docs/ give, in their shell blocks and
/// their inline code, is one the command line accepts: its subcommand, flags and their values
/// parse (clap checks each argument as it reads it, before `--help`, appended, prints the
/// subcommand's help instead of running it). A flag renamed or removed without the pages fails
/// here, naming the page.
#[test]
fn the_readmes_command_lines_parse() {
    let (mut total_flags, mut total_commands) = (0, 0);
    for (page, text) in documentation() {
        let (flags, commands) = command_lines_parse(&page, &text);
        if page == "README.md" {
            // The first screen's `workspace` and the examples' seven.
            assert!(commands >= 8, "{commands} commands found in README.md");
        }
        total_flags += flags;
        total_commands += commands;
    }
    assert!(total_flags >= 5, "{total_flags} inline flags with values found in README.md and docs/");
    // The examples', every command's on docs/command-line.md, the studies' and the Slurm array's.
    assert!(total_commands >= 25, "{total_commands} commands found in README.md and docs/");
}

/// The inline flags with values, and the commands, of one page that parse (asserting that each
/// does).
fn command_lines_parse(page: &str, text: &str) -> (usize, usize) {
    let mut lines = Vec::new();
    for block in text.split("```sh\n").skip(1) {
        let block = block.split("```").next().unwrap();
        lines.extend(block.lines().map(|l| l.trim().split(" #").next().unwrap().to_string()));
    }
    // Inline code, joined across the line breaks of a wrapped paragraph; usage patterns
    // (`<NAME>`, `[--tip LINK]`, `DIR...`) are not commands.
    let joined = text.replace('\n', " ");
    for span in joined.split('`').skip(1).step_by(2) {
        if span.starts_with("screwbatch ")
            && span.contains("--")
            && !span.contains(['<', '['])
            && !span.contains("...")
        {
            lines.push(span.to_string());
        }
    }
    // Inline flags with their values (`--tolerance 0.00001 --max-samples 4e7`), which a paragraph
    // gives without their command: each must parse under one command at least. Placeholders
    // (`--tip LINK`, `--shard K/N`) and alternatives (`f32|f64`) are not values.
    let mut flags = 0;
    for span in joined.split('`').skip(1).step_by(2) {
        let words = shell_words(span);
        let valued = words.iter().any(|w| !w.starts_with("--"));
        let placeholder = words.iter().any(|w| w.contains('|') || w.chars().any(|c| c.is_ascii_uppercase()));
        if !span.starts_with("--") || !valued || placeholder {
            continue;
        }
        let commands = ["info", "fk", "bench", "workspace", "dynamics", "bodies", "ik", "redundancy"];
        let parses =
            commands.iter().chain(&["capability", "reach", "merge", "place", "ipc"]).any(|command| {
                let args: Vec<&str> = std::iter::once(*command)
                    .chain(words.iter().map(String::as_str))
                    .chain(["--help"])
                    .collect();
                screwbatch(&args).0
            });
        assert!(parses, "{page}: `{span}` parses under no command");
        flags += 1;
    }
    let mut commands = 0;
    for line in &lines {
        // A pipeline's first command (`screwbatch info --json | head -c 10`).
        let line = line.split(" | ").next().unwrap().replace("$SLURM_ARRAY_TASK_ID", "1");
        let Some(rest) = ["cargo run --release -- ", "screwbatch "].iter().find_map(|p| line.strip_prefix(p))
        else {
            continue;
        };
        let mut args = shell_words(rest);
        args.push("--help".into());
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (ok, _, err) = screwbatch(&args);
        assert!(ok, "{page}: `{line}` does not parse: {err}");
        commands += 1;
    }
    (flags, commands)
}

/// Every page with a Rust example is a doctest: src/lib.rs includes it (as a `#[cfg(doctest)]`
/// item's doc), so that `cargo test --doc` compiles and runs each of its ```rust blocks.
#[test]
fn every_rust_example_in_the_documentation_is_a_doctest() {
    let lib = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/src/lib.rs")).unwrap();
    let mut pages = 0;
    for (page, text) in documentation() {
        if text.contains("```rust") {
            let include = format!("#[doc = include_str!(\"../{page}\")]");
            assert!(lib.contains(&include), "{page} has Rust examples, and src/lib.rs lacks `{include}`");
            pages += 1;
        }
    }
    assert!(pages >= 2, "{pages} pages with Rust examples");
}

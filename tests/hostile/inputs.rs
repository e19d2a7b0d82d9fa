//! Inputs that are not what they claim to be: NPY headers and data, robot files, options.

use std::path::{Path, PathBuf};

use super::harness::*;
use super::npy_files::{raw_npy, raw_npy_bytes};
use screwbatch::io::npy;

fn f64_bytes(x: &[f64]) -> Vec<u8> {
    x.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// `n` identity poses.
fn identities(n: usize) -> Vec<f64> {
    let eye = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    (0..n).flat_map(|_| eye).collect()
}

/// A FIFO at `path` that a thread feeds `bytes` to, once a reader opens it, then closes.
struct Feeder {
    path: PathBuf,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Feeder {
    fn new(path: &Path, bytes: Vec<u8>) -> Self {
        fifo(path);
        let p = path.to_path_buf();
        let thread = std::thread::spawn(move || {
            use std::io::Write;
            // A command that refuses the input closes the pipe early: a failed write is fine.
            if let Ok(mut f) = std::fs::OpenOptions::new().write(true).open(&p) {
                let _ = f.write_all(&bytes);
            }
        });
        Self { path: path.into(), thread: Some(thread) }
    }
}

impl Drop for Feeder {
    fn drop(&mut self) {
        // A case that never opened the FIFO leaves the thread waiting for a reader: be it.
        use std::os::unix::fs::OpenOptionsExt;
        let _reader = std::fs::OpenOptions::new().read(true).custom_flags(libc::O_NONBLOCK).open(&self.path);
        if let Some(t) = self.thread.take() {
            t.join().unwrap();
        }
    }
}

/// A capability map of the Panda in `dir/map`, small and quick.
pub(super) fn small_map(dir: &Path) -> PathBuf {
    let map = dir.join("map");
    let args = ["capability", "--samples", "4096", "--backend", "cpu", "--voxel", "0.2", "--orientations"];
    screwbatch(args.iter().chain(&["12x1", "--quiet", "--out", s(&map)])).run().ok();
    map
}

/// `/dev/zero` as an input is refused at its first bytes, by every command that reads a batch
/// (`ik` and `reach` once read theirs whole first, until the memory ran out), in a moment.
#[test]
fn endless_zeros_are_refused_at_the_magic_string() {
    let dir = tempfile::tempdir().unwrap();
    let map = small_map(dir.path());
    let out = dir.path().join("out.npy");
    for args in [
        vec!["ik", "--targets", "/dev/zero", "--out", s(&out)],
        vec!["reach", "--map", s(&map), "--poses", "/dev/zero", "--out", s(&out)],
        vec!["fk", "--q", "/dev/zero", "--out", s(&out)],
        vec!["dynamics", "--algo", "rnea", "--q", "/dev/zero", "--out", s(&out)],
        vec!["bodies", "--input", "/dev/zero", "--backend", "cpu", "--out", s(&dir.path().join("b"))],
        vec!["place", "--map", s(&map), "--tasks", "/dev/zero", "--backend", "cpu", "--out", s(&out)],
    ] {
        let o = screwbatch(&args).run();
        o.refused("/dev/zero: not an NPY file: it does not begin with NPY's magic string");
        assert!(o.elapsed.as_secs() < 20, "{args:?} took {:?}", o.elapsed);
        assert!(!out.exists(), "{args:?}");
    }
    no_temporaries(dir.path());
}

/// Headers that lie, on every reader: a truncated file says what its header implies and what it
/// holds; a header larger than NPY's, a shape past counting, a file longer than its header says
/// and a huge declared shape are refused before any data is read.
#[test]
fn npy_headers_are_checked_before_the_data() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name);
    let (q, poses) = (f64_bytes(&panda_q(100)), f64_bytes(&identities(3)));
    raw_npy(&path("short_q.npy"), "<f8", false, &[100, 7], &q[..q.len() - 8]);
    raw_npy(&path("short_poses.npy"), "<f8", false, &[3, 4, 4], &poses[..poses.len() - 8]);
    raw_npy(&path("long_q.npy"), "<f8", false, &[100, 7], &[&q[..], b"xx"].concat());
    raw_npy(&path("huge_q.npy"), "<f8", false, &[100_000_000_000, 7], &[]);
    raw_npy(&path("huge_poses.npy"), "<f8", false, &[100_000_000_000, 4, 4], &[]);
    raw_npy(&path("uncountable.npy"), "<f8", false, &[1 << 32, 1 << 32, 7], &[]);
    raw_npy(&path("uncountable_empty.npy"), "<f8", false, &[0, 1 << 32, 1 << 32, 4], &[]);
    std::fs::write(path("big_header.npy"), b"\x93NUMPY\x02\x00\xff\xff\xff\xff").unwrap();
    std::fs::write(path("v9.npy"), b"\x93NUMPY\x09\x00\x10\x00").unwrap();
    std::fs::write(path("empty.npy"), b"").unwrap();
    let out = path("out.npy");
    let map = small_map(dir.path());
    let q_commands = |file: &Path| {
        vec![
            vec!["fk".to_string(), "--q".into(), s(file).into(), "--out".into(), s(&out).into()],
            vec!["dynamics", "--algo", "crba", "--q", s(file), "--out", s(&out)]
                .into_iter()
                .map(String::from)
                .collect(),
        ]
    };
    let pose_commands = |file: &Path| {
        vec![
            vec!["ik", "--targets", s(file), "--out", s(&out)]
                .into_iter()
                .map(String::from)
                .collect::<Vec<_>>(),
            vec!["reach", "--map", s(&map), "--poses", s(file), "--out", s(&out)]
                .into_iter()
                .map(String::from)
                .collect(),
        ]
    };
    let cases: [(&str, bool, &[&str]); 10] = [
        (
            "short_q.npy",
            false,
            &[
                "truncated: its header ((100, 7) float64) implies 5600 bytes of data",
                "the file holds 5720 bytes",
            ],
        ),
        (
            "short_poses.npy",
            true,
            &[
                "truncated: its header ((3, 4, 4) float64) implies 384 bytes of data",
                "the file holds 504 bytes",
            ],
        ),
        ("long_q.npy", false, &["2 bytes past the data its header ((100, 7) float64) implies"]),
        (
            "huge_q.npy",
            false,
            &["truncated: its header ((100000000000, 7) float64) implies 5600000000000 bytes (5215.4 GiB)"],
        ),
        ("huge_poses.npy", true, &["truncated: its header ((100000000000, 4, 4) float64) implies"]),
        (
            "uncountable.npy",
            false,
            &["its header declares a shape [4294967296, 4294967296, 7] of more values than can be counted"],
        ),
        (
            "uncountable_empty.npy",
            true,
            &[
                "its header declares a shape [0, 4294967296, 4294967296, 4] of more values than can be counted",
            ],
        ),
        (
            "big_header.npy",
            false,
            &["its header claims 4294967295 bytes (4.0 GiB): NPY headers here are at most 65536 bytes"],
        ),
        ("v9.npy", true, &["NPY format version 9.0: only 1.0, 2.0 and 3.0 exist"]),
        ("empty.npy", false, &["not an NPY file: it is empty"]),
    ];
    for (name, poses, fragments) in cases {
        let file = path(name);
        let commands = if poses { pose_commands(&file) } else { q_commands(&file) };
        for args in commands {
            let o = screwbatch(&args).run();
            o.refused(&format!("{name}: {}", fragments[0]));
            for f in &fragments[1..] {
                o.said(f);
            }
            assert!(!out.exists(), "{args:?}");
        }
    }
    no_temporaries(dir.path());
}

/// A FIFO's length is not known: its header is read first, a shape too large to allocate is
/// refused by name, and data that ends early is named as truncated, on the commands that read
/// their batch whole (`ik`, `bodies`) and those that stream it (`reach`, `fk`).
#[test]
fn a_fifo_is_read_header_first_and_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.npy");
    let map = small_map(dir.path());
    let huge_poses = raw_npy_bytes("<f8", false, &[100_000_000_000, 4, 4], &f64_bytes(&identities(2)));
    let short_poses = raw_npy_bytes("<f8", false, &[3, 4, 4], &f64_bytes(&identities(1)));
    let short_q = raw_npy_bytes("<f8", false, &[3, 7], &f64_bytes(&panda_q(2)));
    let huge_bodies = raw_npy_bytes("<f8", false, &[1 << 40, 28], &[]);
    let fifo_at = |name: &str| dir.path().join(name);
    let cases: Vec<(Vec<u8>, Vec<&str>, &str)> = vec![
        // ik streams its targets as fk does: the first block reads past the data's end.
        (
            raw_npy_bytes("<f8", false, &[100_000_000, 4, 4], &f64_bytes(&identities(2))),
            vec!["ik", "--targets"],
            "truncated: its header ((100000000, 4, 4) float64) declares 1600000000 values, but the data ends after 32",
        ),
        (
            huge_poses.clone(),
            vec!["ik", "--targets"],
            "100000000000 targets × 32 seeds is past the 4294967296",
        ),
        (
            short_poses.clone(),
            vec!["ik", "--targets"],
            "truncated: its header ((3, 4, 4) float64) declares 48 values, but the data ends after 16",
        ),
        (
            huge_poses,
            vec!["reach", "--map", s(&map), "--poses"],
            "truncated: its header ((100000000000, 4, 4) float64) declares 1600000000000 values, but the data ends after 32",
        ),
        (short_poses, vec!["reach", "--map", s(&map), "--poses"], "but the data ends after 16"),
        (
            short_q,
            vec!["fk", "--q"],
            "truncated: its header ((3, 7) float64) declares 21 values, but the data ends after 14",
        ),
        (huge_bodies, vec!["bodies", "--backend", "cpu", "--input"], "more than can be allocated here"),
    ];
    for (k, (bytes, args, fragment)) in cases.into_iter().enumerate() {
        let pipe = fifo_at(&format!("in{k}.fifo"));
        let _feeder = Feeder::new(&pipe, bytes);
        let out_flag = if args[0] == "bodies" { dir.path().join("bodies") } else { out.clone() };
        let o = screwbatch(args.iter().copied().chain([s(&pipe), "--out", s(&out_flag)])).run();
        o.refused(fragment);
        assert!(!out.exists(), "{args:?}");
    }
    no_temporaries(dir.path());
}

/// A Fortran-order file of poses (NumPy's `asfortranarray`) streams as its C twin reads.
#[test]
fn poses_in_fortran_order_stream_as_in_c_order() {
    let dir = tempfile::tempdir().unwrap();
    let n = 5;
    // Pose i: the identity, its translation (i, 2i, 3i).
    let c: Vec<f64> = (0..n)
        .flat_map(|i| {
            let mut m = identities(1);
            (m[3], m[7], m[11]) = (i as f64, 2.0 * i as f64, 3.0 * i as f64);
            m
        })
        .collect();
    // Element (i, a, b) of C index 16 i + 4 a + b lies at i + n (a + 4 b) in Fortran order.
    let fortran: Vec<f64> = (0..4)
        .flat_map(|b| (0..4).flat_map(move |a| (0..n).map(move |i| (i, a, b))))
        .map(|(i, a, b)| c[16 * i + 4 * a + b])
        .collect();
    let f = dir.path().join("f.npy");
    raw_npy(&f, "<f8", true, &[n as u64, 4, 4], &f64_bytes(&fortran));
    let mut rows = npy::RowReader::open(&f).unwrap();
    assert_eq!(rows.expect_items("poses", &[4, 4]).unwrap(), n);
    let mut got = rows.read(2).unwrap();
    got.extend(rows.read(10).unwrap());
    assert_eq!(got, c);
    let map = small_map(dir.path());
    let (from_f, from_c) = (dir.path().join("rf.npy"), dir.path().join("rc.npy"));
    let cfile = dir.path().join("c.npy");
    npy::write(&cfile, &[n, 4, 4], &c).unwrap();
    for (poses, out) in [(&f, &from_f), (&cfile, &from_c)] {
        screwbatch(["reach", "--map", s(&map), "--poses", s(poses), "--out", s(out), "--block-rows", "2"])
            .run()
            .ok();
    }
    assert_eq!(npy::read(&from_f).unwrap(), npy::read(&from_c).unwrap());
}

/// The URDF of the UR5e with `from` replaced by `to`, at `dir/name`.
fn ur5e_with(dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let text = screwbatch::model::builtin::urdf_source("ur5e").unwrap();
    assert!(text.contains(from), "{from}");
    let path = dir.join(name);
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path
}

/// Numbers finite in f64 but beyond f32, in the robot file, the options and the inputs: refused
/// by name on every f32 backend (the fast path once wrote -inf, the GPU failed to compile `inf`,
/// the dynamics returned NaN), and computed on the f64 reference.
#[test]
fn numbers_beyond_f32_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let far =
        ur5e_with(dir.path(), "far.urdf", r#"<origin xyz="0 0 0.1625""#, r#"<origin xyz="1e300 0 0.1625""#);
    let q = dir.path().join("q.npy");
    npy(&q, 6, &[0.1; 12]);
    let out = dir.path().join("out.npy");
    for backend in ["cpu", "gpu"] {
        for command in ["fk", "dynamics"] {
            let mut args =
                vec![command, "--robot", s(&far), "--q", s(&q), "--out", s(&out), "--backend", backend];
            args.extend(["--precision", "f32"]);
            if command == "dynamics" {
                args.extend(["--algo", "rnea"]);
            }
            screwbatch(&args)
                .memory(GPU_MEMORY)
                .run()
                .refused("'ur5e': joint 'shoulder_pan_joint': its frame at zero (the <origin xyz>")
                .said("is 1e300, beyond what f32 holds (|x| ≤ 3.4028235e38)")
                .said("(--precision f64)");
            assert!(!out.exists());
        }
    }
    screwbatch(["fk", "--robot", s(&far), "--q", s(&q), "--out", s(&out), "--backend", "cpu-ref"]).run().ok();
    // An inertia beyond f32 fails the dynamics alone; kinematics do not use it.
    let heavy = ur5e_with(dir.path(), "heavy.urdf", r#"<mass value="3.761"/>"#, r#"<mass value="1e300"/>"#);
    let rnea = |robot: &Path| {
        let args = ["dynamics", "--algo", "rnea", "--robot", s(robot), "--q", s(&q), "--out", s(&out)];
        screwbatch(args.iter().chain(&["--precision", "f32"])).run()
    };
    rnea(&heavy)
        .refused("'ur5e': link 'shoulder_link': its <inertial> <mass value> is 1e300, beyond what f32 holds");
    screwbatch(["fk", "--robot", s(&heavy), "--q", s(&q), "--out", s(&out), "--precision", "f32"]).run().ok();
    // Gravity and the inputs beside q.
    let dynamics = ["dynamics", "--algo", "rnea", "--robot", "ur5e", "--q", s(&q), "--out", s(&out)];
    screwbatch(dynamics.iter().chain(&["--precision", "f32", "--gravity", "1e300 0 0"]))
        .run()
        .refused("--gravity 1e300 0 0: beyond what f32 holds (|g| ≤ 3.4028235e38 m/s²)");
    screwbatch(dynamics.iter().chain(&["--precision", "f64", "--gravity", "1e300 0 0"])).run().ok();
    let qd = dir.path().join("qd.npy");
    npy(&qd, 6, &[0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, -1e300, 0.1, 0.1, 0.1]);
    screwbatch(dynamics.iter().chain(&["--precision", "f32", "--qd", s(&qd)]))
        .run()
        .refused("qd.npy: row 1, joint 'elbow_joint': -1e300 is beyond what f32 holds");
    // Targets, and the bodies' time step.
    let targets = dir.path().join("targets.npy");
    let mut far_pose = identities(2);
    far_pose[16 + 3] = 1e300;
    npy::write(&targets, &[2, 4, 4], &far_pose).unwrap();
    screwbatch(["ik", "--robot", "ur5e", "--targets", s(&targets), "--out", s(&out), "--precision", "f32"])
        .run()
        .refused("targets: pose 1: entry (0, 3) is 1e300, beyond what f32 holds");
    let b = dir.path().join("b");
    let bodies = ["bodies", "--bodies", "4", "--steps", "2", "--backend", "cpu", "--out", s(&b)];
    screwbatch(bodies.iter().chain(&["--dt", "1e300"])).run().refused("--dt 1e300: beyond what f32 holds");
    screwbatch(bodies.iter().chain(&["--gravity", "0 -1e39 0"]))
        .run()
        .refused("--gravity 0 -1e39 0: beyond what f32 holds");

    no_temporaries(dir.path());
}

/// Every numeric option states its range and is checked against it, naming its flag.
#[test]
fn numeric_options_are_checked_against_their_range() {
    let dir = tempfile::tempdir().unwrap();
    let ws = dir.path().join("ws");
    let workspace = ["workspace", "--backend", "cpu", "--quiet", "--out", s(&ws)];
    for (flag, value, fragment) in [
        ("--sigma-threshold", "nan", "--sigma-threshold NaN: "),
        ("--sigma-threshold", "-1", "--sigma-threshold -1: "),
        ("--sigma-threshold", "inf", "--sigma-threshold inf: "),
        ("--voxel", "0", "--voxel 0: "),
        ("--voxel", "-0.02", "--voxel -0.02: "),
        (
            "--voxel",
            "1e300",
            "--voxel 1e300: the voxel size must be a length in metres above 0, at most 1000",
        ),
        ("--tolerance", "1", "--tolerance 1: "),
        ("--tolerance", "nan", "--tolerance NaN: "),
        ("--samples", "0", "--samples 0: "),
        ("--samples", "4.5", "invalid value '4.5' for '--samples <SAMPLES>': not a whole number"),
        ("--samples", "1e-3", "invalid value '1e-3' for '--samples <SAMPLES>': not a whole number"),
        ("--samples", "-1", "invalid value '-1' for '--samples <SAMPLES>': negative"),
        ("--samples", "1e10", "--samples 10000000000: at most 4294967295"),
        ("--max-samples", "10", "--max-samples 10: "),
        ("--seed", "1e20", "invalid value '1e20' for '--seed <SEED>': more than 18446744073709551615"),
    ] {
        let samples: &[&str] = if flag == "--samples" { &[] } else { &["--samples", "1000"] };
        screwbatch(workspace.iter().chain(samples).chain(&[flag, value])).run().refused(fragment);
        assert!(!ws.exists(), "{flag} {value}");
    }
    let cap = dir.path().join("cap");
    let capability = ["capability", "--backend", "cpu", "--quiet", "--out", s(&cap)];
    for (flag, value, fragment) in [
        ("--voxel", "nan", "--voxel NaN: "),
        ("--tolerance", "0", "--tolerance 0: "),
        ("--samples", "3", "--samples 3: "),
        ("--orientations", "4294967295x1", "--orientations 4294967295x1: "),
        ("--orientations", "12x0", "--orientations 12x0: "),
    ] {
        let samples: &[&str] = if flag == "--samples" { &[] } else { &["--samples", "4096"] };
        screwbatch(capability.iter().chain(samples).chain(&[flag, value])).run().refused(fragment);
    }
    let q = dir.path().join("q.npy");
    npy(&q, 7, &panda_q(3));
    let out = dir.path().join("out.npy");
    let b = dir.path().join("b");
    for (args, fragment) in [
        (
            vec!["fk", "--q", s(&q), "--out", s(&out), "--block-rows", "0"],
            "invalid value '0' for '--block-rows <ROWS>': give 1 to 16777216",
        ),
        (vec!["fk", "--q", s(&q), "--out", s(&out), "--block-rows", "1e12"], "give 1 to 16777216"),
        (
            vec!["ik", "--targets", s(&q), "--out", s(&out), "--seeds", "0"],
            "invalid value '0' for '--seeds <SEEDS>'",
        ),
        (vec!["ik", "--targets", s(&q), "--out", s(&out), "--seeds", "2.5"], "not a whole number"),
        (vec!["bodies", "--bodies", "0", "--out", s(&b)], "invalid value '0' for '--bodies <BODIES>'"),
        (
            vec!["bodies", "--bodies", "10", "--steps", "0", "--backend", "cpu", "--out", s(&b)],
            "--steps 0: give 1 to 16,777,216 steps",
        ),
        (
            vec!["bodies", "--bodies", "10", "--dt", "-1", "--backend", "cpu", "--out", s(&b)],
            "--dt -1: the time step must be positive and finite",
        ),
        (vec!["bodies", "--bodies", "10", "--dt", "nan", "--backend", "cpu", "--out", s(&b)], "--dt NaN: "),
        (
            vec!["bench", "--seconds", "nan"],
            "invalid value 'nan' for '--seconds <SECONDS>': give a number above 0, at most 3600",
        ),
        (vec!["bench", "--seconds", "-1"], "invalid value '-1' for '--seconds <SECONDS>'"),
        (vec!["bench", "--sizes", "1000,0"], "invalid value '0' for '--sizes <SIZES>'"),
        (vec!["bench", "--sizes", "1e9"], "give 1 to 100000000"),
        (vec!["bench", "--ik-seeds", "0"], "invalid value '0' for '--ik-seeds <IK_SEEDS>'"),
        (
            vec!["redundancy", "--target-q", "0 0 0 -1 0 1 0", "--seeds", "0", "--out", s(&b)],
            "invalid value '0' for '--seeds <SEEDS>'",
        ),
        (
            vec!["dynamics", "--algo", "rnea", "--q", s(&q), "--out", s(&out), "--gravity", "0 0 nan"],
            "--gravity '0 0 nan': give 3 finite numbers",
        ),
    ] {
        screwbatch(&args).run().refused(fragment);
    }
    assert!(!out.exists() && !b.exists() && !cap.exists());
    // Counts as the README writes them.
    let ws2 = dir.path().join("ws2");
    let args =
        ["workspace", "--backend", "cpu", "--samples", "4e3", "--max-samples", "1e4", "--seed", "1_000"];
    screwbatch(args.iter().chain(&["--quiet", "--out", s(&ws2)])).run().ok();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(ws2.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        (summary["samples"].as_u64(), summary["seed"].as_u64()),
        (Some(4000), Some(1000)),
        "{summary}"
    );
}

/// Robot files: a Latin-1 file that declares it is read; one that is not UTF-8 names its line
/// and byte; an endless file is refused once past the size a URDF takes; a huge mimic
/// multiplier is printed short.
#[test]
fn robot_files_in_other_encodings_and_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let text = screwbatch::model::builtin::urdf_source("ur5e").unwrap();
    let latin = text
        .replacen(r#"<?xml version="1.0"?>"#, r#"<?xml version="1.0" encoding="ISO-8859-1"?>"#, 1)
        .replacen(r#"name="ur5e""#, "name=\"ur5e_caf\u{e9}\"", 1);
    assert!(latin.contains("ISO-8859-1") && latin.contains("caf\u{e9}"));
    // Each character one byte (all are below 256).
    let bytes: Vec<u8> = latin.chars().map(|c| c as u32 as u8).collect();
    let (latin1, not_utf8) = (dir.path().join("latin1.urdf"), dir.path().join("not_utf8.urdf"));
    std::fs::write(&latin1, &bytes).unwrap();
    let line = 1 + text[..text.find(r#"name="ur5e""#).unwrap()].matches('\n').count();
    let plain: Vec<u8> = text
        .replacen(r#"name="ur5e""#, "name=\"ur5e_caf\u{e9}\"", 1)
        .chars()
        .map(|c| c as u32 as u8)
        .collect();
    std::fs::write(&not_utf8, &plain).unwrap();
    let offset = plain.iter().position(|&b| b == 0xe9).unwrap();
    screwbatch(["info", "--robot", s(&latin1)]).run().ok();
    let o = screwbatch(["info", "--robot", s(&latin1)]).run();
    assert!(o.stdout.contains("robot ur5e_caf\u{e9}: 6 joints"), "{}", o.stdout);
    screwbatch(["info", "--robot", s(&not_utf8)])
        .run()
        .refused(&format!("not_utf8.urdf: malformed URDF: line {line}, byte {offset} (0xe9): not UTF-8"));
    screwbatch(["info", "--robot", "/dev/zero"]).run().refused("/dev/zero: malformed URDF: more than 67108864 bytes, past the 67108864 that a URDF file is read up to");
    let huge = dir.path().join("huge.urdf");
    std::fs::File::create(&huge).unwrap().set_len(1 << 40).unwrap(); // sparse: no disk taken
    screwbatch(["info", "--robot", s(&huge)]).run().refused(
        "huge.urdf: malformed URDF: 1099511627776 bytes, past the 67108864 that a URDF file is read up to",
    );
    // A mimic multiplier of 1e300, printed short wherever it is printed.
    let panda = screwbatch::model::builtin::urdf_source("panda").unwrap();
    let mimic = dir.path().join("mimic.urdf");
    let from = r#"<mimic joint="panda_finger_joint1"/>"#;
    assert!(panda.contains(from));
    std::fs::write(
        &mimic,
        panda.replacen(from, r#"<mimic joint="panda_finger_joint1" multiplier="1e300"/>"#, 1),
    )
    .unwrap();
    let o = screwbatch(["info", "--robot", s(&mimic), "--tip", "panda_rightfinger"]).run();
    o.ok();
    assert!(o.stdout.contains("follows panda_finger_joint1 (#8) × 1e300 + 0"), "{}", o.stdout);
    assert!(!o.stdout.contains("0000000000"), "{}", o.stdout);
    let q = dir.path().join("q.npy");
    npy(&q, 8, &[0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.01]);
    let fk = ["fk", "--robot", s(&mimic), "--tip", "panda_rightfinger", "--q", s(&q), "--out"];
    let out = dir.path().join("out.npy");
    screwbatch(fk.iter().chain(&[s(&out), "--precision", "f32"]))
        .run()
        .refused("joint 'panda_finger_joint2': its <mimic multiplier> is 1e300, beyond what f32 holds");
    let o = screwbatch(fk.iter().chain(&[s(&out), "--backend", "cpu-ref"])).run();
    o.refused(
        "panda_finger_joint2' (which follows 'panda_finger_joint1': 1.0000000000000001e298 is outside the limits [0, 0.04]",
    );
}

/// A study's files read back (`reach`, `merge`): numbers out of range are reported as they are,
/// never cast into range, and a summary is read only up to the size one takes.
#[test]
fn study_files_read_back_report_values_as_they_are() {
    let dir = tempfile::tempdir().unwrap();
    let map = small_map(dir.path());
    let poses = dir.path().join("poses.npy");
    npy::write(&poses, &[2, 4, 4], &identities(2)).unwrap();
    let out = dir.path().join("out.npy");
    let reach =
        |map: &Path| screwbatch(["reach", "--map", s(map), "--poses", s(&poses), "--out", s(&out)]).run();
    reach(&map).ok();
    std::fs::remove_file(&out).unwrap();
    let copy = |name: &str| {
        let to = dir.path().join(name);
        std::fs::create_dir(&to).unwrap();
        for f in ["summary.json", "reachability.npy", "bitsets.npy"] {
            std::fs::copy(map.join(f), to.join(f)).unwrap();
        }
        to
    };
    // A voxel index of 1e18 (once reported as 4294967295, the saturated cast), and a count of -1.
    let table_path = map.join("reachability.npy");
    let table = npy::read(&table_path).unwrap();
    for (name, column, value, fragment) in [
        ("voxel", 0, 1e18, "reachability.npy: row 0: voxel is 1e18: not a whole number from 0 to"),
        ("count", 9, -1.0, "reachability.npy: row 0: count is -1: not a whole number from 0 to"),
        ("half", 0, 0.5, "reachability.npy: row 0: voxel is 0.5: not a whole number"),
    ] {
        let bad = copy(name);
        let mut data = table.data.clone();
        data[column] = value;
        npy::write(&bad.join("reachability.npy"), &table.shape, &data).unwrap();
        reach(&bad).refused(fragment);
    }
    // A bit past the map's 12 cells, in the one word of a voxel: it would count a cell the map
    // does not have (D above 1).
    let bad = copy("spare_bit");
    let (shape, mut bits) = npy::read_u32(&map.join("bitsets.npy")).unwrap();
    bits[0] |= 1 << 20;
    npy::write_u32(&bad.join("bitsets.npy"), &shape, &bits).unwrap();
    reach(&bad).refused("bitsets.npy: row 0: bits set past the map's 12 cells");
    // The summary's grid and counts.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(map.join("summary.json")).unwrap()).unwrap();
    for (name, edit, fragment) in [
        (
            "dims",
            ("grid", "dims", serde_json::json!([1e18, 2, 2])),
            "grid.dims[0] is 1e18: not a whole number from 0 to 100000",
        ),
        (
            "dims_big",
            ("grid", "dims", serde_json::json!([100000, 100000, 100000])),
            "grid.dims [100000, 100000, 100000]: more voxels than",
        ),
        ("voxel0", ("grid", "voxel", serde_json::json!(0.0)), "grid.voxel is 0: not a voxel edge in metres"),
        (
            "rolls",
            ("orientations", "rolls", serde_json::json!(-3)),
            "orientations.rolls is -3: not a whole number",
        ),
        (
            "directions",
            ("orientations", "directions", serde_json::json!(4294967295u64)),
            "summary.json: orientations = 4294967295x1: the directions are HEALPix pixels",
        ),
    ] {
        let bad = copy(name);
        let mut s2 = summary.clone();
        s2[edit.0][edit.1] = edit.2;
        std::fs::write(bad.join("summary.json"), serde_json::to_string(&s2).unwrap()).unwrap();
        reach(&bad).refused(fragment);
    }
    // A summary past the size one takes, and one that is a FIFO fed forever.
    let big = copy("big");
    std::fs::File::create(big.join("summary.json")).unwrap().set_len(1 << 40).unwrap();
    reach(&big).refused("summary.json: cannot read: 1099511627776 bytes, past the 67108864 read here");
    let endless = copy("endless");
    std::fs::remove_file(endless.join("summary.json")).unwrap();
    let _feeder = Feeder::new(&endless.join("summary.json"), vec![b' '; 65 << 20]);
    reach(&endless)
        .refused("summary.json: cannot read: more than 67108864 bytes, past the 67108864 read here");
    assert!(!out.exists());
    no_temporaries(dir.path());
}

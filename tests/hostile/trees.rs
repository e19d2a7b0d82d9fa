//! Whole trees (`--frames`, `--fext`, `--base free|planar`) against hostile robots and batches:
//! files a tree cannot take refused by joint or link, trees of 2000 links in bounded time,
//! configurations, frames, wrenches, weights and targets refused by file, row and coordinate
//! (in the file's rows, whatever the block), results that would not be finite refused, and no
//! output left behind by a refusal.

use std::path::{Path, PathBuf};

use super::harness::*;
use super::npy_files::raw_npy;
use screwbatch::io::npy;

const SOLO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/urdf/solo12.urdf");
const G1: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/urdf/g1_29dof_rev_1_0_with_inspire_hand_DFQ.urdf");
/// Solo-12 on a free base: its coordinates, velocities and links.
const SOLO_NQ: usize = 19;
const SOLO_LINKS: usize = 17;

const INERTIA: &str = r#"<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;

fn link(name: &str) -> String {
    format!("<link name=\"{name}\">{INERTIA}</link>\n")
}

/// A joint of `kind` from `parent` to `child`, 0.1 m up, with `extra` inside (by default a z
/// axis and limits of ±1).
fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: Option<&str>) -> String {
    let extra =
        extra.unwrap_or(r#"<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#);
    format!(
        "<joint name=\"{name}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"{child}\"/><origin xyz=\"0 0 0.1\"/>{extra}</joint>\n"
    )
}

fn robot(dir: &Path, name: &str, body: &str) -> PathBuf {
    let path = dir.join(format!("{name}.urdf"));
    std::fs::write(&path, format!("<robot name=\"{name}\">\n{body}</robot>\n")).unwrap();
    path
}

/// `n` rows of `nq` coordinates at zero, a free base's quaternion (columns 3..7) at the identity.
fn free_rows(n: usize, nq: usize) -> Vec<f64> {
    (0..n).flat_map(|_| (0..nq).map(|c| if c == 3 { 1.0 } else { 0.0 })).collect()
}

fn f64_bytes(x: &[f64]) -> Vec<u8> {
    x.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// Refused with `fragment`, and nothing left in `dir` but what was there.
fn refused_leaving_nothing(dir: &Path, args: &[&str], fragment: &str) -> Outcome {
    let before = listing(dir);
    let o = screwbatch(args).run();
    o.refused(fragment);
    unchanged(dir, &before);
    o
}

/// A robot whose root has no joint: a single link, on each base. On a fixed base nothing moves,
/// which is refused by name (its dynamics once divided by zero); free and planar, the body moves.
#[test]
fn a_single_link_is_refused_on_a_fixed_base_and_moves_on_the_others() {
    let dir = tempfile::tempdir().unwrap();
    let single = robot(dir.path(), "single", &link("body"));
    let star = robot(
        dir.path(),
        "star",
        &(link("a")
            + &link("b")
            + &link("c")
            + &joint("f1", "fixed", "a", "b", Some(""))
            + &joint("f2", "fixed", "a", "c", Some(""))),
    );
    let (q, out) = (dir.path().join("q.npy"), dir.path().join("out.npy"));
    npy(&q, 7, &free_rows(2, 7));
    for urdf in [&single, &star] {
        for args in [
            vec!["fk", "--frames", "all", "--q", s(&q)],
            vec!["dynamics", "--algo", "crba", "--q", s(&q)],
            vec!["dynamics", "--algo", "rnea", "--q", s(&q)],
            vec!["ik", "--frames", "b", "--targets", s(&q)],
        ] {
            let args: Vec<&str> = args.into_iter().chain(["--robot", s(urdf), "--out", s(&out)]).collect();
            refused_leaving_nothing(dir.path(), &args, "has no moving joint");
        }
    }
    screwbatch(["info", "--robot", s(&star)])
        .run()
        .refused("star.urdf: the tree of 'a' has no moving joint, so nothing moves on a fixed base")
        .said("error: --base fixed: ");
    for (base, nq, nv) in [("free", 7, 6), ("planar", 3, 3)] {
        npy(&q, nq, &free_rows(2, nq)[..2 * nq]);
        let base_args = ["--robot", s(&single), "--base", base, "--q", s(&q), "--out", s(&out)];
        screwbatch(["fk", "--frames", "all"].iter().chain(&base_args)).run().ok();
        assert_eq!(npy::read(&out).unwrap().shape, [2, 1, 4, 4]);
        for algo in ["rnea", "crba", "aba"] {
            screwbatch(["dynamics", "--algo", algo].iter().chain(&base_args)).run().ok();
            let shape = npy::read(&out).unwrap().shape;
            assert_eq!(shape[..2], [2, nv], "{algo} {base}");
        }
    }
    no_temporaries(dir.path());
}

/// The joints a tree takes and those it refuses, each by name: a floating joint inside the file
/// and a planar one without an axis are the tree's (on a fixed base too, with no tip: a chain
/// cannot take them); a planar joint of another plane, a spherical joint, a mimic cycle and a
/// mimic of a floating joint are refused; a mimic of another tree's joint moves on its own, and
/// a file of two trees keeps the larger, each with a warning.
#[test]
fn the_joints_a_tree_cannot_take_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let three = |name: &str, kind: &str, extra: &str| {
        let body = link("a")
            + &link("b")
            + &link("c")
            + &joint("j1", kind, "a", "b", Some(extra))
            + &joint("j2", "revolute", "b", "c", None);
        robot(dir.path(), name, &body)
    };
    let floating = three("floating", "floating", "");
    let planar = three("planar", "planar", "");
    let planar_x = three("planar_x", "planar", r#"<axis xyz="1 0 0"/>"#);
    let spherical = three("spherical", "spherical", "");
    let info =
        |urdf: &Path, base: &str| screwbatch(["info", "--json", "--robot", s(urdf), "--base", base]).run();
    for base in ["fixed", "free", "planar"] {
        info(&floating, base).ok();
        info(&planar, base).ok();
        info(&planar_x, base).refused("planar_x.urdf: joint 'j1': a planar joint with axis [1.0, 0.0, 0.0]");
    }
    // On a fixed base without a tip the file is its tree: a floating joint inside it is 6 + 1 + 1.
    let report: serde_json::Value = serde_json::from_str(&info(&floating, "fixed").stdout).unwrap();
    assert_eq!((report["nq"].as_u64(), report["nv"].as_u64()), (Some(8), Some(7)), "{report}");
    screwbatch(["info", "--robot", s(&floating), "--tip", "c"])
        .run()
        .refused("floating.urdf: joint 'j1': a floating joint, which a chain to a tip ('c') cannot take");
    info(&spherical, "free")
        .refused("spherical.urdf: joint 'j1': a spherical joint, which the tree does not take");

    let mimic = |name: &str, body: String| robot(dir.path(), name, &body);
    let cycle = mimic(
        "cycle",
        link("a")
            + &link("b")
            + &link("c")
            + &joint("j1", "revolute", "a", "b", Some(r#"<axis xyz="0 0 1"/><mimic joint="j2"/>"#))
            + &joint("j2", "revolute", "b", "c", Some(r#"<axis xyz="0 0 1"/><mimic joint="j1"/>"#)),
    );
    let of_floating = mimic(
        "of_floating",
        link("a")
            + &link("b")
            + &link("c")
            + &joint("j1", "floating", "a", "b", Some(""))
            + &joint("j2", "revolute", "b", "c", Some(r#"<axis xyz="0 0 1"/><mimic joint="j1"/>"#)),
    );
    let other_tree = mimic(
        "other_tree",
        link("a")
            + &link("b")
            + &link("c")
            + &link("x")
            + &link("y")
            + &joint("ja", "revolute", "a", "b", None)
            + &joint("jb", "revolute", "b", "c", Some(r#"<axis xyz="0 0 1"/><mimic joint="jx"/>"#))
            + &joint("jx", "revolute", "x", "y", None),
    );
    for base in ["fixed", "free"] {
        info(&cycle, base).refused("cycle.urdf: joint 'j1': its <mimic> elements form a cycle");
        let o = info(&other_tree, base).ok().stderr.clone();
        assert!(o.contains("joint 'jb' mimics 'jx', which is not in the robot's tree"), "{o}");
        assert!(
            o.contains("the robot is the largest, the tree of 'a' (3 links), and the trees of 'x' (2 links)"),
            "{o}"
        );
    }
    info(&of_floating, "free").refused("of_floating.urdf: joint 'j2': it mimics 'j1', a floating joint");
}

/// Numbers of the file that the tree uses: a non-finite origin is refused by its joint; origins
/// whose sum overflows f64 are refused at the frame whose pose would not be finite; a NaN
/// inertia leaves the kinematics working and the dynamics refused by its link.
#[test]
fn the_numbers_of_a_file_are_refused_where_the_tree_uses_them() {
    let dir = tempfile::tempdir().unwrap();
    let (q, out) = (dir.path().join("q.npy"), dir.path().join("out.npy"));
    let chain = |origin: &str| {
        link("a")
            + &link("b")
            + &link("c")
            + &joint("j1", "revolute", "a", "b", None).replace("0 0 0.1", origin)
            + &joint("j2", "revolute", "b", "c", None).replace("0 0 0.1", origin)
    };
    let infinite = robot(dir.path(), "infinite", &chain("0 0 1e400"));
    let nan = robot(dir.path(), "nan", &chain("nan 0 0"));
    let huge = robot(dir.path(), "huge", &chain("1e308 0 0"));
    // The inf and NaN of a tree left out are not read.
    let elsewhere = robot(
        dir.path(),
        "elsewhere",
        &(chain("0 0 0.1")
            + &link("x")
            + &link("y")
            + &joint("jx", "revolute", "x", "y", None).replace("0 0 0.1", "nan 0 0")),
    );
    npy(&q, 9, &free_rows(2, 9));
    for (urdf, fragment) in [(&infinite, "joint 'j1': line"), (&nan, "joint 'j1': line")] {
        for base in ["fixed", "free"] {
            let args =
                ["fk", "--frames", "all", "--robot", s(urdf), "--base", base, "--q", s(&q), "--out", s(&out)];
            refused_leaving_nothing(dir.path(), &args, fragment).said("is not finite");
        }
    }
    screwbatch([
        "fk",
        "--frames",
        "all",
        "--robot",
        s(&elsewhere),
        "--base",
        "free",
        "--q",
        s(&q),
        "--out",
        s(&out),
    ])
    .run()
    .ok()
    .said("the trees of 'x' (2 links) are left out");
    std::fs::remove_file(&out).unwrap();
    for backend in ["cpu", "cpu-ref"] {
        let args = [
            "fk",
            "--frames",
            "all",
            "--robot",
            s(&huge),
            "--base",
            "free",
            "--backend",
            backend,
            "--q",
            s(&q),
            "--out",
            s(&out),
        ];
        let o = refused_leaving_nothing(dir.path(), &args, "");
        assert!(
            o.stderr.contains("row 0: the pose of frame 'c' is not finite")
                || o.stderr.contains("beyond what f32 holds"),
            "{o:#?}"
        );
    }

    // Origins that f32 holds one by one, and not summed: the fast path refuses the tree by the
    // link too far; f64 computes it.
    let far = robot(dir.path(), "far", &chain("5e37 0 0"));
    let q32 = dir.path().join("q32.npy");
    let rows32: Vec<u8> = free_rows(2, 9).iter().flat_map(|x| (*x as f32).to_le_bytes()).collect();
    raw_npy(&q32, "<f4", false, &[2, 9], &rows32);
    let args = [
        "fk",
        "--frames",
        "all",
        "--robot",
        s(&far),
        "--base",
        "free",
        "--backend",
        "cpu",
        "--q",
        s(&q32),
        "--out",
        s(&out),
    ];
    refused_leaving_nothing(dir.path(), &args, "'far': the distance of link 'c' from the world")
        .said("beyond what f32 holds");
    let args = [
        "fk",
        "--frames",
        "all",
        "--robot",
        s(&far),
        "--base",
        "free",
        "--backend",
        "cpu-ref",
        "--q",
        s(&q),
        "--out",
        s(&out),
    ];
    screwbatch(args).run().ok();
    std::fs::remove_file(&out).unwrap();

    let nan_mass = INERTIA.replace("value=\"1\"", "value=\"nan\"");
    let body = link("a")
        + &format!("<link name=\"b\">{nan_mass}</link>")
        + &link("c")
        + &link("d")
        + &joint("j1", "revolute", "a", "b", None)
        + &joint("j2", "revolute", "b", "c", None)
        + &joint("j3", "revolute", "b", "d", None);
    let nan_inertia = robot(dir.path(), "nan_inertia", &body);
    npy(&q, 3, &[0.0; 6]);
    for backend in ["cpu", "cpu-ref"] {
        let common = ["--robot", s(&nan_inertia), "--backend", backend, "--q", s(&q), "--out", s(&out)];
        screwbatch(["fk", "--frames", "all"].iter().chain(&common)).run().ok();
        screwbatch(
            ["fk", "--frames", "c", "--jacobian", "body", "--jacobian-out", s(&dir.path().join("j.npy"))]
                .iter()
                .chain(&common),
        )
        .run()
        .ok();
        std::fs::remove_file(&out).unwrap();
        for algo in ["rnea", "crba", "aba"] {
            let args: Vec<&str> = ["dynamics", "--algo", algo].iter().chain(&common).copied().collect();
            refused_leaving_nothing(dir.path(), &args, "nan_inertia: link 'b': line 3: <mass value=\"nan\">");
        }
    }
    no_temporaries(dir.path());
}

/// 2000 links in a chain and in a star: loaded, and every frame's pose, a tip's Jacobian and the
/// dynamics computed, on both CPU backends, within the case's time and memory (no recursion
/// that a deep tree would overflow, nothing quadratic in the links that hurts).
#[test]
fn trees_of_two_thousand_links_load_and_compute() {
    let dir = tempfile::tempdir().unwrap();
    let n = 2000;
    let links: String = (0..=n).map(|k| link(&format!("l{k}"))).collect();
    let chain: String = (1..=n)
        .map(|k| joint(&format!("j{k}"), "revolute", &format!("l{}", k - 1), &format!("l{k}"), None))
        .collect();
    let star: String =
        (1..=n).map(|k| joint(&format!("j{k}"), "revolute", "l0", &format!("l{k}"), None)).collect();
    let (q, out) = (dir.path().join("q.npy"), dir.path().join("out.npy"));
    npy(&q, n + 7, &free_rows(2, n + 7));
    for (name, joints) in [("chain", chain), ("star", star)] {
        let urdf = robot(dir.path(), name, &(links.clone() + &joints));
        let o = screwbatch(["info", "--json", "--robot", s(&urdf), "--base", "free"]).run();
        o.ok();
        assert!(o.elapsed.as_secs() < 20, "{name}: info took {:?}", o.elapsed);
        for backend in ["cpu", "cpu-ref"] {
            let common =
                ["--robot", s(&urdf), "--base", "free", "--backend", backend, "--q", s(&q), "--out", s(&out)];
            let j = dir.path().join("j.npy");
            for args in [
                vec!["fk", "--frames", "all"],
                vec!["fk", "--frames", "l2000", "--jacobian", "world-aligned", "--jacobian-out", s(&j)],
                vec!["dynamics", "--algo", "rnea"],
                vec!["dynamics", "--algo", "crba"],
                vec!["dynamics", "--algo", "aba"],
            ] {
                let o = screwbatch(args.iter().chain(&common)).run();
                o.ok();
                assert!(o.elapsed.as_secs() < 30, "{name} {backend} {args:?} took {:?}", o.elapsed);
            }
        }
    }
    no_temporaries(dir.path());
}

/// Free-base quaternions: zero, NaN, huge and off unit norm by 2e-6 are refused, naming the file,
/// the row (the file's, in any block) and the joint; off by 5e-7 is accepted, in float64 and
/// float32 alike. A planar angle of 1e10 is refused on the f32 path by name, and computed in f64.
#[test]
fn configurations_of_a_free_or_planar_base_are_checked_by_row() {
    let dir = tempfile::tempdir().unwrap();
    let (q, out) = (dir.path().join("q.npy"), dir.path().join("out.npy"));
    let with = |column: usize, value: f64| {
        let mut rows = free_rows(6, SOLO_NQ);
        if column == 3 {
            rows[5 * SOLO_NQ + 3..5 * SOLO_NQ + 7].fill(0.0);
        }
        rows[5 * SOLO_NQ + column] = value;
        rows
    };
    let cases = [
        (
            with(3, 0.0),
            "row 5, joint 'root_joint': its quaternion (qw qx qy qz) has norm 0, not 1 (within 1e-6)",
        ),
        (with(4, f64::NAN), "row 5, joint 'root_joint.qx': value is NaN, not finite"),
        (with(4, 1e300), "row 5, joint 'root_joint': its quaternion (qw qx qy qz) has norm inf"),
        (with(3, 1.0 + 2e-6), "row 5, joint 'root_joint': its quaternion (qw qx qy qz) has norm 1.000002"),
    ];
    for (rows, fragment) in &cases {
        npy(&q, SOLO_NQ, rows);
        for backend in ["cpu", "cpu-ref"] {
            for block in ["2", "4096"] {
                let fk = ["fk", "--frames", "all", "--backend", backend, "--block-rows", block];
                let dynamics = ["dynamics", "--algo", "rnea", "--backend", backend, "--block-rows", block];
                for command in [&fk[..], &dynamics[..]] {
                    let args: Vec<&str> = command
                        .iter()
                        .copied()
                        .chain(["--robot", SOLO, "--base", "free", "--q", s(&q), "--out", s(&out)])
                        .collect();
                    refused_leaving_nothing(dir.path(), &args, &format!("q.npy: {fragment}"));
                }
            }
        }
    }
    let near = with(3, 1.0 + 5e-7);
    npy(&q, SOLO_NQ, &near);
    let q32 = dir.path().join("q32.npy");
    let near32: Vec<u8> = near.iter().flat_map(|x| (*x as f32).to_le_bytes()).collect();
    raw_npy(&q32, "<f4", false, &[6, SOLO_NQ as u64], &near32);
    for file in [&q, &q32] {
        for backend in ["cpu", "cpu-ref"] {
            let args = [
                "fk",
                "--frames",
                "all",
                "--robot",
                SOLO,
                "--base",
                "free",
                "--backend",
                backend,
                "--q",
                s(file),
                "--out",
                s(&out),
            ];
            screwbatch(args).run().ok();
            assert_eq!(npy::read(&out).unwrap().shape, [6, SOLO_LINKS, 4, 4]);
        }
    }

    // Planar: x y θ, then the 12 joints.
    let mut planar = vec![0.0; 2 * 15];
    planar[15 + 2] = 1e10;
    let p64 = dir.path().join("p64.npy");
    npy(&p64, 15, &planar);
    let p32 = dir.path().join("p32.npy");
    let bytes: Vec<u8> = planar.iter().flat_map(|x| (*x as f32).to_le_bytes()).collect();
    raw_npy(&p32, "<f4", false, &[2, 15], &bytes);
    std::fs::remove_file(&out).unwrap();
    let args = [
        "fk",
        "--frames",
        "all",
        "--robot",
        SOLO,
        "--base",
        "planar",
        "--backend",
        "cpu",
        "--q",
        s(&p32),
        "--out",
        s(&out),
    ];
    refused_leaving_nothing(
        dir.path(),
        &args,
        "p32.npy: row 1, joint 'root_joint.theta': 1e10 is beyond what the f32 kernels reduce exactly",
    );
    let args = [
        "fk",
        "--frames",
        "all",
        "--robot",
        SOLO,
        "--base",
        "planar",
        "--backend",
        "cpu",
        "--q",
        s(&p64),
        "--out",
        s(&out),
    ];
    screwbatch(args).run().ok();
    no_temporaries(dir.path());
}

/// Batches of no rows: every tree command writes its empty outputs, of the right shapes.
#[test]
fn empty_batches_give_empty_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name);
    npy::write(&d("q.npy"), &[0, SOLO_NQ], &[]).unwrap();
    npy::write(&d("v.npy"), &[0, 18], &[]).unwrap();
    npy::write(&d("f.npy"), &[0, SOLO_LINKS, 6], &[]).unwrap();
    npy::write(&d("t.npy"), &[0, 2, 4, 4], &[]).unwrap();
    let (q, v, f, t, o) = (d("q.npy"), d("v.npy"), d("f.npy"), d("t.npy"), d("o.npy"));
    let (q, v, f, t, o) = (s(&q), s(&v), s(&f), s(&t), s(&o));
    let solo = ["--robot", SOLO, "--base", "free"];
    let cases: Vec<(Vec<&str>, Vec<usize>)> = vec![
        (vec!["fk", "--frames", "all", "--q", q, "--out", o], vec![0, SOLO_LINKS, 4, 4]),
        (vec!["dynamics", "--algo", "rnea", "--q", q, "--qd", v, "--fext", f, "--out", o], vec![0, 18]),
        (vec!["dynamics", "--algo", "crba", "--q", q, "--out", o], vec![0, 18, 18]),
        (vec!["dynamics", "--algo", "aba", "--q", q, "--fext", f, "--out", o], vec![0, 18]),
        (vec!["ik", "--frames", "FL_FOOT,HR_FOOT", "--targets", t, "--out", o], vec![0, SOLO_NQ]),
    ];
    for (args, shape) in cases {
        screwbatch(args.iter().chain(&solo)).run().ok();
        assert_eq!(npy::read(&d("o.npy")).unwrap().shape, shape, "{args:?}");
        std::fs::remove_file(d("o.npy")).unwrap();
    }
    no_temporaries(dir.path());
}

/// `--frames` as a hostile user writes it: empty, commas only, `all` among names, a name with
/// a space, a name twice, a trailing comma. Each is refused by the flag, before any output.
#[test]
fn frames_that_name_nothing_or_twice_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (q, out) = (dir.path().join("q.npy"), dir.path().join("out.npy"));
    npy(&q, SOLO_NQ, &free_rows(2, SOLO_NQ));
    npy::write(&dir.path().join("t.npy"), &[2, 1, 4, 4], &[0.0; 32]).unwrap();
    for (frames, fragment) in [
        ("", "--frames '': name at least one frame, or all"),
        (",", "--frames ',': name at least one frame, or all"),
        (
            "all,FL_FOOT",
            "--frames all,FL_FOOT: 'all' names every frame: it cannot be combined with link names",
        ),
        ("FL FOOT", "--frames FL FOOT: 'FL FOOT' is not a link of 'solo'"),
        ("FL_FOOT,FL_FOOT", "'FL_FOOT' is named twice"),
        ("FL_FOOT,", "--frames FL_FOOT,: name 2 is empty"),
    ] {
        for command in ["fk", "ik"] {
            let input = if command == "fk" { "--q" } else { "--targets" };
            let file = if command == "fk" { q.clone() } else { dir.path().join("t.npy") };
            let args = [
                command,
                "--frames",
                frames,
                input,
                s(&file),
                "--robot",
                SOLO,
                "--base",
                "free",
                "--out",
                s(&out),
            ];
            refused_leaving_nothing(dir.path(), &args, fragment);
        }
    }
}

/// `--fext` that is not N rows of a wrench per link: a NaN (named by the file's row, the link and
/// the component, in any block), another shape, another N; Fortran order reads as C order does.
#[test]
fn external_wrenches_are_checked_by_row_and_link() {
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name);
    npy(&d("q.npy"), SOLO_NQ, &free_rows(6, SOLO_NQ));
    let per = SOLO_LINKS * 6;
    let mut nan = vec![0.0; 6 * per];
    nan[5 * per + 3 * 6 + 2] = f64::NAN;
    npy::write(&d("nan.npy"), &[6, SOLO_LINKS, 6], &nan).unwrap();
    npy::write(&d("five.npy"), &[6, SOLO_LINKS, 5], &vec![0.0; 6 * SOLO_LINKS * 5]).unwrap();
    npy::write(&d("rows.npy"), &[3, SOLO_LINKS, 6], &vec![0.0; 3 * per]).unwrap();
    npy::write(&d("flat.npy"), &[6, per], &vec![0.0; 6 * per]).unwrap();
    let out = d("out.npy");
    for algo in ["rnea", "aba"] {
        for (file, fragment) in [
            ("nan.npy", "nan.npy: row 5, link 'FL_LOWER_LEG' (frame 3), mz: NaN is not finite"),
            ("five.npy", "five.npy: shape [6, 17, 5], expected (N, 17, 6) external wrenches"),
            ("rows.npy", "rows.npy: 3 rows of external wrenches, but the configurations have 6"),
            ("flat.npy", "flat.npy: shape [6, 102], expected (N, 17, 6)"),
        ] {
            let (q, fext) = (d("q.npy"), d(file));
            for block in ["2", "4096"] {
                let args = [
                    "dynamics",
                    "--algo",
                    algo,
                    "--robot",
                    SOLO,
                    "--base",
                    "free",
                    "--q",
                    s(&q),
                    "--fext",
                    s(&fext),
                    "--block-rows",
                    block,
                    "--out",
                    s(&out),
                ];
                refused_leaving_nothing(dir.path(), &args, fragment);
            }
        }
    }
    // Element (i, l, c) of C index 102 i + 6 l + c lies at i + 6 (l + 17 c) in Fortran order.
    let c: Vec<f64> = (0..6 * per).map(|k| (k % 97) as f64 * 1e-2).collect();
    let fortran: Vec<f64> = (0..6)
        .flat_map(|k| (0..SOLO_LINKS).flat_map(move |l| (0..6).map(move |i| (i, l, k))))
        .map(|(i, l, k)| c[per * i + 6 * l + k])
        .collect();
    npy::write(&d("c.npy"), &[6, SOLO_LINKS, 6], &c).unwrap();
    raw_npy(&d("f.npy"), "<f8", true, &[6, SOLO_LINKS as u64, 6], &f64_bytes(&fortran));
    let mut results = Vec::new();
    for file in ["c.npy", "f.npy"] {
        let (q, fext) = (d("q.npy"), d(file));
        let args = [
            "dynamics",
            "--algo",
            "rnea",
            "--robot",
            SOLO,
            "--base",
            "free",
            "--q",
            s(&q),
            "--fext",
            s(&fext),
            "--out",
            s(&out),
        ];
        screwbatch(args).run().ok();
        results.push(npy::read(&out).unwrap().data);
    }
    assert_eq!(results[0], results[1]);
    no_temporaries(dir.path());
}

/// `--weights` a hostile user writes: negative (as a separate argument, which begins with a
/// hyphen), NaN, three numbers to a pair, all zero; refused by the flag before any output, even
/// for an empty batch. Targets that are not rigid are refused by the file, its row and the frame.
#[test]
fn weights_and_targets_of_several_frames_are_checked_before_any_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name);
    npy(&d("q.npy"), SOLO_NQ, &free_rows(6, SOLO_NQ));
    let feet = "FL_FOOT,HR_FOOT";
    let solo = ["--robot", SOLO, "--base", "free"];
    screwbatch(["fk", "--frames", feet, "--q", s(&d("q.npy")), "--out", s(&d("t.npy"))].iter().chain(&solo))
        .run()
        .ok();
    npy::write(&d("none.npy"), &[0, 2, 4, 4], &[]).unwrap();
    let out = d("out.npy");
    for targets in ["t.npy", "none.npy"] {
        for (weights, fragment) in [
            ("-1,0 1,1", "--weights -1: frame 'FL_FOOT': its position weight must be finite and ≥ 0"),
            ("1,nan 1,1", "--weights NaN: frame 'FL_FOOT': its orientation weight must be finite and ≥ 0"),
            ("1,1,1 1,1", "--weights '1,1,1 1,1': '1,1' is not a number"),
            ("0,0 0,0", "--weights 0: every weight is 0"),
            ("1,1", "--weights '1,1': 1 pairs for 2 frames"),
        ] {
            let targets = d(targets);
            let args = [
                "ik",
                "--frames",
                feet,
                "--targets",
                s(&targets),
                "--weights",
                weights,
                "--seeds",
                "2",
                "--out",
                s(&out),
            ];
            let args: Vec<&str> = args.iter().chain(&solo).copied().collect();
            refused_leaving_nothing(dir.path(), &args, fragment);
        }
    }
    let good = npy::read(&d("t.npy")).unwrap().data;
    let bad = |k: usize, entry: usize, value: f64| {
        let mut t = good.clone();
        t[k * 16 + entry] *= value;
        t
    };
    // Pose (row 5, frame 1) is k = 11; entries row-major.
    for (data, fragment) in [
        (bad(11, 0, 2.0), "row 5, frame 'HR_FOOT': the rotation block is not a rotation"),
        (bad(11, 3, f64::NAN), "row 5, frame 'HR_FOOT': entry (0, 3) is NaN, not finite"),
        (
            {
                let mut t = good.clone();
                t[10 * 16 + 12] = 1.0;
                t
            },
            "row 5, frame 'FL_FOOT': the last row is [1.0, 0.0, 0.0, 1.0]",
        ),
    ] {
        let bad = d("bad.npy");
        npy::write(&bad, &[6, 2, 4, 4], &data).unwrap();
        for block in ["2", "4096"] {
            let args = [
                "ik",
                "--frames",
                feet,
                "--targets",
                s(&bad),
                "--seeds",
                "1",
                "--block-rows",
                block,
                "--out",
                s(&out),
            ];
            let args: Vec<&str> = args.iter().chain(&solo).copied().collect();
            refused_leaving_nothing(dir.path(), &args, &format!("bad.npy: {fragment}"));
        }
    }
    no_temporaries(dir.path());
}

/// A header that claims more configurations of the G1 humanoid (63 frames) than any machine
/// holds, with a few rows of data: refused as truncated before a block is allocated, from a file
/// and from a FIFO, within the case's memory.
#[test]
fn a_huge_batch_of_every_frame_of_a_humanoid_is_refused_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let nq = 48;
    let payload = f64_bytes(&free_rows(2, nq));
    let file = dir.path().join("huge.npy");
    raw_npy(&file, "<f8", false, &[1_000_000_000_000, nq as u64], &payload);
    let out = dir.path().join("out.npy");
    let j = dir.path().join("j.npy");
    let args = ["fk", "--robot", G1, "--base", "free", "--frames", "all", "--q", s(&file), "--out", s(&out)];
    refused_leaving_nothing(
        dir.path(),
        &args,
        "huge.npy: truncated: its header ((1000000000000, 48) float64) implies",
    );
    let pipe = dir.path().join("huge.fifo");
    fifo(&pipe);
    let bytes = std::fs::read(&file).unwrap();
    let feeder = {
        let pipe = pipe.clone();
        std::thread::spawn(move || {
            use std::io::Write;
            if let Ok(mut f) = std::fs::OpenOptions::new().write(true).open(&pipe) {
                let _ = f.write_all(&bytes);
            }
        })
    };
    let args = [
        "fk",
        "--robot",
        G1,
        "--base",
        "free",
        "--frames",
        "all",
        "--jacobian",
        "world-aligned",
        "--jacobian-out",
        s(&j),
        "--q",
        s(&pipe),
        "--out",
        s(&out),
    ];
    let o = screwbatch(args).run();
    o.refused("huge.fifo: truncated: its header ((1000000000000, 48) float64) declares 48000000000000 values, but the data ends after 96");
    feeder.join().unwrap();
    assert!(!out.exists() && !j.exists());
    no_temporaries(dir.path());
}

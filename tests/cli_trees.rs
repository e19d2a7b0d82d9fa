//! The command line on whole trees: `info` without a tip, `fk --frames`, `dynamics` on a free
//! base with external wrenches; each output against the library's reference.

use std::process::Command;

use nalgebra::Vector3;
use screwbatch::Wrench;
use screwbatch::dynamics::tree::{aba, crba, rnea};
use screwbatch::io::npy;
use screwbatch::kinematics::Frame;
use screwbatch::kinematics::tree::{frame_jacobian, frame_poses};
use screwbatch::model::{Base, Tree};

fn screwbatch(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_screwbatch")).args(args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

const SOLO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/urdf/solo12.urdf");
const BAXTER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/urdf/baxter.urdf");

fn close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}");
    let worst = got.iter().zip(want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst <= tol, "{what}: off by {worst:e}");
}

#[test]
fn info_gives_the_whole_tree_without_a_tip() {
    let (ok, json, err) = screwbatch(&["info", "--robot", SOLO, "--base", "free", "--json"]);
    assert!(ok, "{err}");
    let r: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!((r["nq"].as_u64(), r["nv"].as_u64(), r["base"].as_str()), (Some(19), Some(18), Some("free")));
    let q: Vec<String> = r["q"].as_array().unwrap()[..8]
        .iter()
        .map(|c| format!("{} {}", c["joint"].as_str().unwrap(), c["component"].as_str().unwrap_or("")))
        .collect();
    let want = ["x", "y", "z", "qw", "qx", "qy", "qz"].map(|c| format!("root_joint {c}"));
    assert_eq!(q[..7], want);
    assert_eq!(q[7], "FL_HAA ");
    assert_eq!(r["v"][3]["component"], "vx");
    let frames = r["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 17);
    assert_eq!(
        (frames[4]["name"].as_str(), frames[4]["parent"].as_str(), frames[4]["joint"].as_str()),
        (Some("FL_FOOT"), Some("FL_LOWER_LEG"), Some("FL_ANKLE"))
    );
    assert_eq!(r["leaves"].as_array().unwrap().len(), 4);
    // Several leaves and no tip on a fixed base: the tree too, in text.
    let (ok, text, err) = screwbatch(&["info", "--robot", BAXTER]);
    assert!(ok, "{err}");
    assert!(text.starts_with("robot baxter: the whole tree on a fixed base"), "{text}");
    // A tip on a free base is refused by name; the single-tip studies refuse a free base.
    let (ok, _, err) = screwbatch(&["info", "--robot", "panda", "--tip", "panda_hand", "--base", "free"]);
    assert!(!ok && err.contains("--tip panda_hand: a tip names a chain on a fixed base"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("w");
    let (ok, _, err) =
        screwbatch(&["workspace", "--robot", "panda", "--base", "free", "--out", out.to_str().unwrap()]);
    assert!(!ok && err.contains("--base free: this command studies one end effector"), "{err}");
    assert!(!out.exists());
}

#[test]
fn fk_of_frames_and_their_jacobians_match_the_reference() {
    let tree = Tree::from_urdf_file(SOLO, Base::Free).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    // 5 configurations: a size no block divides.
    let q: Vec<f64> = (0..5u32).flat_map(|i| tree.random(3, i).unwrap()).collect();
    npy::write(dir.path().join("q.npy").as_path(), &[5, tree.nq()], &q).unwrap();
    let frames = "HR_FOOT,base_link,FL_FOOT";
    let (ok, _, err) = screwbatch(&[
        "fk",
        "--robot",
        SOLO,
        "--base",
        "free",
        "--q",
        &p("q.npy"),
        "--frames",
        frames,
        "--out",
        &p("poses.npy"),
        "--jacobian",
        "body",
        "--jacobian-out",
        &p("j.npy"),
        "--block-rows",
        "2",
    ]);
    assert!(ok, "{err}");
    let poses = npy::read(dir.path().join("poses.npy").as_path()).unwrap();
    let j = npy::read(dir.path().join("j.npy").as_path()).unwrap();
    assert_eq!(
        (poses.shape.as_slice(), j.shape.as_slice()),
        ([5, 3, 4, 4].as_slice(), [5, 3, 6, 18].as_slice())
    );
    let chosen = tree.select_frames(frames).unwrap();
    for i in 0..5 {
        let qi = &q[i * tree.nq()..(i + 1) * tree.nq()];
        let bodies = tree.placements(qi);
        for (k, &f) in chosen.iter().enumerate() {
            let want = frame_poses(&tree, qi, &[f])[0].to_matrix().transpose();
            let at = 16 * (3 * i + k);
            close("a frame's pose", &poses.data[at..at + 16], want.as_slice(), 1e-15);
            let want = frame_jacobian(&tree, &bodies, f, Frame::Body).transpose();
            let at = 6 * 18 * (3 * i + k);
            close("a frame's Jacobian", &j.data[at..at + 108], want.as_slice(), 1e-15);
        }
    }
    // A whole tree without frames, and an unknown frame, are refused by name; nothing is written.
    let (ok, _, err) =
        screwbatch(&["fk", "--robot", SOLO, "--base", "free", "--q", &p("q.npy"), "--out", &p("none.npy")]);
    assert!(
        !ok && err.contains("is a whole tree (leaves: FL_FOOT, FR_FOOT, HL_FOOT, HR_FOOT): name --frames"),
        "{err}"
    );
    let (ok, _, err) = screwbatch(&[
        "fk",
        "--robot",
        SOLO,
        "--base",
        "free",
        "--q",
        &p("q.npy"),
        "--frames",
        "FL_TOE",
        "--out",
        &p("none.npy"),
    ]);
    assert!(!ok && err.contains("'FL_TOE' is not a link of 'solo'"), "{err}");
    assert!(!dir.path().join("none.npy").exists());
    // A quaternion off unit norm names its row.
    let mut bad = q.clone();
    bad[3 * tree.nq() + 4] += 0.1;
    npy::write(dir.path().join("bad.npy").as_path(), &[5, tree.nq()], &bad).unwrap();
    let (ok, _, err) = screwbatch(&[
        "fk",
        "--robot",
        SOLO,
        "--base",
        "free",
        "--q",
        &p("bad.npy"),
        "--frames",
        "all",
        "--out",
        &p("none.npy"),
    ]);
    assert!(!ok && err.contains("row 3") && err.contains("joint 'root_joint': its quaternion"), "{err}");
    assert!(!dir.path().join("none.npy").exists());
}

#[test]
fn dynamics_of_a_free_tree_with_external_wrenches_match_the_reference() {
    let tree = Tree::from_urdf_file(SOLO, Base::Free).unwrap();
    let (nq, nv, links) = (tree.nq(), tree.nv(), tree.frames().len());
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let n = 3;
    let q: Vec<f64> = (0..n as u32).flat_map(|i| tree.random(9, i).unwrap()).collect();
    let wave = |k: usize, s: f64| ((k as f64) * s).sin();
    let v: Vec<f64> = (0..n * nv).map(|k| wave(k, 0.7)).collect();
    let a: Vec<f64> = (0..n * nv).map(|k| wave(k, 1.3)).collect();
    let fext: Vec<f64> = (0..n * links * 6).map(|k| wave(k, 0.37)).collect();
    for (name, shape, data) in [
        ("q", vec![n, nq], &q),
        ("v", vec![n, nv], &v),
        ("a", vec![n, nv], &a),
        ("f", vec![n, links, 6], &fext),
    ] {
        npy::write(dir.path().join(format!("{name}.npy")).as_path(), &shape, data).unwrap();
    }
    let base = ["dynamics", "--robot", SOLO, "--base", "free", "--q"];
    let run = |extra: &[&str]| {
        let mut args: Vec<String> = base.iter().map(|s| s.to_string()).collect();
        args.push(p("q.npy"));
        args.extend(extra.iter().map(|s| s.to_string()));
        let args: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        let (ok, _, err) = screwbatch(&args);
        assert!(ok, "{err}");
    };
    run(&[
        "--algo",
        "rnea",
        "--qd",
        &p("v.npy"),
        "--qdd",
        &p("a.npy"),
        "--fext",
        &p("f.npy"),
        "--out",
        &p("tau.npy"),
    ]);
    run(&["--algo", "crba", "--out", &p("m.npy")]);
    let tau = npy::read(dir.path().join("tau.npy").as_path()).unwrap();
    run(&[
        "--algo",
        "aba",
        "--qd",
        &p("v.npy"),
        "--tau",
        &p("tau.npy"),
        "--fext",
        &p("f.npy"),
        "--out",
        &p("acc.npy"),
    ]);
    let m = npy::read(dir.path().join("m.npy").as_path()).unwrap();
    let acc = npy::read(dir.path().join("acc.npy").as_path()).unwrap();
    assert_eq!((tau.shape.as_slice(), m.shape.as_slice()), ([n, nv].as_slice(), [n, nv, nv].as_slice()));
    let g = Vector3::new(0.0, 0.0, -9.81);
    for i in 0..n {
        let row = |x: &[f64], w: usize| x[i * w..(i + 1) * w].to_vec();
        let w: Vec<Wrench> = row(&fext, 6 * links)
            .chunks_exact(6)
            .map(|c| Wrench::from_vector(&nalgebra::Vector6::from_column_slice(c)))
            .collect();
        let want = rnea(&tree, &row(&q, nq), &row(&v, nv), &row(&a, nv), &g, &w);
        close("rnea", &tau.data[i * nv..(i + 1) * nv], want.as_slice(), 1e-12);
        let want = crba(&tree, &row(&q, nq)).transpose();
        close("crba", &m.data[i * nv * nv..(i + 1) * nv * nv], want.as_slice(), 1e-12);
        let want = aba(&tree, &row(&q, nq), &row(&v, nv), &tau.data[i * nv..(i + 1) * nv], &g, &w).unwrap();
        close("aba", &acc.data[i * nv..(i + 1) * nv], want.as_slice(), 1e-12);
        // And ABA undoes RNEA, through the files.
        close("aba(rnea(a))", &acc.data[i * nv..(i + 1) * nv], &row(&a, nv), 1e-8);
    }
    // A wrench file of the wrong shape is named.
    npy::write(dir.path().join("short.npy").as_path(), &[n, links - 1, 6], &fext[..n * (links - 1) * 6])
        .unwrap();
    let (ok, _, err) = screwbatch(&[
        "dynamics",
        "--robot",
        SOLO,
        "--base",
        "free",
        "--q",
        &p("q.npy"),
        "--algo",
        "rnea",
        "--fext",
        &p("short.npy"),
        "--out",
        &p("x.npy"),
    ]);
    assert!(!ok && err.contains("short.npy") && err.contains("(N, 17, 6)"), "{err}");
    assert!(!dir.path().join("x.npy").exists());
}

#[test]
fn ik_of_several_frames_at_once_reaches_them() {
    let tree = Tree::from_urdf_file(SOLO, Base::Free).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let n = 3;
    let q: Vec<f64> = (0..n as u32).flat_map(|i| tree.random(21, i).unwrap()).collect();
    npy::write(dir.path().join("q.npy").as_path(), &[n, tree.nq()], &q).unwrap();
    let feet = "FL_FOOT,FR_FOOT,HL_FOOT,HR_FOOT";
    let free = ["--robot", SOLO, "--base", "free"];
    let run = |args: &[&str]| {
        let mut all = vec![args[0]];
        all.extend(free);
        all.extend(&args[1..]);
        screwbatch(&all)
    };
    let (ok, _, err) = run(&["fk", "--q", &p("q.npy"), "--frames", feet, "--out", &p("targets.npy")]);
    assert!(ok, "{err}");
    // The feet's positions only, and the base free: a pose for the legs and the body together.
    let (ok, text, err) = run(&[
        "ik",
        "--targets",
        &p("targets.npy"),
        "--frames",
        feet,
        "--weights",
        "1,0 1,0 1,0 1,0",
        "--seeds",
        "8",
        "--out",
        &p("sol.npy"),
        "--status-out",
        &p("status.npy"),
        "--block-rows",
        "2",
    ]);
    assert!(ok, "{err}");
    assert!(text.contains("3/3 targets reached with 8 seeds each, 4 frames at once"), "{text}");
    let sol = npy::read(dir.path().join("sol.npy").as_path()).unwrap();
    let status = npy::read(dir.path().join("status.npy").as_path()).unwrap();
    assert_eq!(
        (sol.shape.as_slice(), status.shape.as_slice()),
        ([n, tree.nq()].as_slice(), [n, 3].as_slice())
    );
    let targets = npy::read(dir.path().join("targets.npy").as_path()).unwrap();
    let frames = tree.select_frames(feet).unwrap();
    for i in 0..n {
        assert_eq!(status.data[3 * i], 1.0);
        let poses = frame_poses(&tree, &sol.data[i * tree.nq()..(i + 1) * tree.nq()], &frames);
        for (k, h) in poses.iter().enumerate() {
            let at = 16 * (4 * i + k);
            let want = [targets.data[at + 3], targets.data[at + 7], targets.data[at + 11]];
            let got = [h.p.x, h.p.y, h.p.z];
            close("a foot's position", &got, &want, 1e-9);
        }
    }
    // Solved in blocks of 2 or in one: the same solutions, each row seeded by its index.
    let (ok, _, err) = run(&[
        "ik",
        "--targets",
        &p("targets.npy"),
        "--frames",
        feet,
        "--weights",
        "1,0 1,0 1,0 1,0",
        "--seeds",
        "8",
        "--out",
        &p("whole.npy"),
    ]);
    assert!(ok, "{err}");
    assert_eq!(npy::read(dir.path().join("whole.npy").as_path()).unwrap().data, sol.data);
    // Weights that do not pair with the frames are named.
    let (ok, _, err) = run(&[
        "ik",
        "--targets",
        &p("targets.npy"),
        "--frames",
        feet,
        "--weights",
        "1,0",
        "--out",
        &p("x.npy"),
    ]);
    assert!(!ok && err.contains("--weights '1,0': 1 pairs for 4 frames"), "{err}");
    assert!(!dir.path().join("x.npy").exists());
}

/// `--backend gpu` runs a whole tree's kernels on the GPU (lavapipe here) in the precision asked
/// for: f32's frame poses within 1e-5 of the reference (tests/common/trees.rs), and RNEA with
/// external wrenches within 1e-5 of each row's scale.
#[test]
fn fk_and_dynamics_of_a_tree_run_on_the_gpu() {
    if std::env::var("SCREWBATCH_TEST_SKIP_GPU").as_deref() == Ok("1")
        && std::env::var("CI").as_deref() != Ok("true")
    {
        eprintln!("SKIPPED (SCREWBATCH_TEST_SKIP_GPU=1): the GPU's tree kernels from the command line");
        return;
    }
    let tree = Tree::from_urdf_file(SOLO, Base::Free).unwrap();
    let (nq, nv, links) = (tree.nq(), tree.nv(), tree.frames().len());
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let n = 70; // past one workgroup of 64
    let q: Vec<f64> = (0..n as u32).flat_map(|i| tree.random(11, i).unwrap()).collect();
    let wave = |k: usize, s: f64| ((k as f64) * s).sin();
    let v: Vec<f64> = (0..n * nv).map(|k| wave(k, 0.7)).collect();
    let fext: Vec<f64> = (0..n * links * 6).map(|k| wave(k, 0.37)).collect();
    npy::write(dir.path().join("q.npy").as_path(), &[n, nq], &q).unwrap();
    npy::write(dir.path().join("v.npy").as_path(), &[n, nv], &v).unwrap();
    npy::write(dir.path().join("f.npy").as_path(), &[n, links, 6], &fext).unwrap();
    let gpu = ["--base", "free", "--backend", "gpu", "--precision", "f32"];
    let (qp, vp, fp) = (p("q.npy"), p("v.npy"), p("f.npy"));
    let mut args = vec!["fk", "--robot", SOLO, "--q", &qp];
    let (out, frames) = (p("poses.npy"), "all");
    args.extend(gpu);
    args.extend(["--frames", frames, "--out", &out]);
    let (ok, _, err) = screwbatch(&args);
    assert!(ok, "{err} (the GPU tests need an adapter: install mesa-vulkan-drivers for lavapipe)");
    let poses = npy::read(std::path::Path::new(&out)).unwrap();
    let all: Vec<usize> = (0..links).collect();
    let want: Vec<f64> = (0..n)
        .flat_map(|i| frame_poses(&tree, &q[i * nq..(i + 1) * nq], &all))
        .flat_map(|h| h.to_matrix().transpose().as_slice().to_vec())
        .collect();
    let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    close("the GPU's frame poses", &poses.data, &want, 1e-5 * scale);
    let mut args = vec!["dynamics", "--robot", SOLO, "--q", &qp];
    let tau = p("tau.npy");
    args.extend(gpu);
    args.extend(["--algo", "rnea", "--qd", &vp, "--qdd", &vp, "--fext", &fp, "--out", &tau]);
    let (ok, _, err) = screwbatch(&args);
    assert!(ok, "{err}");
    let got = npy::read(std::path::Path::new(&tau)).unwrap();
    let g = Vector3::new(0.0, 0.0, -9.81);
    for i in 0..n {
        let f: Vec<Wrench> = fext[i * links * 6..(i + 1) * links * 6]
            .chunks(6)
            .map(|w| Wrench::from_vector(&nalgebra::Vector6::from_column_slice(w)))
            .collect();
        let (qi, vi) = (&q[i * nq..(i + 1) * nq], &v[i * nv..(i + 1) * nv]);
        let want = rnea(&tree, qi, vi, vi, &g, &f);
        let scale = 1.0 + want.amax();
        close("the GPU's RNEA", &got.data[i * nv..(i + 1) * nv], want.as_slice(), 1e-5 * scale);
    }
}

#[test]
fn constrained_aba_holds_a_trees_links_as_the_library_does() {
    use screwbatch::batch::{Backend, Joints, TreeRobot, WrenchBases};
    let tree = Tree::from_urdf_file(SOLO, Base::Free).unwrap();
    let (nq, nv) = (tree.nq(), tree.nv());
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    // 37 rows, in blocks of 16: a size that divides neither.
    let n = 37;
    let q: Vec<f64> = (0..n as u32).flat_map(|i| tree.random(5, i).unwrap()).collect();
    let wave = |k: usize, s: f64| ((k as f64) * s).sin();
    let v: Vec<f64> = (0..n * nv).map(|k| wave(k, 0.7)).collect();
    let tau: Vec<f64> = (0..n * nv).map(|k| 3.0 * wave(k, 1.3)).collect();
    // A point contact on the front left foot for every row, a frictionless floor (z) on the
    // hind right one per row.
    let mut point = vec![0.0; 18];
    (0..3).for_each(|k| point[6 * k + 3 + k] = 1.0);
    let floor: Vec<f64> = (0..n).flat_map(|_| [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]).collect();
    for (name, shape, data) in [
        ("q", vec![n, nq], &q),
        ("v", vec![n, nv], &v),
        ("tau", vec![n, nv], &tau),
        ("point", vec![1, 3, 6], &point),
        ("floor", vec![n, 1, 6], &floor),
    ] {
        npy::write(dir.path().join(format!("{name}.npy")).as_path(), &shape, data).unwrap();
    }
    let args = [
        "dynamics",
        "--robot",
        SOLO,
        "--base",
        "free",
        "--algo",
        "constrained-aba",
        "--backend",
        "cpu-ref",
        "--q",
        &p("q.npy"),
        "--qd",
        &p("v.npy"),
        "--tau",
        &p("tau.npy"),
        "--tool",
        "FL_FOOT",
        "--constraint",
        &p("point.npy"),
        "--tool",
        "HR_FOOT",
        "--constraint",
        &p("floor.npy"),
        "--out",
        &p("a.npy"),
        "--lambda-out",
        &p("lambda.npy"),
        "--block-rows",
        "16",
    ];
    let (ok, _, err) = screwbatch(&args);
    assert!(ok, "{err}");
    let a = npy::read(std::path::Path::new(&p("a.npy"))).unwrap();
    let lambda = npy::read(std::path::Path::new(&p("lambda.npy"))).unwrap();
    assert_eq!((a.shape.as_slice(), lambda.shape.as_slice()), ([n, nv].as_slice(), [n, 4].as_slice()));
    let (a, lambda) = (a.data, lambda.data);
    let robot = TreeRobot::new(&tree, &Backend::Reference).unwrap();
    let feet = tree.select_frames("FL_FOOT,HR_FOOT").unwrap();
    let contacts = [
        (feet[0], WrenchBases::new(point.clone(), 3).unwrap()),
        (feet[1], WrenchBases::new(floor.clone(), 1).unwrap()),
    ];
    let g = Vector3::new(0.0, 0.0, -9.81);
    let (want_a, want_l) = robot
        .constrained_aba(
            &Joints::new(q.clone(), nq).unwrap(),
            &Joints::new(v, nv).unwrap(),
            &Joints::new(tau, nv).unwrap(),
            &contacts,
            &g,
        )
        .unwrap();
    close(
        "v̇",
        &a,
        want_a.as_slice(),
        1e-12 * (1.0 + want_a.as_slice().iter().fold(0.0f64, |m, x| m.max(x.abs()))),
    );
    close(
        "λ",
        &lambda,
        want_l.as_slice(),
        1e-12 * (1.0 + want_l.as_slice().iter().fold(0.0f64, |m, x| m.max(x.abs()))),
    );
    // Each --tool takes its --constraint; a chain's tool takes no --tool; a wrong link is named.
    let fails = |args: &[&str]| {
        let (ok, _, err) = screwbatch(args);
        assert!(!ok);
        err
    };
    let one: Vec<&str> =
        args.iter().enumerate().filter(|(i, _)| *i != 21 && *i != 22).map(|(_, a)| *a).collect();
    let err = fails(&one);
    assert!(
        err.contains("give one --tool LINK per --constraint") && err.contains("2 --tool, 1 --constraint"),
        "{err}"
    );
    let mut wrong: Vec<&str> = args.to_vec();
    wrong[16] = "NO_FOOT";
    let err = fails(&wrong);
    assert!(err.contains("--tool") && err.contains("NO_FOOT"), "{err}");
    let err = fails(&[
        "dynamics",
        "--robot",
        "panda",
        "--algo",
        "constrained-aba",
        "--q",
        &p("q.npy"),
        "--tool",
        "panda_hand",
        "--constraint",
        &p("point.npy"),
        "--out",
        &p("never.npy"),
    ]);
    assert!(err.contains("--tool names links of a whole tree"), "{err}");
    assert!(!dir.path().join("never.npy").exists());
}

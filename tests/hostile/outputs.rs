//! Outputs on paths that are not ours, two outputs on one path, and study folders replaced
//! whole.

use std::path::Path;

use super::harness::*;
use screwbatch::io::npy;

/// A folder with the Panda's home configuration five times in `q.npy`.
fn with_q() -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let q = dir.path().join("q.npy");
    npy(&q, 7, &panda_q(5));
    (dir, q)
}

/// A device given as `--out` is written in place, and stays the device it was.
#[test]
fn a_device_is_written_in_place_never_replaced() {
    let (dir, q) = with_q();
    let node = dir.path().join("null");
    null_device(&node);
    for args in [
        vec!["fk", "--q", s(&q), "--out", s(&node)],
        vec!["fk", "--q", s(&q), "--out", "poses.npy", "--jacobian", "body", "--jacobian-out", s(&node)],
        vec!["dynamics", "--algo", "rnea", "--q", s(&q), "--out", s(&node)],
    ] {
        screwbatch(&args).in_dir(dir.path()).run().ok();
        let m = std::fs::symlink_metadata(&node).unwrap();
        assert_eq!(kind(&m), "char device", "{args:?} replaced the device");
        no_temporaries(dir.path());
    }
}

/// A placement's folder is never a device or a FIFO: refused, and they stay what they were. The
/// 3D page, a file, is written into a device in place, which stays the device.
#[test]
fn a_placement_never_replaces_a_device_and_a_page_is_written_in_place() {
    let dir = tempfile::tempdir().unwrap();
    let map = super::inputs::small_map(dir.path());
    let tasks = dir.path().join("T.npy");
    npy::write(
        &tasks,
        &[1, 4, 4],
        &[1.0, 0.0, 0.0, 0.3, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.4, 0.0, 0.0, 0.0, 1.0],
    )
    .unwrap();
    let (node, pipe) = (dir.path().join("null"), dir.path().join("pipe"));
    null_device(&node);
    fifo(&pipe);
    for out in [&node, &pipe] {
        screwbatch([
            "place",
            "--map",
            s(&map),
            "--tasks",
            s(&tasks),
            "--backend",
            "cpu",
            "--quiet",
            "--out",
            s(out),
        ])
        .run()
        .refused("is not a folder");
    }
    screwbatch(["view", s(&map), "--out", s(&node)]).run().ok();
    assert_eq!(
        kind(&std::fs::symlink_metadata(&node).unwrap()),
        "char device",
        "the page replaced the device"
    );
    assert_eq!(kind(&std::fs::symlink_metadata(&pipe).unwrap()), "fifo");
    no_temporaries(dir.path());
}

/// A FIFO given as `--out` receives the whole NPY, and stays a FIFO.
#[test]
fn a_fifo_is_written_in_place() {
    let (dir, q) = with_q();
    let pipe = dir.path().join("poses.fifo");
    fifo(&pipe);
    // The reader blocks until a writer opens the FIFO: if the command replaced it instead, no
    // writer ever comes, so the test waits a bounded time and says so.
    let (sent, read) = std::sync::mpsc::channel();
    {
        let pipe = pipe.clone();
        std::thread::spawn(move || sent.send(std::fs::read(pipe).unwrap()));
    }
    screwbatch(["fk", "--q", s(&q), "--out", s(&pipe)]).run().ok();
    assert_eq!(kind(&std::fs::symlink_metadata(&pipe).unwrap()), "fifo", "the FIFO was replaced");
    let bytes =
        read.recv_timeout(std::time::Duration::from_secs(60)).expect("nothing was written to the FIFO");
    let got = dir.path().join("got.npy");
    std::fs::write(&got, &bytes).unwrap();
    let poses = npy::read(&got).unwrap();
    assert_eq!(poses.shape, [5, 4, 4]);
    no_temporaries(dir.path());
}

/// `--out /dev/stdout` writes the NPY to the standard output, whatever it is (here a pipe).
#[test]
fn the_standard_output_is_an_output() {
    let (dir, q) = with_q();
    let out = screwbatch(["fk", "--q", s(&q), "--out", "/dev/stdout"]).run();
    out.ok();
    let got = dir.path().join("got.npy");
    std::fs::write(&got, &out.stdout_bytes).unwrap();
    assert_eq!(npy::read(&got).unwrap().shape, [5, 4, 4]);
}

/// A folder is not a file: refused, and left as it was.
#[test]
fn a_folder_is_not_a_file() {
    let (dir, q) = with_q();
    let folder = dir.path().join("poses");
    std::fs::create_dir(&folder).unwrap();
    let before = listing(dir.path());
    screwbatch(["fk", "--q", s(&q), "--out", s(&folder)]).run().refused("is a folder, not a file");
    unchanged(dir.path(), &before);
}

/// A symbolic link to a file: the file it names is replaced, and the link stays a link.
#[test]
fn a_link_to_a_file_replaces_the_file() {
    let (dir, q) = with_q();
    let target = dir.path().join("target.npy");
    std::fs::write(&target, b"old").unwrap();
    let link = dir.path().join("link.npy");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    screwbatch(["fk", "--q", s(&q), "--out", s(&link)]).run().ok();
    assert_eq!(kind(&std::fs::symlink_metadata(&link).unwrap()), "link");
    assert_eq!(npy::read(&target).unwrap().shape, [5, 4, 4]);
    // A link to nothing is refused: a rename would replace the link.
    let dangling = dir.path().join("dangling.npy");
    std::os::unix::fs::symlink(dir.path().join("nothing"), &dangling).unwrap();
    screwbatch(["fk", "--q", s(&q), "--out", s(&dangling)]).run().refused("symbolic link to nothing");
    no_temporaries(dir.path());
}

/// Two outputs on one path, however spelled, and an output over an input: refused before
/// anything is written.
#[test]
fn two_outputs_on_one_path_are_refused() {
    let (dir, _) = with_q();
    let targets = dir.path().join("targets.npy");
    let panda = screwbatch::Chain::builtin("panda").unwrap();
    let home = panda.home();
    let m = home.to_matrix().transpose(); // row-major
    npy::write(&targets, &[1, 4, 4], m.as_slice()).unwrap();
    std::fs::write(dir.path().join("kept.npy"), b"kept").unwrap();
    std::fs::create_dir(dir.path().join("x")).unwrap();
    let before = listing(dir.path());
    let jacobian = ["--jacobian", "body", "--jacobian-out"];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        ([&["fk", "--q", "q.npy", "--out", "P.npy"][..], &jacobian, &["P.npy"]].concat(), "same file"),
        ([&["fk", "--q", "q.npy", "--out", "P.npy"][..], &jacobian, &["./P.npy"]].concat(), "same file"),
        (
            [&["fk", "--q", "q.npy", "--out", "kept.npy"][..], &jacobian, &["x/../kept.npy"]].concat(),
            "same file",
        ),
        (vec!["fk", "--q", "q.npy", "--out", "q.npy"], "is also an input (--q)"),
        (vec!["fk", "--q", "q.npy", "--out", "./x/../q.npy"], "is also an input (--q)"),
        (
            vec!["dynamics", "--algo", "aba", "--q", "q.npy", "--tau", "kept.npy", "--out", "kept.npy"],
            "is also an input (--tau)",
        ),
        (vec!["ik", "--targets", "targets.npy", "--out", "S.npy", "--status-out", "S.npy"], "same file"),
        (vec!["ik", "--targets", "targets.npy", "--out", "targets.npy"], "is also an input (--targets)"),
    ];
    for (args, message) in cases {
        screwbatch(&args).in_dir(dir.path()).run().refused(message);
        unchanged(dir.path(), &before);
    }
}

/// A small workspace study, fast in a test build.
fn study<'a>(robot: &'a str, out: &'a Path, more: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["workspace", "--robot", robot, "--backend", "cpu", "--samples", "2000"];
    args.extend(["--voxel", "0.1", "--no-refine", "--quiet", "--out", s(out)]);
    args.extend(more);
    args
}

/// A second study in the folder of a first replaces it whole: none of the first's files stay.
#[test]
fn a_study_folder_is_replaced_whole() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("D");
    screwbatch(study("panda", &out, &["--save-samples"])).run().ok();
    assert!(out.join("samples.npy").exists());
    screwbatch(study("ur5e", &out, &[])).run().ok();
    assert!(!out.join("samples.npy").exists(), "the Panda's samples stayed beside the UR5e's study");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"robot\": \"ur5e\""), "{summary}");
    no_temporaries(dir.path());
}

/// A folder that is not a study's, or a file, is never replaced by a study.
#[test]
fn a_folder_of_other_files_is_not_a_study_folder() {
    let dir = tempfile::tempdir().unwrap();
    let mine = dir.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("thesis.tex"), b"mine").unwrap();
    let file = dir.path().join("file");
    std::fs::write(&file, b"mine").unwrap();
    // A study's folder that also holds a folder of the user's.
    let mixed = dir.path().join("mixed");
    std::fs::create_dir_all(mixed.join("notes")).unwrap();
    std::fs::write(mixed.join("summary.json"), b"{}").unwrap();
    let before = listing(dir.path());
    screwbatch(study("panda", &mine, &[]))
        .run()
        .refused("not a study's folder (no summary.json; it holds thesis.tex)");
    screwbatch(study("panda", &file, &[])).run().refused("is not a folder");
    screwbatch(study("panda", &mixed, &[])).run().refused("more than a study's files (notes)");
    screwbatch(study("panda", dir.path(), &[])).run().refused("not a study's folder");
    unchanged(dir.path(), &before);
}

/// `merge` never writes over one of its shards, however the folder is spelled.
#[test]
fn merge_refuses_to_overwrite_a_shard() {
    let dir = tempfile::tempdir().unwrap();
    let (s1, s2) = (dir.path().join("s1"), dir.path().join("s2"));
    screwbatch(study("panda", &s1, &["--shard", "1/2"])).run().ok();
    screwbatch(study("panda", &s2, &["--shard", "2/2"])).run().ok();
    let before = listing(dir.path());
    for out in ["s1", "./s2", "s2/../s1"] {
        screwbatch(["merge", "--out", out, "s1", "s2"])
            .in_dir(dir.path())
            .run()
            .refused("is also an input (the shards)");
        unchanged(dir.path(), &before);
    }
    screwbatch(["merge", "--out", "merged", "s1", "s2"]).in_dir(dir.path()).run().ok();
    assert!(dir.path().join("merged/summary.json").exists());
    no_temporaries(dir.path());
}

/// The other commands' output files: a device stays a device, whichever command is given it.
#[test]
fn every_command_writes_a_device_in_place() {
    let (dir, _) = with_q();
    let node = dir.path().join("null");
    null_device(&node);
    let targets = dir.path().join("targets.npy");
    let panda = screwbatch::Chain::builtin("panda").unwrap();
    let m = panda.home().to_matrix().transpose(); // row-major
    npy::write(&targets, &[1, 4, 4], m.as_slice()).unwrap();
    let map = dir.path().join("map");
    let small = ["--backend", "cpu", "--samples", "2000", "--voxel", "0.2", "--quiet"];
    screwbatch(["capability", "--out", s(&map)].iter().chain(&small)).run().ok();
    let bench = ["bench", "--kernels", "fk", "--sizes", "10", "--backends", "cpu", "--seconds", "0.01"];
    for args in [
        vec!["ik", "--targets", s(&targets), "--seeds", "4", "--out", s(&node)],
        vec!["ik", "--targets", s(&targets), "--seeds", "4", "--out", "S.npy", "--status-out", s(&node)],
        vec!["reach", "--map", s(&map), "--poses", s(&targets), "--out", s(&node)],
        [&bench[..], &["--json", s(&node)]].concat(),
        [&bench[..], &["--plot", s(&node)]].concat(),
    ] {
        screwbatch(&args).in_dir(dir.path()).run().ok();
        assert_eq!(kind(&std::fs::symlink_metadata(&node).unwrap()), "char device", "{args:?}");
        no_temporaries(dir.path());
    }
}

/// Every study refuses a device, a file or a foreign folder as its folder, and leaves it.
#[test]
fn every_study_refuses_what_is_not_a_study_folder() {
    let dir = tempfile::tempdir().unwrap();
    let node = dir.path().join("null");
    null_device(&node);
    let file = dir.path().join("file.txt");
    std::fs::write(&file, b"mine").unwrap();
    let before = listing(dir.path());
    for out in [&node, &file] {
        for args in [
            vec!["capability", "--samples", "1000", "--backend", "cpu", "--quiet"],
            vec![
                "redundancy",
                "--seeds",
                "10",
                "--backend",
                "cpu",
                "--target-q",
                "0 -0.785 0 -2.356 0 1.571 0.785",
            ],
            vec!["bodies", "--bodies", "2", "--steps", "2", "--backend", "cpu"],
            vec!["bodies", "--demo", "dzhanibekov", "--steps", "2", "--backend", "cpu"],
            vec!["merge", "s1", "s2"],
        ] {
            let args: Vec<&str> = args.into_iter().chain(["--out", s(out)]).collect();
            screwbatch(&args).in_dir(dir.path()).run().refused("is not a folder");
            unchanged(dir.path(), &before);
        }
    }
}

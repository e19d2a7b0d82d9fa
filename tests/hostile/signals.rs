//! SIGINT and SIGTERM during a run, and a standard output closed under it: the folder holds
//! what it held before, or the whole result, and the command ends as the signal ends a process.

use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use super::harness::*;

/// Waits until `ready` holds (the run is under way, its temporary files made), failing if the
/// command ends first or takes past [`TIME`].
fn wait_for(child: &mut Child, what: &str, ready: impl Fn() -> bool) {
    let start = Instant::now();
    while !ready() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the command ended ({status}) before {what}: make its work larger");
        }
        assert!(start.elapsed() < TIME, "no {what} after {TIME:?}");
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// Something whose name starts as our temporaries' (`.tmp`) is in `dir`.
fn has_temporary(dir: &Path) -> bool {
    listing(dir).keys().any(|p| p.to_string_lossy().starts_with(".tmp"))
}

/// Sends `signal`, and checks the command ended by it (the usual status: 128 + the signal, as
/// the shell shows it), without a panic.
fn interrupt(mut child: Child, signal: libc::c_int) {
    // SAFETY: a signal to our own child.
    assert_eq!(unsafe { libc::kill(child.id() as i32, signal) }, 0);
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        assert!(start.elapsed() < TIME, "still running {TIME:?} after the signal");
        std::thread::sleep(Duration::from_millis(5));
    };
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    assert_eq!(status.signal(), Some(signal), "{status}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// `fk` interrupted while it streams its blocks: its two temporary files go, and nothing else
/// in the folder changes.
#[test]
fn fk_interrupted_leaves_nothing() {
    for signal in [libc::SIGINT, libc::SIGTERM] {
        let dir = tempfile::tempdir().unwrap();
        let q = dir.path().join("q.npy");
        npy(&q, 7, &panda_q(400_000));
        let before = listing(dir.path());
        let args = ["fk", "--q", "q.npy", "--out", "P.npy", "--jacobian", "space", "--jacobian-out", "J.npy"];
        let mut child = screwbatch(args.iter().chain(&["--backend", "cpu-ref", "--block-rows", "1000"]))
            .in_dir(dir.path())
            .spawn(Stdio::null());
        wait_for(&mut child, "its temporary files", || has_temporary(dir.path()));
        interrupt(child, signal);
        unchanged(dir.path(), &before);
    }
}

/// A study interrupted: its temporary folder goes, and the folder named holds the study that
/// was there before, untouched, or nothing if there was none.
#[test]
fn workspace_interrupted_leaves_the_old_study() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("D");
    let small = ["workspace", "--backend", "cpu", "--samples", "2000", "--voxel", "0.1", "--no-refine"];
    screwbatch(small.iter().chain(&["--quiet", "--out", s(&out)])).run().ok();
    for (signal, fresh) in [(libc::SIGINT, false), (libc::SIGTERM, true)] {
        let out = if fresh { dir.path().join("E") } else { out.clone() };
        let before = listing(dir.path());
        let long = ["workspace", "--backend", "cpu", "--samples", "100000000", "--no-refine", "--quiet"];
        let mut child = screwbatch(long.iter().chain(&["--out", s(&out)])).spawn(Stdio::null());
        wait_for(&mut child, "its temporary folder", || has_temporary(dir.path()));
        std::thread::sleep(Duration::from_millis(300)); // into the sampling
        interrupt(child, signal);
        unchanged(dir.path(), &before);
    }
}

/// A standard output whose reader has gone: the command ends as a pipe's writer does
/// (SIGPIPE), quietly, and what it wrote to files is whole.
#[test]
fn a_closed_standard_output_ends_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("D");
    let study = ["workspace", "--backend", "cpu", "--samples", "2000", "--voxel", "0.1", "--no-refine"];
    let study: Vec<&str> = study.iter().copied().chain(["--quiet", "--out", s(&out)]).collect();
    for args in [
        vec!["info", "--robot", "panda"],
        vec!["info", "--robot", "panda", "--json"],
        vec!["info", "--list"],
        study.clone(),
    ] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let child = screwbatch(&args).spawn(Stdio::from(writer));
        let output = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.signal(), Some(libc::SIGPIPE), "{args:?}: {}: {stderr}", output.status);
        assert!(!stderr.contains("panicked") && !stderr.contains("error"), "{args:?}: {stderr}");
    }
    assert!(out.join("summary.json").exists() && out.join("voxels.npy").exists());
    no_temporaries(dir.path());
}

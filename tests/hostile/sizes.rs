//! Sizes set by an option or a robot file, checked before they are allocated: an error that
//! names the option to change, on every backend, never an aborted process.

use super::harness::*;

/// A chain of `n` revolute joints, 0.1 m apart: its reach is `n / 10` metres.
fn long_chain(n: usize) -> String {
    let mut urdf = String::from("<robot name=\"long\">\n<link name=\"l0\"/>\n");
    for k in 1..=n {
        urdf += &format!(
            "<link name=\"l{k}\"/><joint name=\"j{k}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{k}\"/><origin xyz=\"0 0 0.1\"/><axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n",
            k - 1
        );
    }
    urdf + "</robot>\n"
}

/// A grid of millimetre voxels (about 1.5e11 of them for the Panda), on each CPU backend, in
/// the workspace study and the capability map: refused by `--voxel`, within the memory limit.
#[test]
fn a_grid_too_large_for_memory_names_the_voxel() {
    let dir = tempfile::tempdir().unwrap();
    for backend in ["cpu", "cpu-ref"] {
        for command in ["workspace", "capability"] {
            let out = dir.path().join(format!("{command}-{backend}"));
            let args = [command, "--backend", backend, "--voxel", "0.001", "--samples", "1000"];
            screwbatch(args.iter().chain(&["--quiet", "--out", s(&out)]))
                .run()
                .refused("--voxel 0.001: the grid of ")
                .said("MiB available here; use larger voxels");
        }
    }
    // The default voxel on a chain 200 m long.
    let urdf = dir.path().join("long.urdf");
    std::fs::write(&urdf, long_chain(2000)).unwrap();
    let out = dir.path().join("long");
    let args = ["workspace", "--robot", s(&urdf), "--backend", "cpu", "--samples", "1000", "--quiet"];
    screwbatch(args.iter().chain(&["--out", s(&out)])).run().refused("use larger voxels");
    assert_eq!(listing(dir.path()).len(), 1, "{:?}", listing(dir.path()));
}

/// The same on the GPU: the host's share of the grid is checked before any buffer is made.
#[test]
fn a_grid_too_large_for_memory_names_the_voxel_on_the_gpu() {
    let dir = tempfile::tempdir().unwrap();
    for command in ["workspace", "capability"] {
        let out = dir.path().join(command);
        let args = [command, "--backend", "gpu", "--fallback", "--voxel", "0.001", "--samples", "1000"];
        let outcome = screwbatch(args.iter().chain(&["--quiet", "--out", s(&out)])).memory(GPU_MEMORY).run();
        if outcome.stderr.contains("no GPU adapter") {
            crate::gpu::missing(
                "no GPU adapter for the GPU grid case",
                "install mesa-vulkan-drivers for lavapipe",
            );
            return;
        }
        outcome.refused("--voxel 0.001: the grid of ").said("use larger voxels");
    }
    assert!(listing(dir.path()).is_empty(), "{:?}", listing(dir.path()));
}

/// Batches sized by an option: the bodies of `bodies`, the samples `--save-samples` keeps.
#[test]
fn batches_too_large_for_memory_name_their_option() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("b");
    let args = ["bodies", "--backend", "cpu", "--bodies", "100000000", "--steps", "1", "--out", s(&out)];
    screwbatch(args).run().refused("--bodies 100000000: 100000000 random bodies need");
    let out = dir.path().join("w");
    let args = ["workspace", "--backend", "cpu", "--samples", "20000000", "--save-samples", "--quiet"];
    screwbatch(args.iter().chain(&["--out", s(&out)]))
        .run()
        .refused("--save-samples: 20000000 samples to save need");
    assert!(listing(dir.path()).is_empty(), "{:?}", listing(dir.path()));
}

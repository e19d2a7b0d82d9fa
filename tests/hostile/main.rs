//! Hostile but honest inputs, as a user might send them: every case runs the built command line
//! under a memory limit and a time limit, and checks its exit status, its message, and that
//! nothing was left behind or replaced (no temporary file, no replaced device or FIFO, no
//! folder mixing two studies).
//!
//! Tests run as root here: no case ever offers a real system device (`/dev/null`) as an output.
//! A case that needs a device makes its own node (`mknod` in a temporary folder), or a FIFO.

// The GPU tests' rule for a missing adapter, shared with the other test binaries.
#[path = "../common/gpu.rs"]
#[allow(dead_code)]
mod gpu;
mod harness;
// NPY files byte by byte, shared with tests/cli.rs.
mod inputs;
#[path = "../common/npy.rs"]
mod npy_files;
mod outputs;
mod signals;
mod sizes;
mod trees;

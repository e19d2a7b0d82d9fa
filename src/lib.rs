#![doc = include_str!("../README.md")]

// The layers (docs/ARCHITECTURE.md), in their order: a module imports only from its own layer
// and the layers above it in this list (within a layer, without cycles).

// 0: what every layer uses.
pub mod error;
pub mod layout;
pub mod lie;
pub mod memory;
pub mod sampling;

// 1: the robot model.
pub mod model;

// 2: the f64 reference, item by item (`kinematics::redundancy` calls `dynamics::crba`).
pub mod dynamics;
pub mod kinematics;

// 3: the backends,
pub mod fast;
#[cfg(feature = "gpu")]
pub mod gpu;

// and the one batched API over them.
pub mod batch;

// 4: studies written on the backends.
pub mod studies;

// 5: files (the command line and its bench are the binary's, the Python package is python/).
pub mod io;

pub use batch::{Backend, Robot};
pub use error::{Error, Result};
pub use kinematics::Frame;
pub use lie::{Pose, SpatialInertia, Twist, Wrench};
pub use model::Chain;

/// The Rust examples of docs/ARCHITECTURE.md, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../docs/ARCHITECTURE.md")]
struct ArchitectureDoctests;

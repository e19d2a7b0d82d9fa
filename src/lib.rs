#![doc = include_str!("../README.md")]

// The layers (docs/ARCHITECTURE.md); a module imports only from the layers above it in this list.
// 0: what every layer uses.
pub mod error;
pub mod layout;
pub mod lie;
pub mod memory;
pub mod sampling;
// 1: the robot model.
pub mod model;
// 2: the f64 reference, item by item.
pub mod dynamics;
pub mod kinematics;
// 3: the backends, and the one batched API over them.
pub mod batch;
pub mod fast;
#[cfg(feature = "gpu")]
pub mod gpu;
// 4: studies written on the backends; 5: files (the command line and its bench are the binary's).
pub mod io;
pub mod studies;

pub use batch::{Backend, Robot};
pub use error::{Error, Result};
pub use kinematics::Frame;
pub use lie::{Pose, SpatialInertia, Twist, Wrench};
pub use model::Chain;

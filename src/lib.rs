#![doc = include_str!("../README.md")]

pub mod dynamics;
pub mod error;
pub mod kinematics;
pub mod layout;
pub mod lie;
pub mod model;
pub mod sampling;

pub use error::{Error, Result};
pub use kinematics::Frame;
pub use lie::{Pose, SpatialInertia, Twist, Wrench};
pub use model::Chain;
#[cfg(feature = "cli")]
pub mod bench;
pub mod fast;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod io;
pub mod studies;

//! Batched rigid-body kernels for robot arms: forward kinematics, Jacobians and dexterity
//! measures, inverse kinematics and redundancy, RNEA, CRBA and ABA, and free rigid bodies, over
//! batches of millions of configurations, and the studies written on them (workspaces,
//! capability maps, self-motion). The mathematics is that of Stramigioli & Bruyninckx, *Geometry
//! and Screw Theory for Robotics*, in the coordinates of `docs/CONVENTIONS.md`: twists `(ω, v)`,
//! wrenches `(m, f)`, Jacobians in an explicit [`Frame`].
//!
//! Every kernel has three twins, held against each other by the tests: the f64 reference, one
//! item at a time ([`kinematics`], [`dynamics`]); the f32 SIMD path across the cores ([`fast`]);
//! and WGSL kernels on any GPU that wgpu reaches (`gpu`, with the `gpu` feature). [`batch`] is the
//! one API over the three: a [`Robot`] is a [`Chain`] on a [`Backend`], and each operation takes
//! and gives typed batches, row-major in the shapes of the command line's NPY files.
//!
//! ```
//! use screwbatch::batch::{Backend, Joints, Robot};
//! use screwbatch::{Chain, Frame};
//!
//! let robot = Robot::new(&Chain::builtin("panda")?, &Backend::Fast)?; // f32 SIMD, every core
//! let q = Joints::new(vec![0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8], 7)?; // (n, dof)
//! let poses = robot.fk(&q)?; // (n, 4, 4)
//! let (_, j) = robot.jacobian(&q, Frame::WorldAligned)?; // (n, 6, dof), rows (ω, v)
//! let (qd, qdd) = (Joints::zeros(1, 7), Joints::zeros(1, 7));
//! let tau = robot.rnea(&q, &qd, &qdd, &[0.0, 0.0, -9.81].into())?; // (n, dof), gravity per call
//! assert_eq!((poses.shape(), j.shape(), tau.shape()), ([1, 4, 4], [1, 6, 7], [1, 7]));
//! let p = poses.item(0).p; // a Pose, in nalgebra
//! assert!((p.x - 0.396).abs() < 1e-3 && (p.z - 0.662).abs() < 1e-3);
//! # Ok::<(), screwbatch::Error>(())
//! ```
//!
//! The layers, each importing only from those before it (`docs/ARCHITECTURE.md`):
//!
//! | layer | modules |
//! | --- | --- |
//! | 0: what every layer uses | [`error`], [`lie`] (chapter 1 in f64), [`layout`], [`memory`], [`sampling`] |
//! | 1: the robot model | [`model`] (chains, URDF, the built-ins) |
//! | 2: the f64 reference | [`dynamics`], [`kinematics`] |
//! | 3: the backends, and the API over them | [`fast`], `gpu`, [`batch`] |
//! | 4: studies | [`studies`] (workspace, capability map, self-motion) |
//! | 5: files | [`io`] (NPY, PNG, atomic writes) |
//!
//! The guides (the command line, robot files, studies, dynamics, IK, the GPU, the fast path,
//! Python, testing) are the README and `docs/` of the repository; their Rust examples run as
//! this crate's doctests.

// The layers (docs/ARCHITECTURE.md), in their order: a module imports only from its own layer
// and the layers above it in this list (within a layer, without cycles).

// 0: what every layer uses.
pub mod error;
pub mod layout;
pub mod lie;
pub mod memory;
pub mod names;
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

// What the crate's own tests of its private kernels share: the integration tests' helpers
// (`tests/common/`), which name the crate `screwbatch` as those tests do.
#[cfg(test)]
extern crate self as screwbatch;
#[cfg(test)]
#[path = "../tests/common/mod.rs"]
mod testing;

pub use batch::{Backend, Robot};
pub use error::{Error, Result};
pub use kinematics::Frame;
pub use lie::{Pose, SpatialInertia, Twist, Wrench};
pub use model::Chain;

/// The Rust examples of docs/ARCHITECTURE.md, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../docs/ARCHITECTURE.md")]
struct ArchitectureDoctests;

/// The Rust examples of README.md and of the guides in docs/, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
#[cfg(doctest)]
#[doc = include_str!("../docs/rust.md")]
struct RustGuideDoctests;
#[cfg(doctest)]
#[doc = include_str!("../docs/trees.md")]
struct TreesGuideDoctests;
#[cfg(doctest)]
#[doc = include_str!("../docs/interaction.md")]
struct InteractionGuideDoctests;

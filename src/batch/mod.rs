//! One batched API over the three backends: a [`Robot`] is a chain on a [`Backend`], and each
//! operation (forward kinematics, Jacobians, RNEA, CRBA, ABA, inverse kinematics) is one method
//! that takes and gives typed batches ([`Joints`], [`Poses`], [`Jacobians`], [`Matrices`]),
//! whichever backend runs it.
//!
//! - [`Backend::Reference`]: the f64 nalgebra reference ([`crate::kinematics`],
//!   [`crate::dynamics`]) on every core;
//! - [`Backend::Fast`]: the f32 SIMD path ([`crate::fast`]) on every core;
//! - [`Backend::Gpu`]: the WGSL kernels ([`crate::gpu`]), in f32 or f64.
//!
//! [`Robot`] checks the inputs once (shapes, and finite values, naming the input, the row and
//! the joint), then calls the backend's kernels (one method per operation, generic over the scalar type). Gravity is an argument of every dynamics
//! call, on every backend.
//!
//! ```
//! use screwbatch::batch::{Backend, Joints, Robot};
//! use screwbatch::{Chain, Frame};
//! let chain = Chain::builtin("panda")?;
//! let robot = Robot::new(&chain, &Backend::Reference)?;
//! let q = Joints::zeros(3, chain.dof());
//! let poses = robot.fk(&q)?;
//! assert_eq!(poses.shape(), [3, 4, 4]);
//! // The Panda's hand at the zero configuration: x = 0.0825 − 0.0825 + 0.088 m, and
//! // z = 0.333 + 0.316 + 0.384 − 0.107 m (the flange points down).
//! let p = poses.item(0).p;
//! assert!((p.x - 0.088).abs() < 1e-12 && (p.z - 0.926).abs() < 1e-12);
//! let (_, j) = robot.jacobian(&q, Frame::Space)?;
//! assert_eq!(j.shape(), [3, 6, 7]);
//! let tau = robot.rnea(&q, &Joints::zeros(3, 7), &Joints::zeros(3, 7), &[0.0, 0.0, -9.81].into())?;
//! assert_eq!(tau.shape(), [3, 7]);
//! # Ok::<(), screwbatch::Error>(())
//! ```

mod backend;
mod constraints;
mod fast;
#[cfg(feature = "gpu")]
mod gpu;
mod kernels;
mod reference;
mod resident;
mod robot;
mod springs;
mod tree;
mod tree_ik;
mod types;

pub use backend::{Backend, BackendName, GpuHandle};
pub use constraints::{Contacts, WrenchBases};
// The backends' kernels are unchecked: [`Robot`] is their one checked entry.
pub(crate) use fast::Fast;
#[cfg(feature = "gpu")]
pub(crate) use gpu::Gpu;
pub(crate) use reference::Reference;
pub use resident::{KernelTime, Operation, Resident, Timer};
pub use robot::{BLOCK_TIME, F32_RANGE, IK_FIRST_BLOCK, IkRequest, Robot};
pub use tree::TreeRobot;
pub use tree_ik::{TreeIkRequest, TreeIkSolutions};
pub use types::{FrameJacobians, FramePoses, IkSolutions, Jacobians, Joints, Matrices, Poses};

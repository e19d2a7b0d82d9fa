//! The GPU path: one [`GpuContext`] (adapter, device, compiled pipelines, reusable buffers), the
//! chain uploaded once as [`GpuChain`], and one small typed wrapper per kernel.
//!
//! Every kernel computes the formulas of [`crate::lie`] and [`crate::kinematics`] in WGSL
//! (`shaders/`), in f32 or, on adapters with `SHADER_F64`, in f64.

pub mod bodies;
mod buffers;
pub(crate) mod capability;
pub mod context;
pub mod dynamics;
pub mod ik;
pub mod kernels;
pub(crate) mod placement;
pub mod resident;
pub mod shaders;
pub mod springs;
pub mod tree;
mod unroll;
pub(crate) mod workspace;

pub(crate) use buffers::DeviceValues;
pub use context::{AdapterReport, GpuContext, GpuOptions};
pub use dynamics::GpuDynamics;
pub use kernels::GpuChain;
pub(crate) use kernels::{fk_with, jacobian_with};
pub use resident::ResidentBatch;
pub(crate) use resident::{resident_fk, resident_jacobian};

/// The scalar type a kernel computes in (it lives in [`crate::layout`], below every backend).
pub use crate::layout::Precision;

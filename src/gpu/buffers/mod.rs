//! The host side of a dispatch, one concept a file: what a launch is ([`launch`]), its input as
//! texels ([`texels`]), the context's buffer pool ([`pool`]), the chunked streaming of a batch
//! ([`streaming`]), the rows' conversion to and from the kernel's precision ([`convert`]), and a
//! kernel's constants ([`constants`]); `layout_tests` holds the host structs against the WGSL.

mod constants;
mod convert;
mod launch;
#[cfg(test)]
pub(crate) mod layout_tests;
mod pool;
mod streaming;
mod texels;

pub(crate) use constants::{Constants, HostStruct, PackedPose};
pub(crate) use convert::{copy_rows, read_rows};
pub(crate) use launch::{Input, Launch, PARAMS_BYTES, Params};
pub(crate) use pool::read_u32;
pub(crate) use streaming::{DeviceRows, DeviceValues};
pub(crate) use texels::InputTexels;

pub(crate) use super::shaders::WORKGROUP;

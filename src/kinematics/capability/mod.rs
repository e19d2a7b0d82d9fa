//! The capability map's data (Zacharias et al. 2007): per voxel, which tool orientations the arm
//! reaches. An orientation cell is the approach axis (the tool's z) in a HEALPix pixel, an
//! equal-area partition of the sphere (Górski et al. 2005, ring scheme), times the roll of the
//! tool's x about it in equal bins. Below the backends, as [`crate::kinematics::reach`] is, so
//! that every backend and the study that runs them share one definition of a cell.
//!
//! `healpix` holds the sphere's pixels, `orientations` the orientation cells, `map` the sparse
//! map and the key by which a sample lands in it, `sweep` the arc of rolls a last joint sweeps, `placement` the map's use: where to put the
//! robot's base for a set of tasks.

mod healpix;
mod map;
mod orientations;
pub mod placement;
mod sweep;

pub use healpix::{ang2pix_ring, pix2ang_ring};
pub use map::{CapabilityMap, Key, OUTSIDE};
pub use orientations::Orientations;
pub use sweep::RollSweep;

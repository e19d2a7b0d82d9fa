//! Studies over many configurations: sampling plans, reductions and summaries.

pub mod capability;
pub mod redundancy;
pub mod refine;
pub mod workspace;

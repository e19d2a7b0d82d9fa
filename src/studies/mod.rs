//! Studies over many configurations: sampling plans, reductions and summaries.

pub mod sampling;
pub mod workspace;

//! Kinematics of serial chains (chapter 2): product-of-exponentials forward kinematics and the
//! geometric Jacobians.

pub(crate) mod axes;
pub mod capability;
pub mod fk;
pub mod ik;
pub mod jacobian;
pub mod measures;
pub mod reach;
pub mod redundancy;
pub(crate) mod steps;
pub mod tree;
pub mod tree_ik;

pub use fk::{ZFactors, fk_body, fk_links, fk_links_body, fk_space};
pub use jacobian::{Frame, jacobian};
pub use measures::{Measures, measures};

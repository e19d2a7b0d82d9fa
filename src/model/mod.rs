//! Chain models: an immutable [`Chain`] built from URDF or from a built-in robot.

pub mod builtin;
pub mod chain;
pub mod urdf;

pub use chain::{Chain, ChainParts, Coupling, InertiaNote, Joint, JointKind, Limits, Mimic};

use crate::error::{Error, Result};

/// Loads a robot by built-in name or URDF path, cut at `tip` (or the built-in's default tip, or
/// the URDF's single leaf).
pub fn load(robot: &str, tip: Option<&str>) -> Result<Chain> {
    if let Some(source) = builtin::urdf_source(robot) {
        let tip = tip.or(builtin::default_tip(robot));
        return urdf::chain_from_str(source, robot, tip);
    }
    let path = std::path::Path::new(robot);
    if path.exists() {
        return urdf::chain_from_file(path, tip);
    }
    Err(Error::UnknownRobot { name: robot.to_string(), known: builtin::NAMES.join(", ") })
}

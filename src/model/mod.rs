//! Chain models: an immutable [`Chain`] built from URDF or from a built-in robot.

pub mod builtin;
pub mod chain;
pub mod configurations;
pub mod tree;
pub mod urdf;

pub use chain::{Chain, ChainParts, Coupling, InertiaNote, Joint, JointKind, Limits, Mimic};
pub use tree::{Base, Follow, LinkFrame, Motion, ROOT_JOINT, Tree, TreeJoint};

use crate::error::{Error, Result};

impl Chain {
    /// A built-in robot ([`builtin::NAMES`]), cut at its tool link ([`builtin::default_tip`]).
    ///
    /// ```
    /// let chain = screwbatch::Chain::builtin("ur5e")?;
    /// assert_eq!((chain.dof(), chain.tip_link()), (6, "tool0"));
    /// assert!(screwbatch::Chain::builtin("ur10").is_err());
    /// # Ok::<(), screwbatch::Error>(())
    /// ```
    pub fn builtin(name: &str) -> Result<Chain> {
        match builtin::urdf_source(name) {
            Some(source) => urdf::chain_from_str(source, name, builtin::default_tip(name)),
            None => Err(Error::UnknownBuiltin { name: name.to_string(), known: builtin::NAMES.join(", ") }),
        }
    }

    /// A URDF file, cut at `tip` (by default the file's single leaf link).
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>, tip: Option<&str>) -> Result<Chain> {
        urdf::chain_from_file(path.as_ref(), tip)
    }

    /// URDF text, cut at `tip`; `source_name` names it in errors and warnings.
    pub fn from_urdf_str(text: &str, source_name: &str, tip: Option<&str>) -> Result<Chain> {
        urdf::chain_from_str(text, source_name, tip)
    }
}

/// Loads a robot by built-in name or URDF path (the command line's `--robot`: a built-in's name
/// wins over a file of that name), cut at `tip` (or the built-in's default tip, or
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

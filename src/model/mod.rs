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

impl Tree {
    /// A robot by built-in name or URDF path (the command line's `--robot`, as [`load`] reads
    /// it), whole, on `base`.
    pub fn load(robot: &str, base: Base) -> Result<Tree> {
        if let Some(source) = builtin::urdf_source(robot) {
            return urdf::tree_from_str(source, robot, base);
        }
        let path = std::path::Path::new(robot);
        if path.exists() {
            return urdf::tree_from_file(path, base);
        }
        Err(Error::UnknownRobot { name: robot.to_string(), known: builtin::NAMES.join(", ") })
    }
}

/// A robot as the commands take it: a chain to one tip, or the whole tree.
#[derive(Clone, Debug)]
pub enum Loaded {
    Chain(Chain),
    Tree(Tree),
}

/// The one rule for what a robot is loaded as: on a fixed base with a tip (`tip`, a built-in's
/// tool link, or a file's single leaf), the chain to it, as the arms have always been; on a
/// free or planar base, or with several leaves and no tip (or a file's single leaf below a
/// floating or planar joint, which only the tree takes), the whole tree. A tip on a free or
/// planar base is refused: the chain kernels stand on a fixed base (the tree's frames take the
/// tip's place).
///
/// ```
/// use screwbatch::model::{Base, Loaded, load_robot};
/// assert!(matches!(load_robot("panda", None, Base::Fixed)?, Loaded::Chain(_)));
/// assert!(matches!(load_robot("panda", None, Base::Free)?, Loaded::Tree(_)));
/// assert!(load_robot("panda", Some("panda_hand"), Base::Free).is_err());
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn load_robot(robot: &str, tip: Option<&str>, base: Base) -> Result<Loaded> {
    if builtin::urdf_source(robot).is_some() {
        return load_source(Source::Builtin(robot), tip, base);
    }
    let path = std::path::Path::new(robot);
    if path.exists() {
        return load_source(Source::File(path), tip, base);
    }
    Err(Error::UnknownRobot { name: robot.to_string(), known: builtin::NAMES.join(", ") })
}

/// Where a robot's URDF comes from.
#[derive(Clone, Copy, Debug)]
pub enum Source<'a> {
    /// A built-in robot, by name ([`builtin::NAMES`]); its tip by default its tool link.
    Builtin(&'a str),
    /// A URDF file.
    File(&'a std::path::Path),
    /// URDF text, and the name that errors and warnings give it.
    Text { text: &'a str, name: &'a str },
}

/// [`load_robot`]'s rule on a robot from `source`.
///
/// ```
/// use screwbatch::model::{Base, Loaded, Source, load_source};
/// let text = screwbatch::model::builtin::urdf_source("ur5e").unwrap();
/// let loaded = load_source(Source::Text { text, name: "mine" }, None, Base::Planar)?;
/// assert!(matches!(loaded, Loaded::Tree(t) if t.nv() == 9));
/// assert!(load_source(Source::Builtin("ur10"), None, Base::Fixed).is_err());
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn load_source(source: Source, tip: Option<&str>, base: Base) -> Result<Loaded> {
    match source {
        Source::Builtin(name) => {
            let Some(text) = builtin::urdf_source(name) else {
                return Err(Error::UnknownBuiltin {
                    name: name.to_string(),
                    known: builtin::NAMES.join(", "),
                });
            };
            let tip = if base == Base::Fixed { tip.or(builtin::default_tip(name)) } else { tip };
            choose(tip, base, || urdf::chain_from_str(text, name, tip), || Tree::from_source(source, base))
        }
        Source::File(path) => {
            choose(tip, base, || urdf::chain_from_file(path, tip), || Tree::from_source(source, base))
        }
        Source::Text { text, name } => {
            choose(tip, base, || urdf::chain_from_str(text, name, tip), || Tree::from_source(source, base))
        }
    }
}

impl Tree {
    /// The whole tree of the robot at `source`, on `base`.
    pub fn from_source(source: Source, base: Base) -> Result<Tree> {
        match source {
            Source::Builtin(name) => Tree::builtin(name, base),
            Source::File(path) => urdf::tree_from_file(path, base),
            Source::Text { text, name } => urdf::tree_from_str(text, name, base),
        }
    }
}

fn choose(
    tip: Option<&str>,
    base: Base,
    chain: impl FnOnce() -> Result<Chain>,
    tree: impl FnOnce() -> Result<Tree>,
) -> Result<Loaded> {
    if base != Base::Fixed {
        if let Some(tip) = tip {
            return Err(Error::parameter(
                "tip",
                tip,
                format!(
                    "a tip names a chain on a fixed base, not on a {} base: name the link among the frames instead",
                    base.name()
                ),
            ));
        }
        return Ok(Loaded::Tree(tree()?));
    }
    match chain() {
        Ok(chain) => Ok(Loaded::Chain(chain)),
        Err(Error::AmbiguousTip { .. }) if tip.is_none() => Ok(Loaded::Tree(tree()?)),
        // A floating or planar joint in the file: the chain kernels cannot take it, the tree
        // can. Without a tip the robot is the tree; a tip through it is refused as such.
        Err(Error::UnsupportedJoint { source_name, joint, kind })
            if kind == "floating" || kind == "planar" =>
        {
            match tip {
                None => Ok(Loaded::Tree(tree()?)),
                Some(tip) => Err(Error::BadJoint {
                    source_name,
                    joint,
                    message: format!(
                        "a {kind} joint, which a chain to a tip ('{tip}') cannot take (only revolute, continuous, prismatic and fixed joints): the whole tree takes it, without a tip (name the link among the frames)"
                    ),
                }),
            }
        }
        Err(e) => Err(e),
    }
}

//! URDF → [`Chain`], read from the XML tree (`roxmltree`), tolerant where Pinocchio is.
//!
//! The chain runs from the root link to a chosen tip. Continuous joints become revolute joints
//! without limits; fixed joints fold into the next transform. Mimic joints on the chain follow
//! their master (`θ = multiplier · θ_master + offset`), which becomes one of the chain's
//! coordinates wherever it is in the file. Everything rigidly attached to a moving link (fixed
//! children, and branches off the chain whose joints no coordinate drives, held at zero) folds
//! its inertia into that link; the links below a joint off the chain that a coordinate drives
//! (the Panda's other finger) move with it, as the chain's branches ([`Chain::branches`]).
//!
//! Only what a command uses can fail:
//! - elements that are never read (visual, collision, material, texture, gazebo, transmission,
//!   sensor, unknown tags) are skipped whatever they hold;
//! - the tree (every joint's name, parent and child) and the joints on the chain (origin, axis,
//!   limits, mimic) must be well formed and finite, and an error names the element and its line;
//! - inertias are taken as given: a non-physical one is a warning on its link, and a broken or
//!   non-finite one an error only for the commands that use it ([`Chain::check_inertias`]).
//!   Links that no joint of the chain moves are not used at all.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use roxmltree::Node;

use super::chain::{Chain, ChainParts, InertiaNote, Joint, JointKind, Limits, Mimic};
use super::tree::{Base, Tree};

mod tree;
use crate::error::{Error, Result, short};
use crate::lie::{Pose, SpatialInertia, Twist};

/// The most bytes of a URDF file read: the largest robots' files take a few megabytes (their
/// meshes are files of their own).
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// Reads a URDF file and cuts its chain at `tip` (or at the single leaf). The file is read up to
/// [`MAX_FILE_BYTES`], and decoded as [`decode`] says.
pub fn chain_from_file(path: &Path, tip: Option<&str>) -> Result<Chain> {
    let (text, name) = read_file(path)?;
    chain_from_str(&text, &name, tip)
}

/// A URDF file's text and the name that errors give it: read up to [`MAX_FILE_BYTES`], and
/// decoded as [`decode`] says.
fn read_file(path: &Path) -> Result<(String, String)> {
    use std::io::Read;
    let name = path.display().to_string();
    let urdf = |message: String| Error::Urdf { source_name: name.clone(), message };
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let meta = file.metadata().map_err(|e| Error::io(path, e))?;
    if meta.is_dir() {
        return Err(urdf("a folder, not a URDF file".into()));
    }
    let too_long = |n: Option<u64>| {
        let what = n.map_or(format!("more than {MAX_FILE_BYTES} bytes"), |n| format!("{n} bytes"));
        urdf(format!("{what}, past the {MAX_FILE_BYTES} that a URDF file is read up to"))
    };
    if meta.is_file() && meta.len() > MAX_FILE_BYTES {
        return Err(too_long(Some(meta.len())));
    }
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(|e| Error::io(path, e))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_long(None));
    }
    let text = decode(&bytes).map_err(urdf)?.into_owned();
    Ok((text, name))
}

/// The text of a URDF file's bytes: UTF-8 (the XML default), or ISO-8859-1 where the XML
/// declaration says so (`encoding="ISO-8859-1"`, or `latin1`), each byte its own character. A
/// file that is neither is refused, naming the line and the byte offset of its first byte that
/// is not UTF-8, and the encoding it declares.
///
/// ```
/// use screwbatch::model::urdf::decode;
/// let latin1 = b"<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>\n<robot name=\"caf\xe9\"/>";
/// assert_eq!(decode(latin1)?, "<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>\n<robot name=\"caf\u{e9}\"/>");
/// let e = decode(b"<robot>\n<link name=\"caf\xe9\"/>").unwrap_err();
/// assert!(e.starts_with("line 2, byte 23 (0xe9): not UTF-8"), "{e}");
/// # Ok::<(), String>(())
/// ```
pub fn decode(bytes: &[u8]) -> std::result::Result<std::borrow::Cow<'_, str>, String> {
    let declared = declared_encoding(bytes);
    let latin1 = declared.as_deref().is_some_and(|e| {
        ["iso-8859-1", "iso8859-1", "iso_8859-1", "latin1", "latin-1", "l1"]
            .contains(&e.to_ascii_lowercase().as_str())
    });
    if latin1 {
        return Ok(bytes.iter().map(|&b| char::from(b)).collect::<String>().into());
    }
    let e = match std::str::from_utf8(bytes) {
        Ok(text) => return Ok(text.into()),
        Err(e) => e,
    };
    let at = e.valid_up_to();
    let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() + 1;
    let hint = match (bytes, declared) {
        ([0xff, 0xfe, ..] | [0xfe, 0xff, ..], _) => {
            "the file is UTF-16 (its byte-order mark): convert it to UTF-8".into()
        }
        (_, Some(e)) if !e.eq_ignore_ascii_case("utf-8") && !e.eq_ignore_ascii_case("utf8") => {
            format!("the file declares encoding \"{e}\", which is not read here: convert it to UTF-8")
        }
        _ => "convert the file to UTF-8, or declare its encoding (encoding=\"ISO-8859-1\")".into(),
    };
    Err(format!("line {line}, byte {at} (0x{:02x}): not UTF-8; {hint}", bytes[at]))
}

/// The `encoding` of an XML declaration at the start of `bytes` (`<?xml version="1.0"
/// encoding="UTF-8"?>`), if it declares one.
fn declared_encoding(bytes: &[u8]) -> Option<String> {
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    let head = bytes.strip_prefix(b"<?xml")?;
    let end = head.windows(2).take(512).position(|w| w == b"?>")?;
    let head = std::str::from_utf8(&head[..end]).ok()?;
    let rest = &head[head.find("encoding")? + "encoding".len()..];
    let rest = rest.trim_start().strip_prefix('=')?.trim_start();
    let quote = rest.chars().next().filter(|c| *c == '"' || *c == '\'')?;
    let value = &rest[1..];
    Some(value[..value.find(quote)?].to_string())
}

/// Parses URDF text; `source_name` names it in errors.
pub fn chain_from_str(text: &str, source_name: &str, tip: Option<&str>) -> Result<Chain> {
    let doc = parse(text, source_name)?;
    let file = File::read(&doc, source_name)?;
    Links::new(&file)?.chain(tip)
}

/// Reads a URDF file as the whole tree of its root link, on `base`.
pub fn tree_from_file(path: &Path, base: Base) -> Result<Tree> {
    let (text, name) = read_file(path)?;
    tree_from_str(&text, &name, base)
}

/// Parses URDF text as the whole tree of its root link, on `base`; `source_name` names it in
/// errors.
pub fn tree_from_str(text: &str, source_name: &str, base: Base) -> Result<Tree> {
    let doc = parse(text, source_name)?;
    let file = File::read(&doc, source_name)?;
    Links::new(&file)?.tree(base)
}

fn parse<'i>(text: &'i str, source_name: &str) -> Result<roxmltree::Document<'i>> {
    let options = roxmltree::ParsingOptions { allow_dtd: true, ..Default::default() };
    roxmltree::Document::parse_with_options(text, options)
        .map_err(|e| Error::Urdf { source_name: source_name.into(), message: e.to_string() })
}

/// What went wrong with one element, before it is known whether the element is used.
#[derive(Clone, Debug)]
struct Flaw {
    line: u32,
    element: String,
    message: String,
}

impl Flaw {
    fn new(node: Node, element: String, message: String) -> Self {
        let line = node.document().text_pos_at(node.range().start).row;
        Self { line, element, message }
    }
}

impl std::fmt::Display for Flaw {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: {}: {}", self.line, self.element, self.message)
    }
}

type Parsed<T> = std::result::Result<T, Flaw>;

/// `count` finite numbers in attribute `attr` of `node`, or `default` when it is absent.
fn numbers<const N: usize>(node: Node, attr: &str, default: [f64; N]) -> Parsed<[f64; N]> {
    let Some(text) = node.attribute(attr) else { return Ok(default) };
    let flaw =
        |message: String| Flaw::new(node, format!("<{} {attr}=\"{text}\">", node.tag_name().name()), message);
    let parts: Vec<&str> = text.split_whitespace().collect();
    if parts.len() != N {
        return Err(flaw(format!("{} numbers, expected {N}", parts.len())));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p.parse::<f64>().map_err(|_| flaw(format!("'{p}' is not a number")))?;
        if !o.is_finite() {
            return Err(flaw(format!("{p} is not finite")));
        }
    }
    Ok(out)
}

fn number(node: Node, attr: &str, default: f64) -> Parsed<f64> {
    numbers::<1>(node, attr, [default]).map(|[x]| x)
}

fn child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    node.children().find(|c| c.has_tag_name(tag))
}

/// `<origin xyz rpy>`: the identity when absent.
fn origin(parent: Node) -> Parsed<Pose> {
    match child(parent, "origin") {
        None => Ok(Pose::identity()),
        Some(o) => Ok(Pose::from_xyz_rpy(numbers(o, "xyz", [0.0; 3])?, numbers(o, "rpy", [0.0; 3])?)),
    }
}

/// A link's `<inertial>` in the link frame; `None` without one.
fn inertial(link: Node) -> Parsed<Option<SpatialInertia>> {
    let Some(node) = child(link, "inertial") else { return Ok(None) };
    let o = origin(node)?;
    let missing = |tag: &str| Flaw::new(node, "<inertial>".into(), format!("no <{tag}> element"));
    let m = child(node, "mass").ok_or_else(|| missing("mass"))?;
    if m.attribute("value").is_none() {
        return Err(Flaw::new(m, "<mass>".into(), "no value attribute".into()));
    }
    let mass = number(m, "value", 0.0)?;
    let i = child(node, "inertia").ok_or_else(|| missing("inertia"))?;
    let get = |a: &str| number(i, a, 0.0);
    let (xx, xy, xz, yy, yz, zz) =
        (get("ixx")?, get("ixy")?, get("ixz")?, get("iyy")?, get("iyz")?, get("izz")?);
    let local = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
    Ok(Some(SpatialInertia::from_parts(mass, o.p, o.r * local * o.r.transpose())))
}

/// A joint's limits as checked, as the file writes them, and why it is unlimited where it is.
type LimitsRead = (Option<Limits>, Option<[f64; 2]>, Option<String>);

/// The joint types of URDF.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum JointType {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    /// Six degrees of freedom: a free joint of the tree.
    Floating,
    /// Three in the joint frame's xy plane: a planar joint of the tree.
    Planar,
    /// `spherical`, which URDF's parsers know and its specification does not.
    Other,
}

/// One `<joint>`: its place in the tree, always read, and the rest, read when it is used.
struct UrdfJoint<'a, 'i> {
    node: Node<'a, 'i>,
    name: &'a str,
    type_name: &'a str,
    kind: JointType,
    parent: &'a str,
    child: &'a str,
}

impl UrdfJoint<'_, '_> {
    fn flaw(&self, element: &str, message: String) -> Flaw {
        Flaw::new(self.node, element.into(), message)
    }

    fn origin(&self) -> Parsed<Pose> {
        origin(self.node)
    }

    /// The unit axis; URDF's default is x.
    fn axis(&self) -> Parsed<Vector3<f64>> {
        let xyz = match child(self.node, "axis") {
            None => [1.0, 0.0, 0.0],
            Some(a) => numbers(a, "xyz", [1.0, 0.0, 0.0])?,
        };
        let axis = Vector3::from(xyz);
        if axis.norm() < 1e-9 {
            return Err(self.flaw("<axis>", format!("{xyz:?} is not a direction")));
        }
        Ok(axis.normalize())
    }

    /// `<limit lower upper>` as written (URDF's defaults are 0), `None` without the element.
    fn file_limits(&self) -> Parsed<Option<[f64; 2]>> {
        match child(self.node, "limit") {
            None => Ok(None),
            Some(l) => Ok(Some([number(l, "lower", 0.0)?, number(l, "upper", 0.0)?])),
        }
    }

    /// The limits the chain checks, and why there are none when there are none. Missing, empty
    /// or inverted limits leave the joint unlimited, as Pinocchio leaves them.
    fn limits(&self) -> Parsed<LimitsRead> {
        let file = self.file_limits()?;
        if self.kind == JointType::Continuous {
            return Ok((None, file, Some("continuous".into())));
        }
        Ok(match file {
            None => (None, None, Some("no <limit> element".into())),
            Some([lower, upper]) if lower < upper => (Some(Limits { lower, upper }), file, None),
            Some([lower, upper]) if lower == upper => {
                (None, file, Some(format!("empty limits [{}, {}] in the file", short(lower), short(upper))))
            }
            Some([lower, upper]) => (
                None,
                file,
                Some(format!("inverted limits [{}, {}] in the file", short(lower), short(upper))),
            ),
        })
    }

    /// `<mimic joint multiplier offset>`; URDF's defaults are 1 and 0.
    fn mimic(&self) -> Parsed<Option<Mimic>> {
        let Some(m) = child(self.node, "mimic") else { return Ok(None) };
        let joint = m
            .attribute("joint")
            .ok_or_else(|| Flaw::new(m, "<mimic>".into(), "no joint attribute".into()))?;
        Ok(Some(Mimic {
            joint: joint.to_string(),
            multiplier: number(m, "multiplier", 1.0)?,
            offset: number(m, "offset", 0.0)?,
        }))
    }

    fn moving_kind(&self) -> Option<JointKind> {
        match self.kind {
            JointType::Revolute | JointType::Continuous => Some(JointKind::Revolute),
            JointType::Prismatic => Some(JointKind::Prismatic),
            _ => None,
        }
    }
}

/// The links and joints of a file, with their names, nothing else read yet.
struct File<'a, 'i> {
    src: &'a str,
    name: String,
    links: Vec<Node<'a, 'i>>,
    link_names: Vec<&'a str>,
    joints: Vec<UrdfJoint<'a, 'i>>,
}

impl<'a, 'i> File<'a, 'i> {
    fn read(doc: &'a roxmltree::Document<'i>, src: &'a str) -> Result<Self> {
        let root = doc.root_element();
        let urdf = |message: String| Error::Urdf { source_name: src.into(), message };
        if !root.has_tag_name("robot") {
            return Err(urdf(format!("the root element is <{}>, not <robot>", root.tag_name().name())));
        }
        let at = |n: Node| doc.text_pos_at(n.range().start).row;
        let name_of = |n: Node<'a, 'i>, what: &str| {
            n.attribute("name").ok_or_else(|| urdf(format!("line {}: a <{what}> without a name", at(n))))
        };
        // The elements named `tag`, each with its name, which must be unique.
        let named = |tag: &str| -> Result<Vec<(Node<'a, 'i>, &'a str)>> {
            let mut seen = HashSet::new();
            root.children()
                .filter(|n| n.has_tag_name(tag))
                .map(|n| {
                    let name = name_of(n, tag)?;
                    if !seen.insert(name) {
                        return Err(urdf(format!("line {}: a second {tag} named '{name}'", at(n))));
                    }
                    Ok((n, name))
                })
                .collect()
        };
        let (links, link_names) = named("link")?.into_iter().unzip();
        let mut joints = Vec::new();
        for (n, name) in named("joint")? {
            let bad = |message: String| Error::BadJoint {
                source_name: src.into(),
                joint: name.into(),
                message: format!("line {}: {message}", at(n)),
            };
            let link = |tag: &str| -> Result<&'a str> {
                let c = child(n, tag).ok_or_else(|| bad(format!("no <{tag}> element")))?;
                c.attribute("link").ok_or_else(|| bad(format!("<{tag}> has no link attribute")))
            };
            let type_name = n.attribute("type").ok_or_else(|| bad("no type attribute".into()))?;
            let kind = match type_name {
                "revolute" => JointType::Revolute,
                "continuous" => JointType::Continuous,
                "prismatic" => JointType::Prismatic,
                "fixed" => JointType::Fixed,
                "floating" => JointType::Floating,
                "planar" => JointType::Planar,
                "spherical" => JointType::Other,
                other => return Err(bad(format!("unknown joint type '{other}'"))),
            };
            joints.push(UrdfJoint {
                node: n,
                name,
                type_name,
                kind,
                parent: link("parent")?,
                child: link("child")?,
            });
        }
        Ok(Self {
            src,
            name: root.attribute("name").unwrap_or("robot").to_string(),
            links,
            link_names,
            joints,
        })
    }
}

/// A joint's unit twist in its own frame.
fn unit_twist(kind: JointKind, axis: &Vector3<f64>) -> Twist {
    match kind {
        JointKind::Revolute => Twist::revolute(axis, &Vector3::zeros()),
        JointKind::Prismatic => Twist::prismatic(axis),
    }
}

/// A joint off the chain that a coordinate drives: `θ = a q[c] + b`.
struct Mover {
    joint: Joint,
    coupling: (usize, f64, f64),
    unit: Twist,
}

/// The chain's joints as the loader builds them, for its branches to start from.
struct Prefix<'p, 'a> {
    joints: &'p [Joint],
    coupling: &'p [(usize, f64, f64)],
    screws: &'p [Twist],
    homes: &'p [Pose],
    segment: &'p HashMap<&'a str, Option<usize>>,
}

/// The link tree of a URDF, checked: every parent link exists, each link has one parent at most,
/// and there is no cycle. A joint to a child link that does not exist holds nothing
/// and is left out, with a warning.
struct Links<'f, 'a, 'i> {
    file: &'f File<'a, 'i>,
    parent_joint: HashMap<&'a str, &'f UrdfJoint<'a, 'i>>,
    /// The links without a parent: one, unless the file holds several trees.
    roots: Vec<&'a str>,
    warnings: std::cell::RefCell<Vec<String>>,
}

impl<'f, 'a, 'i> Links<'f, 'a, 'i> {
    fn new(file: &'f File<'a, 'i>) -> Result<Self> {
        let src = file.src;
        let names: HashSet<&str> = file.link_names.iter().copied().collect();
        let mut parent_joint: HashMap<&str, &UrdfJoint> = HashMap::new();
        let mut warnings = Vec::new();
        for j in &file.joints {
            if !names.contains(j.child) && names.contains(j.parent) {
                warnings.push(format!(
                    "joint '{}' names child link '{}', which does not exist: the joint is left out",
                    j.name, j.child
                ));
                continue;
            }
            for (role, link) in [("parent", j.parent), ("child", j.child)] {
                if !names.contains(link) {
                    return Err(Error::MissingLink {
                        source_name: src.into(),
                        joint: j.name.into(),
                        role,
                        link: link.into(),
                    });
                }
            }
            if let Some(first) = parent_joint.insert(j.child, j) {
                return Err(Error::TwoParents {
                    source_name: src.into(),
                    link: j.child.into(),
                    first: first.name.into(),
                    second: j.name.into(),
                });
            }
        }
        // Walking up from any link must end at a root within as many steps as there are links.
        for &link in &file.link_names {
            let mut at = link;
            for _ in 0..=file.link_names.len() {
                match parent_joint.get(at) {
                    Some(j) => at = j.parent,
                    None => break,
                }
            }
            if parent_joint.contains_key(at) {
                return Err(Error::Cycle { source_name: src.into(), link: link.into() });
            }
        }
        let roots: Vec<&str> =
            file.link_names.iter().copied().filter(|l| !parent_joint.contains_key(l)).collect();
        if roots.is_empty() {
            return Err(Error::Urdf { source_name: src.into(), message: "no links".into() });
        }
        Ok(Self { file, parent_joint, roots, warnings: warnings.into() })
    }

    /// The root of the tree that holds `link`. Where the file holds several trees, the others
    /// are left out, with a warning.
    fn root_of(&self, link: &'a str) -> &'a str {
        let mut at = link;
        while let Some(j) = self.parent_joint.get(at) {
            at = j.parent;
        }
        if self.roots.len() > 1 {
            let others: Vec<&str> = self.roots.iter().copied().filter(|r| *r != at).collect();
            self.warnings.borrow_mut().push(format!(
                "the links form {} trees: the chain is in the tree of '{at}', and the trees of {} are left out",
                self.roots.len(),
                others.iter().map(|r| format!("'{r}'")).collect::<Vec<_>>().join(", ")
            ));
        }
        at
    }

    fn src(&self) -> &'a str {
        self.file.src
    }

    fn bad(&self, j: &UrdfJoint, flaw: Flaw) -> Error {
        Error::BadJoint { source_name: self.src().into(), joint: j.name.into(), message: flaw.to_string() }
    }

    /// The joints from the root down to `link`.
    fn path_to(&self, link: &str) -> Vec<&'f UrdfJoint<'a, 'i>> {
        let mut path = Vec::new();
        let mut at = link;
        while let Some(j) = self.parent_joint.get(at) {
            path.push(*j);
            at = j.parent;
        }
        path.reverse();
        path
    }

    /// The pose of a link in the root frame with every joint at zero.
    fn zero_pose(&self, link: &str) -> Parsed<Pose> {
        self.path_to(link).iter().try_fold(Pose::identity(), |h, j| Ok(h * j.origin()?))
    }

    fn choose_tip(&self, tip: Option<&str>) -> Result<&'a str> {
        let links = &self.file.link_names;
        if let Some(tip) = tip {
            return links.iter().find(|l| **l == tip).copied().ok_or_else(|| Error::UnknownTip {
                source_name: self.src().into(),
                tip: tip.into(),
                links: links.join(", "),
            });
        }
        let parents: HashSet<&str> = self.parent_joint.values().map(|j| j.parent).collect();
        let leaves: Vec<&str> = links.iter().copied().filter(|l| !parents.contains(l)).collect();
        match leaves.as_slice() {
            [leaf] => Ok(leaf),
            _ => Err(Error::AmbiguousTip { source_name: self.src().into(), leaves: leaves.join(", ") }),
        }
    }

    /// A moving joint as the chain lists it: name, kind, limits, mimic.
    fn joint(&self, j: &UrdfJoint, kind: JointKind) -> Result<Joint> {
        let (limits, file_limits, unlimited) = j.limits().map_err(|f| self.bad(j, f))?;
        Ok(Joint {
            name: j.name.into(),
            kind,
            limits,
            file_limits,
            unlimited,
            child_link: j.child.into(),
            mimic: j.mimic().map_err(|f| self.bad(j, f))?,
        })
    }

    /// Follows `<mimic>` up to the joint that moves freely: `(master, multiplier, offset)` with
    /// `θ_j = multiplier · θ_master + offset`.
    fn master_of(&self, j: &'f UrdfJoint<'a, 'i>, warn: bool) -> Result<(&'f UrdfJoint<'a, 'i>, f64, f64)> {
        let (mut at, mut a, mut b) = (j, 1.0, 0.0);
        for _ in 0..=self.file.joints.len() {
            let Some(m) = at.mimic().map_err(|f| self.bad(at, f))? else { return Ok((at, a, b)) };
            let Some(master) = self.file.joints.iter().find(|k| k.name == m.joint) else {
                // As Pinocchio without mimic support: the joint moves on its own.
                if warn {
                    self.warnings.borrow_mut().push(format!(
                        "joint '{}' mimics '{}', which is not a joint of the file: it moves as a joint of its own",
                        at.name, m.joint
                    ));
                }
                return Ok((at, a, b));
            };
            if master.moving_kind().is_none() {
                return Err(Error::BadJoint {
                    source_name: self.src().into(),
                    joint: at.name.into(),
                    message: format!("it mimics '{}', a {} joint", master.name, master.type_name),
                });
            }
            // θ_at = m θ_master + o, and θ_j = a θ_at + b.
            (a, b) = (a * m.multiplier, a * m.offset + b);
            at = master;
        }
        Err(Error::BadJoint {
            source_name: self.src().into(),
            joint: j.name.into(),
            message: "its <mimic> elements form a cycle".into(),
        })
    }

    fn chain(&self, tip: Option<&str>) -> Result<Chain> {
        let tip = self.choose_tip(tip)?;
        let root = self.root_of(tip);
        let path = self.path_to(tip);
        let mut coordinates: Vec<Joint> = Vec::new();
        let mut chain_joints = Vec::new();
        // Per joint on the chain: its coordinate, and θ = a q + b.
        let mut coupling: Vec<(usize, f64, f64)> = Vec::new();
        let (mut screws, mut homes) = (Vec::new(), Vec::new());
        // The segment of each link on the path: the index of the last moving joint above it.
        let mut segment: HashMap<&str, Option<usize>> = HashMap::from([(root, None)]);
        let mut h = Pose::identity();
        for j in &path {
            h = h * j.origin().map_err(|f| self.bad(j, f))?;
            let Some(kind) = j.moving_kind() else {
                if matches!(j.kind, JointType::Other | JointType::Floating | JointType::Planar) {
                    return Err(Error::UnsupportedJoint {
                        source_name: self.src().into(),
                        joint: j.name.into(),
                        kind: j.type_name.into(),
                    });
                }
                let above = segment[j.parent];
                segment.insert(j.child, above);
                continue;
            };
            let axis = j.axis().map_err(|f| self.bad(j, f))?;
            let (master, a, b) = self.master_of(j, true)?;
            let index = match coordinates.iter().position(|c| c.name == master.name) {
                Some(i) => i,
                None => {
                    let kind = master.moving_kind().expect("a master moves as its mimic does");
                    coordinates.push(Joint { mimic: None, ..self.joint(master, kind)? });
                    coordinates.len() - 1
                }
            };
            let mut joint = self.joint(j, kind)?;
            joint.mimic = None;
            if j.name != master.name {
                joint.mimic = Some(Mimic { joint: master.name.into(), multiplier: a, offset: b });
            }
            screws.push(h.act_twist(&unit_twist(kind, &axis)));
            homes.push(h);
            coupling.push((index, a, b));
            segment.insert(j.child, Some(chain_joints.len()));
            chain_joints.push(joint);
        }
        if chain_joints.is_empty() {
            return Err(Error::NoJoints {
                source_name: self.src().into(),
                base: root.into(),
                tip: tip.into(),
            });
        }

        // The joints off the chain that a coordinate drives, by name: the branches' joints.
        let on_path: HashSet<&str> = path.iter().map(|j| j.name).collect();
        let mut movers: HashMap<&str, Mover> = HashMap::new();
        for j in self.file.joints.iter().filter(|j| !on_path.contains(j.name)) {
            if let Some(m) = self.mover(j, &coordinates) {
                movers.insert(j.name, m);
            }
        }

        // Fold every link's inertia into the segment that carries it rigidly, as given; a link
        // below a joint off the chain that a coordinate drives goes to that joint's branch.
        let mut inertias = vec![SpatialInertia::zero(); chain_joints.len()];
        let mut notes = Vec::new();
        // Per branch (its last moving joint, in the file's order of links): the bodies on it.
        let mut branch_bodies: Vec<(&str, Vec<(SpatialInertia, Pose)>)> = Vec::new();
        for (&link, &node) in self.file.link_names.iter().zip(&self.file.links) {
            let joints = self.path_to(link);
            if joints.first().map_or(link, |j| j.parent) != root {
                continue; // another tree
            }
            let split = joints.iter().take_while(|j| on_path.contains(j.name)).count();
            let seg = if split == 0 { None } else { segment[joints[split - 1].child] };
            let mover = joints[split..].iter().rev().find(|j| movers.contains_key(j.name));
            if seg.is_none() && mover.is_none() {
                continue; // fixed to the base
            }
            let placed = inertial(node).and_then(|b| Ok((b, self.zero_pose(link)?)));
            let (body, pose) = match placed {
                Ok((None, _)) => continue,
                Ok((Some(body), pose)) => (body, pose),
                Err(flaw) => {
                    notes.push(InertiaNote::new(link, flaw.to_string(), true));
                    continue;
                }
            };
            if let Err(problem) = body.check() {
                notes.push(InertiaNote::new(link, problem.to_string(), problem.is_fatal()));
            }
            match (mover, seg) {
                (Some(m), _) => match branch_bodies.iter_mut().find(|b| b.0 == m.name) {
                    Some(b) => b.1.push((body, pose)),
                    None => branch_bodies.push((m.name, vec![(body, pose)])),
                },
                (None, Some(seg)) => {
                    let in_joint_frame = homes[seg].inverse() * pose;
                    inertias[seg] = inertias[seg].combined(&body.transformed(&in_joint_frame));
                }
                (None, None) => unreachable!("skipped above"),
            }
        }
        let prefix = Prefix {
            joints: &chain_joints,
            coupling: &coupling,
            screws: &screws,
            homes: &homes,
            segment: &segment,
        };
        let branches = branch_bodies
            .into_iter()
            .map(|(last, bodies)| self.branch(last, &bodies, &movers, &prefix, &coordinates, root))
            .collect();

        Ok(Chain::from_parts(ChainParts {
            name: self.file.name.clone(),
            base_link: root.to_string(),
            tip_link: tip.to_string(),
            coordinates,
            chain_joints,
            coupling,
            space_screws: screws,
            link_homes: homes,
            home: h,
            link_inertias: inertias,
            inertia_notes: notes,
            warnings: self.warnings.take(),
            branches,
        }))
    }

    /// How a joint off the chain moves: with the coordinate its master is (directly, or
    /// through `<mimic>`), or not at all (`None`: held at zero, as is a joint whose mimic or
    /// axis cannot be read; kinematics never use it, and it is not an error).
    fn mover(&self, j: &'f UrdfJoint<'a, 'i>, coordinates: &[Joint]) -> Option<Mover> {
        let kind = j.moving_kind()?;
        let (master, a, b) = self.master_of(j, false).ok()?;
        let c = coordinates.iter().position(|c| c.name == master.name)?;
        let axis = j.axis().ok()?;
        let mut joint = self.joint(j, kind).ok()?;
        joint.mimic =
            (j.name != master.name).then(|| Mimic { joint: master.name.into(), multiplier: a, offset: b });
        Some(Mover { joint, coupling: (c, a, b), unit: unit_twist(kind, &axis) })
    }

    /// The branch whose last moving joint is `last`: the chain's joints down to where the
    /// branch leaves it, then the moving joints off the chain down to `last`, the branch's
    /// `bodies` (with their poses at zero) on its last link and no mass elsewhere.
    fn branch(
        &self,
        last: &str,
        bodies: &[(SpatialInertia, Pose)],
        movers: &HashMap<&str, Mover>,
        prefix: &Prefix,
        coordinates: &[Joint],
        root: &str,
    ) -> Chain {
        let end = &movers[last].joint.child_link;
        let path = self.path_to(end);
        let split = path.iter().take_while(|j| prefix.segment.contains_key(j.child)).count();
        let (attach, k) = match split {
            0 => (root, 0),
            _ => (path[split - 1].child, prefix.segment[path[split - 1].child].map_or(0, |s| s + 1)),
        };
        let mut joints = prefix.joints[..k].to_vec();
        let mut coupling = prefix.coupling[..k].to_vec();
        let mut screws = prefix.screws[..k].to_vec();
        let mut homes = prefix.homes[..k].to_vec();
        let mut h = self.zero_pose(attach).expect("the chain's own links are placed");
        for j in &path[split..] {
            h = h * j.origin().expect("a link with an inertia is placed");
            if let Some(m) = movers.get(j.name) {
                screws.push(h.act_twist(&m.unit));
                homes.push(h);
                coupling.push(m.coupling);
                joints.push(m.joint.clone());
            }
        }
        let last_home = *homes.last().expect("a branch ends on a moving joint");
        let mut inertias = vec![SpatialInertia::zero(); joints.len()];
        for (body, pose) in bodies {
            let at = inertias.len() - 1;
            inertias[at] = inertias[at].combined(&body.transformed(&(last_home.inverse() * *pose)));
        }
        Chain::from_parts(ChainParts {
            name: format!("{} (branch to '{end}')", self.file.name),
            base_link: root.into(),
            tip_link: end.clone(),
            coordinates: coordinates.to_vec(),
            chain_joints: joints,
            coupling,
            space_screws: screws,
            link_homes: homes,
            home: last_home,
            link_inertias: inertias,
            inertia_notes: Vec::new(),
            warnings: Vec::new(),
            branches: Vec::new(),
        })
    }
}

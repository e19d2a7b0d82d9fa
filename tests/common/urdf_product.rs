//! An independent forward kinematics: the plain product of a URDF's joint transforms,
//! `origin · motion(θ)`, read straight from the XML with roxmltree and nalgebra's own
//! rotations (not the chain code). Mimic joints take `θ = multiplier · θ_master + offset`.

use std::collections::HashMap;

use nalgebra::{Isometry3, Matrix4, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};

struct UrdfJoint {
    name: String,
    kind: String,
    parent: String,
    child: String,
    origin: Matrix4<f64>,
    axis: Unit<Vector3<f64>>,
    /// `(master, multiplier, offset)`.
    mimic: Option<(String, f64, f64)>,
}

/// A link's `<inertial>` in the link frame: mass, centre of mass, rotational inertia about it.
pub struct Inertial {
    pub link: String,
    pub mass: f64,
    pub com: Vector3<f64>,
    pub inertia: nalgebra::Matrix3<f64>,
}

/// A URDF's joints and inertials, read once.
pub struct Product {
    joints: Vec<UrdfJoint>,
    pub inertials: Vec<Inertial>,
}

fn numbers(node: Option<roxmltree::Node>, attr: &str, default: [f64; 3]) -> [f64; 3] {
    node.and_then(|n| n.attribute(attr)).map_or(default, |s| {
        let v: Vec<f64> = s.split_whitespace().map(|x| x.parse().unwrap()).collect();
        [v[0], v[1], v[2]]
    })
}

fn child<'a, 'i>(n: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    n.children().find(|c| c.has_tag_name(tag))
}

impl Product {
    pub fn new(text: &str) -> Self {
        let doc = roxmltree::Document::parse_with_options(
            text,
            roxmltree::ParsingOptions { allow_dtd: true, ..Default::default() },
        )
        .unwrap();
        let joints = doc
            .root_element()
            .children()
            .filter(|n| n.has_tag_name("joint"))
            .map(|j| {
                let link = |tag: &str| child(j, tag).unwrap().attribute("link").unwrap().to_string();
                let o = child(j, "origin");
                let [r, p, y] = numbers(o, "rpy", [0.0; 3]);
                let origin = Isometry3::from_parts(
                    Translation3::from(Vector3::from(numbers(o, "xyz", [0.0; 3]))),
                    UnitQuaternion::from_euler_angles(r, p, y),
                );
                let mimic = child(j, "mimic").map(|m| {
                    let get = |a: &str, d: f64| m.attribute(a).map_or(d, |s| s.parse().unwrap());
                    (m.attribute("joint").unwrap().to_string(), get("multiplier", 1.0), get("offset", 0.0))
                });
                UrdfJoint {
                    name: j.attribute("name").unwrap().into(),
                    kind: j.attribute("type").unwrap().into(),
                    parent: link("parent"),
                    child: link("child"),
                    origin: origin.to_homogeneous(),
                    axis: Unit::new_normalize(Vector3::from(numbers(
                        child(j, "axis"),
                        "xyz",
                        [1.0, 0.0, 0.0],
                    ))),
                    mimic,
                }
            })
            .collect();
        let inertials = doc
            .root_element()
            .children()
            .filter(|n| n.has_tag_name("link"))
            .filter_map(|l| {
                let i = child(l, "inertial")?;
                let o = child(i, "origin");
                let [r, p, y] = numbers(o, "rpy", [0.0; 3]);
                let rot = Rotation3::from_euler_angles(r, p, y);
                let m = child(i, "inertia").unwrap();
                let get = |a: &str| m.attribute(a).map_or(0.0, |s| s.trim().parse::<f64>().unwrap());
                let (xx, xy, xz, yy, yz, zz) =
                    (get("ixx"), get("ixy"), get("ixz"), get("iyy"), get("iyz"), get("izz"));
                let local = nalgebra::Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
                Some(Inertial {
                    link: l.attribute("name").unwrap().into(),
                    mass: child(i, "mass").unwrap().attribute("value").unwrap().trim().parse().unwrap(),
                    com: Vector3::from(numbers(o, "xyz", [0.0; 3])),
                    inertia: rot.matrix() * local * rot.matrix().transpose(),
                })
            })
            .collect();
        Self { joints, inertials }
    }

    /// The values by name of every joint that moves freely: the chain's coordinates at `q`,
    /// every other joint of the file (not a mimic) at zero.
    pub fn all_values(&self, chain: &screwbatch::Chain, q: &[f64]) -> HashMap<String, f64> {
        let mut v: HashMap<String, f64> =
            self.joints.iter().filter(|j| j.mimic.is_none()).map(|j| (j.name.clone(), 0.0)).collect();
        v.extend(values(chain, q));
        v
    }

    /// The value of joint `name`: its own, or its master's through `<mimic>`.
    fn value(&self, name: &str, values: &HashMap<String, f64>) -> f64 {
        if let Some(v) = values.get(name) {
            return *v;
        }
        let j = self.joints.iter().find(|j| j.name == name).unwrap();
        let (master, a, b) = j.mimic.as_ref().unwrap_or_else(|| panic!("no value for joint {name}"));
        a * self.value(master, values) + b
    }

    /// The pose of `link` in the root frame; `values` holds the joints that move freely, by name.
    pub fn fk(&self, link: &str, values: &HashMap<String, f64>) -> Matrix4<f64> {
        let mut path = Vec::new();
        let mut at = link;
        while let Some(j) = self.joints.iter().find(|j| j.child == at) {
            path.push(j);
            at = &j.parent;
        }
        path.iter().rev().fold(Matrix4::identity(), |h, j| {
            let motion = match j.kind.as_str() {
                "revolute" | "continuous" => {
                    Rotation3::from_axis_angle(&j.axis, self.value(&j.name, values)).to_homogeneous()
                }
                "prismatic" => {
                    Translation3::from(j.axis.into_inner() * self.value(&j.name, values)).to_homogeneous()
                }
                _ => Matrix4::identity(),
            };
            h * j.origin * motion
        })
    }
}

/// [`Product::fk`] of a file read for the one call.
pub fn fk(text: &str, link: &str, values: &HashMap<String, f64>) -> Matrix4<f64> {
    Product::new(text).fk(link, values)
}

/// The values by name of a chain's coordinates at `q`.
pub fn values(chain: &screwbatch::Chain, q: &[f64]) -> HashMap<String, f64> {
    chain.joints().iter().zip(q).map(|(j, &x)| (j.name.clone(), x)).collect()
}

//! A network of chapter 3's elements read from JSON: bodies, springs between two ends (bodies,
//! fixed frames, the supervisor), dampers on bodies, gravity and the supervisor's motion
//! ([`crate::dynamics::network::Network`]). A file holds one network, or an array of them: a
//! batch, simulated side by side.
//!
//! ```json
//! {
//!   "gravity": [0, 0, -9.81],
//!   "bodies": [
//!     {"name": "box", "mass": 2.0, "inertia": [0.02, 0.03, 0.04],
//!      "pose": [0, 0, 0.5, 1, 0, 0, 0], "twist": [0, 0, 1, 0, 0, 0]}
//!   ],
//!   "springs": [
//!     {"a": "box", "b": {"fixed": [0, 0, 1, 1, 0, 0, 0]}, "k_rot": 5, "k_trans": [[80, 0, 0], [0, 80, 0], [0, 0, 120]]}
//!   ],
//!   "dampers": [{"body": "box", "c_rot": 0.1, "c_trans": 2}]
//! }
//! ```
//!
//! - A pose is `[x, y, z, qw, qx, qy, qz]`, its quaternion of unit norm within
//!   [`crate::model::tree::QUATERNION_NORM_TOLERANCE`] (as a free joint's); a twist `[ωx, ωy, ωz, vx,
//!   vy, vz]` in the body's frame; an inertia about the centre of mass, in the body's axes, three
//!   numbers (its diagonal) or a 3x3 matrix; `com` the centre of mass in the body's frame (zero
//!   by default).
//! - A spring's end is a body's name (its frame), `{"body": NAME, "offset": POSE}` (a frame
//!   fixed on it), `"world"` (the inertial frame), `{"fixed": POSE}`, or `"supervisor"`. Its
//!   stiffnesses `k_rot`, `k_trans` and `k_coupling` (`K_o`, `K_t`, `K_c` of eq. 3.15) are each a
//!   number (times the identity) or a 3x3 matrix; absent, zero.
//! - A damper is on a body: `c_rot` and `c_trans` (`R = diag(c_rot 1, c_trans 1)`), or `r`, a
//!   6x6 tensor in `(ω, v)` by `(m, f)`.
//! - `supervisor`: `{"pose": POSE, "twist": TWIST}`, moving at a constant body twist (still by
//!   default, at the identity).
//!
//! Numbers are finite: serde_json refuses `NaN`, infinities and numbers past f64's range.
//! Unknown keys are refused, so that a misspelt one is not silently left out; every error names
//! the file and the entry (`net.json: networks[2].springs[0].b: no body named 'lid'`).

use std::path::Path;

use nalgebra::{Matrix3, Matrix6, Quaternion, UnitQuaternion, Vector3};
use serde::Deserialize;

use crate::dynamics::network::{DamperLink, End, Network, SpringLink, Supervisor};
use crate::dynamics::rigid::BodyState;
use crate::error::{Error, Result};
use crate::lie::{Damper, Pose, SpatialInertia, Spring, Twist};

/// Three numbers (a diagonal), or a 3x3 matrix, rows first.
#[derive(Deserialize)]
#[serde(untagged)]
enum Matrix3Spec {
    Diagonal([f64; 3]),
    Full([[f64; 3]; 3]),
}

/// A number (times the identity), or a 3x3 matrix.
#[derive(Deserialize)]
#[serde(untagged)]
enum Stiffness {
    Scalar(f64),
    Full([[f64; 3]; 3]),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BodySpec {
    name: String,
    mass: f64,
    com: Option<[f64; 3]>,
    inertia: Matrix3Spec,
    pose: Option<[f64; 7]>,
    twist: Option<[f64; 6]>,
}

/// A frame fixed on a body (its own, without `offset`).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BodyEnd {
    body: String,
    offset: Option<[f64; 7]>,
}

/// A frame fixed in the inertial frame.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FixedEnd {
    fixed: [f64; 7],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpringSpec {
    /// Read by [`end`]: a name, or an object of one of two forms.
    a: serde_json::Value,
    b: serde_json::Value,
    k_rot: Option<Stiffness>,
    k_trans: Option<Stiffness>,
    k_coupling: Option<Stiffness>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DamperSpec {
    body: String,
    c_rot: Option<f64>,
    c_trans: Option<f64>,
    r: Option<[[f64; 6]; 6]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SupervisorSpec {
    pose: Option<[f64; 7]>,
    twist: Option<[f64; 6]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NetworkSpec {
    bodies: Vec<BodySpec>,
    #[serde(default)]
    springs: Vec<SpringSpec>,
    #[serde(default)]
    dampers: Vec<DamperSpec>,
    gravity: Option<[f64; 3]>,
    supervisor: Option<SupervisorSpec>,
}

/// The networks of the JSON file at `path`: one, or an array of them.
pub fn read_networks(path: &Path) -> Result<Vec<Network>> {
    let len = std::fs::metadata(path).map_err(|e| Error::io(path, e))?.len();
    // The parsed networks take some ten times the text: refused by name before it is read.
    crate::memory::fits(u128::from(len) * 10).map_err(|why| Error::Format {
        path: path.into(),
        message: format!("{len} bytes of JSON, whose networks need {why}"),
    })?;
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    networks_from_str(&text, &path.display().to_string())
}

/// The networks of JSON `text`, its errors named by `name`.
///
/// ```
/// let text = r#"{"bodies": [{"name": "b", "mass": 1, "inertia": [1, 1, 1]}],
///                "springs": [{"a": "b", "b": "world", "k_trans": 10}]}"#;
/// let nets = screwbatch::io::network::networks_from_str(text, "net.json")?;
/// assert_eq!((nets.len(), nets[0].bodies.len(), nets[0].springs.len()), (1, 1, 1));
/// let bad = r#"{"bodies": [{"name": "b", "mass": 1, "inertia": [1, 1, 1]}],
///               "springs": [{"a": "lid", "b": "world"}]}"#;
/// let e = screwbatch::io::network::networks_from_str(bad, "net.json").unwrap_err();
/// assert!(e.to_string().contains("springs[0].a: no body named 'lid'"), "{e}");
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn networks_from_str(text: &str, name: &str) -> Result<Vec<Network>> {
    let format = |message: String| Error::Format { path: name.into(), message };
    // An array is a batch, anything else one network: each parsed as what it claims to be, so
    // that serde's error says where it went wrong.
    let batch = text.trim_start().starts_with('[');
    let specs: Vec<NetworkSpec> = if batch {
        serde_json::from_str(text).map_err(|e| format(format!("networks: {e}")))?
    } else {
        vec![serde_json::from_str(text).map_err(|e| format(e.to_string()))?]
    };
    if specs.is_empty() {
        return Err(format("an empty array: give at least one network".into()));
    }
    specs
        .into_iter()
        .enumerate()
        .map(|(i, s)| {
            let at = if batch { format!("networks[{i}].") } else { String::new() };
            network(s, &at).map_err(format)
        })
        .collect()
}

/// A pose from `[x, y, z, qw, qx, qy, qz]`.
fn pose(v: &[f64; 7], what: &str) -> std::result::Result<Pose, String> {
    let q = Quaternion::new(v[3], v[4], v[5], v[6]);
    let norm = q.norm();
    if !((norm - 1.0).abs() <= crate::model::tree::QUATERNION_NORM_TOLERANCE) {
        return Err(format!(
            "{what}: its quaternion (qw qx qy qz) has norm {norm}, not 1 (within {:e})",
            crate::model::tree::QUATERNION_NORM_TOLERANCE
        ));
    }
    let r = UnitQuaternion::new_normalize(q).to_rotation_matrix().into_inner();
    Ok(Pose::new(r, Vector3::new(v[0], v[1], v[2])))
}

fn matrix3(m: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| m[r][c])
}

/// A stiffness as given: zero where absent.
fn stiffness(k: &Option<Stiffness>) -> Matrix3<f64> {
    match k {
        None => Matrix3::zeros(),
        Some(Stiffness::Scalar(x)) => Matrix3::identity() * *x,
        Some(Stiffness::Full(m)) => matrix3(m),
    }
}

fn network(s: NetworkSpec, at: &str) -> std::result::Result<Network, String> {
    let names: Vec<&str> = s.bodies.iter().map(|b| b.name.as_str()).collect();
    if let Some((i, n)) = names.iter().enumerate().find(|(i, n)| names[..*i].contains(n)) {
        return Err(format!("{at}bodies[{i}]: the name '{n}' is taken by an earlier body"));
    }
    if let Some(n) = names.iter().find(|n| ["world", "supervisor"].contains(n)) {
        return Err(format!(
            "{at}bodies: '{n}' names an end of its own (\"world\", \"supervisor\"): rename the body"
        ));
    }
    let body_index = |name: &str, what: &str| {
        names
            .iter()
            .position(|n| *n == name)
            .ok_or_else(|| format!("{what}: no body named '{name}' (the bodies: {})", names.join(", ")))
    };
    let mut bodies = Vec::with_capacity(s.bodies.len());
    let mut states = Vec::with_capacity(s.bodies.len());
    for (i, b) in s.bodies.iter().enumerate() {
        let what = format!("{at}bodies[{i}] ('{}')", b.name);
        let inertia = match &b.inertia {
            Matrix3Spec::Diagonal(d) => Matrix3::from_diagonal(&Vector3::from(*d)),
            Matrix3Spec::Full(m) => matrix3(m),
        };
        let com = Vector3::from(b.com.unwrap_or([0.0; 3]));
        if !(b.mass > 0.0) {
            return Err(format!("{what}.mass: {} kg: a free body needs a positive, finite mass", b.mass));
        }
        let body = SpatialInertia::new(b.mass, com, inertia).map_err(|e| format!("{what}: {e}"))?;
        bodies.push(body);
        let pose = match &b.pose {
            Some(p) => pose(p, &format!("{what}.pose"))?,
            None => Pose::identity(),
        };
        let t = b.twist.unwrap_or([0.0; 6]);
        states.push(BodyState {
            pose,
            twist: Twist::new(Vector3::new(t[0], t[1], t[2]), Vector3::new(t[3], t[4], t[5])),
        });
    }
    let end = |e: &serde_json::Value, what: &str| -> std::result::Result<End, String> {
        let object =
            |e: &serde_json::Value| e.as_object().map(|o| (o.contains_key("body"), o.contains_key("fixed")));
        Ok(match (e.as_str(), object(e)) {
            (Some("world"), _) => End::Fixed(Pose::identity()),
            (Some("supervisor"), _) => End::Supervisor,
            (Some(n), _) => End::Body { body: body_index(n, what)?, offset: Pose::identity() },
            (None, Some((true, false))) => {
                let b: BodyEnd = serde_json::from_value(e.clone()).map_err(|x| format!("{what}: {x}"))?;
                End::Body {
                    body: body_index(&b.body, what)?,
                    offset: match &b.offset {
                        Some(p) => pose(p, &format!("{what}.offset"))?,
                        None => Pose::identity(),
                    },
                }
            }
            (None, Some((false, true))) => {
                let f: FixedEnd = serde_json::from_value(e.clone()).map_err(|x| format!("{what}: {x}"))?;
                End::Fixed(pose(&f.fixed, &format!("{what}.fixed"))?)
            }
            _ => {
                let mut shown = e.to_string();
                if shown.len() > 60 {
                    shown = format!("{}…", shown.chars().take(60).collect::<String>());
                }
                return Err(format!(
                    "{what}: {shown} is not an end: give a body's name, \"world\", \"supervisor\", {{\"body\": NAME, \"offset\": POSE}} or {{\"fixed\": POSE}}"
                ));
            }
        })
    };
    let mut springs = Vec::with_capacity(s.springs.len());
    for (k, sp) in s.springs.iter().enumerate() {
        let what = format!("{at}springs[{k}]");
        let (a, b) = (end(&sp.a, &format!("{what}.a"))?, end(&sp.b, &format!("{what}.b"))?);
        let spring = Spring::new(stiffness(&sp.k_rot), stiffness(&sp.k_trans), stiffness(&sp.k_coupling))
            .map_err(|e| format!("{what}: {e}"))?;
        springs.push(SpringLink { spring, a, b });
    }
    let mut dampers = Vec::with_capacity(s.dampers.len());
    for (k, d) in s.dampers.iter().enumerate() {
        let what = format!("{at}dampers[{k}]");
        let body = body_index(&d.body, &format!("{what}.body"))?;
        let r = match (&d.r, d.c_rot, d.c_trans) {
            (Some(r), None, None) => Matrix6::from_fn(|i, j| r[i][j]),
            (None, rot, trans) if rot.is_some() || trans.is_some() => {
                let (rot, trans) = (rot.unwrap_or(0.0), trans.unwrap_or(0.0));
                Damper::isotropic(rot, trans).r
            }
            _ => {
                return Err(format!(
                    "{what}: give c_rot and c_trans, or r (a 6x6 tensor), not both nor neither"
                ));
            }
        };
        let damper = Damper::new(r).map_err(|e| format!("{what}: {e}"))?;
        dampers.push(DamperLink { damper, body });
    }
    let gravity = Vector3::from(s.gravity.unwrap_or([0.0; 3]));
    let supervisor = match &s.supervisor {
        None => Supervisor::still(Pose::identity()),
        Some(v) => {
            let start = match &v.pose {
                Some(p) => pose(p, &format!("{at}supervisor.pose"))?,
                None => Pose::identity(),
            };
            let t = v.twist.unwrap_or([0.0; 6]);
            Supervisor {
                start,
                twist: Twist::new(Vector3::new(t[0], t[1], t[2]), Vector3::new(t[3], t[4], t[5])),
            }
        }
    };
    Ok(Network { bodies, states, springs, dampers, supervisor, gravity })
}

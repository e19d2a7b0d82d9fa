//! `screwbatch info` of a whole tree: its coordinates, velocities, frames and joints.

use serde::Serialize;

use screwbatch::error::short;
use screwbatch::model::{InertiaNote, Motion, Tree};

#[derive(Serialize)]
struct Report<'a> {
    robot: &'a str,
    /// fixed, free or planar.
    base: &'a str,
    /// The root link.
    root: &'a str,
    nq: usize,
    nv: usize,
    /// One entry per coordinate of q, in order.
    q: Vec<Coordinate<'a>>,
    /// One entry per velocity of v (and of v̇, τ and a Jacobian's columns), in order.
    v: Vec<Coordinate<'a>>,
    /// Every link, in the order that `fk --frames all` writes them.
    frames: Vec<Frame<'a>>,
    /// The links that no joint hangs from.
    leaves: Vec<&'a str>,
    joints: Vec<Joint<'a>>,
    inertia_warnings: &'a [InertiaNote],
    warnings: &'a [String],
}

#[derive(Serialize)]
struct Coordinate<'a> {
    joint: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    component: Option<&'static str>,
}

#[derive(Serialize)]
struct Frame<'a> {
    name: &'a str,
    /// The link above it; null for the root.
    parent: Option<&'a str>,
    /// The file's joint into it (root_joint for the root on a free or planar base).
    joint: Option<&'a str>,
}

#[derive(Serialize)]
struct Joint<'a> {
    name: &'a str,
    /// revolute, prismatic, free or planar.
    #[serde(rename = "type")]
    kind: &'static str,
    /// The joint above it; null for the world.
    parent: Option<&'a str>,
    /// The link it moves.
    link: &'a str,
    /// Its unit axis in its own frame, for a revolute or prismatic joint.
    #[serde(skip_serializing_if = "Option::is_none")]
    axis: Option<[f64; 3]>,
    /// Where its coordinates start in q, and its velocities in v (its master's, for a mimic).
    q_index: usize,
    v_index: usize,
    limits: Option<screwbatch::model::Limits>,
    #[serde(skip_serializing_if = "Option::is_none")]
    unlimited: Option<&'a str>,
    /// θ = multiplier · q[joint] + offset.
    mimic: Option<Mimic<'a>>,
}

#[derive(Serialize)]
struct Mimic<'a> {
    joint: &'a str,
    multiplier: f64,
    offset: f64,
}

fn kind(m: &Motion) -> (&'static str, Option<[f64; 3]>) {
    match m {
        Motion::Revolute(a) => ("revolute", Some((*a).into())),
        Motion::Prismatic(a) => ("prismatic", Some((*a).into())),
        Motion::Free => ("free", None),
        Motion::Planar => ("planar", None),
    }
}

fn report(tree: &Tree) -> Report<'_> {
    let (q, v) = tree.coordinates();
    let joints = tree.joints();
    Report {
        robot: tree.name(),
        base: tree.base().name(),
        root: &tree.frames()[0].name,
        nq: tree.nq(),
        nv: tree.nv(),
        q: q.into_iter().map(|(joint, component)| Coordinate { joint, component }).collect(),
        v: v.into_iter().map(|(joint, component)| Coordinate { joint, component }).collect(),
        frames: tree
            .frames()
            .iter()
            .map(|f| Frame { name: &f.name, parent: f.parent.as_deref(), joint: f.joint.as_deref() })
            .collect(),
        leaves: tree.leaves(),
        joints: joints
            .iter()
            .map(|j| {
                let (kind, axis) = kind(&j.motion);
                Joint {
                    name: &j.name,
                    kind,
                    parent: j.parent.map(|p| joints[p].name.as_str()),
                    link: &j.link,
                    axis,
                    q_index: j.q_index,
                    v_index: j.v_index,
                    limits: j.limits,
                    unlimited: j.unlimited.as_deref(),
                    mimic: j.mimic.map(|f| Mimic {
                        joint: &joints[f.master].name,
                        multiplier: f.multiplier,
                        offset: f.offset,
                    }),
                }
            })
            .collect(),
        inertia_warnings: tree.inertia_notes(),
        warnings: tree.warnings(),
    }
}

/// The tree's report, as JSON or as text.
pub fn show(tree: &Tree, json: bool) {
    let r = report(tree);
    if json {
        say!("{}", serde_json::to_string_pretty(&r).expect("serialisable"));
        return;
    }
    say!(
        "robot {}: the whole tree on a {} base, root '{}': nq {}, nv {}, {} joints, {} frames",
        r.robot,
        r.base,
        r.root,
        r.nq,
        r.nv,
        r.joints.len(),
        r.frames.len()
    );
    say!("leaves: {}", r.leaves.join(", "));
    let tree_joints = tree.joints().iter().filter(|j| j.mimic.is_none() && j.motion.nq() > 1);
    for j in tree_joints {
        let (q, v) = j.motion.components();
        say!("{}: q[{}..] = {}, v[{}..] = {}", j.name, j.q_index, q.join(" "), j.v_index, v.join(" "));
    }
    say!("\n  q   v   {:<28} {:<10} {:<24} {:>9} {:>9}", "joint", "type", "parent", "lower", "upper");
    for j in &r.joints {
        let (lo, hi) = j.limits.map_or(("-".into(), "-".into()), |l| (short(l.lower), short(l.upper)));
        let parent = j.parent.unwrap_or("(world)");
        let note = match &j.mimic {
            Some(m) => format!("  follows {} × {} + {}", m.joint, short(m.multiplier), short(m.offset)),
            None => j.unlimited.map_or(String::new(), |w| format!("  unlimited: {w}")),
        };
        let (q, v) = match &j.mimic {
            Some(_) => ("-".to_string(), "-".to_string()),
            None => (j.q_index.to_string(), j.v_index.to_string()),
        };
        say!("  {q:<3} {v:<3} {:<28} {:<10} {:<24} {lo:>9} {hi:>9}{note}", j.name, j.kind, parent);
    }
    say!("\nframes (the order of fk --frames all), each with its parent link and joint:");
    for (i, f) in r.frames.iter().enumerate() {
        say!("  {i:<3} {:<32} {:<32} {}", f.name, f.parent.unwrap_or("-"), f.joint.unwrap_or("-"));
    }
    for n in r.inertia_warnings {
        say!("  {} {n}", if n.fatal { "unusable:" } else { "warning:" });
    }
}

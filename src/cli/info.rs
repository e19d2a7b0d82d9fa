//! `screwbatch info`: a robot's joints and screw axes, the built-ins, or the adapters.

use clap::Args;
use serde::Serialize;

use super::RobotArgs;
use screwbatch::error::short;
use screwbatch::gpu::GpuContext;
use screwbatch::model::{InertiaNote, Joint, builtin};
use screwbatch::{Chain, Result, Twist};

#[derive(Args)]
pub struct InfoArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// List the built-in robots.
    #[arg(long)]
    list: bool,
    /// List every GPU adapter: name, backend, type, f64 support and the limits that matter.
    #[arg(long)]
    adapters: bool,
}

#[derive(Serialize)]
struct Report<'a> {
    robot: &'a str,
    base: &'a str,
    tip: &'a str,
    /// The coordinates: the joints that move freely, with the masters that mimics follow.
    dof: usize,
    joints: &'a [Joint],
    /// The moving joints on the chain, each with the coordinate that drives it (θ = a q; a
    /// mimic's offset folded into the frames, so that q = 0 is θ = offset).
    chain_joints: Vec<ChainJoint<'a>>,
    /// The links off the chain that its coordinates move (a mimic gripper's other finger): the
    /// dynamics hold them, kinematics do not need them.
    branches: Vec<Branch<'a>>,
    /// Links whose inertia is non-physical (used as given by the dynamics) or unusable
    /// (`fatal`: the dynamics refuse it); kinematics ignore both.
    inertia_warnings: &'a [InertiaNote],
    /// What the loader tolerated in the file.
    warnings: &'a [String],
    /// Joint unit twists (ω, v) in the base frame at the zero configuration, one per joint on
    /// the chain.
    space_screws: Vec<[f64; 6]>,
    /// The same axes in the tool frame.
    body_screws: Vec<[f64; 6]>,
    /// The tip pose at the zero configuration, row-major 4x4.
    home: [[f64; 4]; 4],
}

#[derive(Serialize)]
struct ChainJoint<'a> {
    #[serde(flatten)]
    joint: &'a Joint,
    coordinate: usize,
    multiplier: f64,
}

#[derive(Serialize)]
struct Branch<'a> {
    /// The branch's last link, below its last moving joint.
    link: &'a str,
    /// The moving joints off the chain, from where the branch leaves it.
    joints: Vec<ChainJoint<'a>>,
    /// The mass on that last link (with what is rigidly attached to it), kg.
    mass: f64,
}

fn six(t: &Twist) -> [f64; 6] {
    t.to_vector().into()
}

pub fn run(args: InfoArgs) -> Result<()> {
    if args.list {
        for name in builtin::NAMES {
            say!("{name:8} {}", builtin::describe(name));
        }
        return Ok(());
    }
    if args.adapters {
        let adapters = GpuContext::adapters();
        if args.json {
            say!("{}", serde_json::to_string_pretty(&adapters).expect("serialisable"));
        } else if adapters.is_empty() {
            say!(
                "no adapters found: install a Vulkan driver (Debian: apt-get install mesa-vulkan-drivers for lavapipe)"
            );
        } else {
            for a in &adapters {
                say!("{}", a.line());
            }
        }
        return Ok(());
    }
    let chain = match args.robot.load_model(false)? {
        screwbatch::model::Loaded::Chain(chain) => chain,
        screwbatch::model::Loaded::Tree(tree) => {
            super::info_tree::show(&tree, args.json);
            return Ok(());
        }
    };
    let report = report(&chain);
    if args.json {
        say!("{}", serde_json::to_string_pretty(&report).expect("serialisable"));
    } else {
        print_text(&report);
    }
    Ok(())
}

fn report(chain: &Chain) -> Report<'_> {
    let h = chain.home().to_matrix();
    Report {
        robot: chain.name(),
        base: chain.base_link(),
        tip: chain.tip_link(),
        dof: chain.dof(),
        joints: chain.joints(),
        chain_joints: chain
            .chain_joints()
            .iter()
            .zip(chain.coupling())
            .map(|(joint, c)| ChainJoint { joint, coordinate: c.coordinate, multiplier: c.multiplier })
            .collect(),
        branches: chain
            .branches()
            .iter()
            .map(|b| Branch {
                link: b.tip_link(),
                joints: b
                    .chain_joints()
                    .iter()
                    .zip(b.coupling())
                    .filter(|(j, _)| chain.chain_joints().iter().all(|c| c.name != j.name))
                    .map(|(joint, c)| ChainJoint {
                        joint,
                        coordinate: c.coordinate,
                        multiplier: c.multiplier,
                    })
                    .collect(),
                mass: b.link_inertias().last().map_or(0.0, |i| i.mass),
            })
            .collect(),
        inertia_warnings: chain.inertia_notes(),
        warnings: chain.warnings(),
        space_screws: chain.space_screws().iter().map(six).collect(),
        body_screws: chain.body_screws().iter().map(six).collect(),
        home: std::array::from_fn(|r| std::array::from_fn(|c| h[(r, c)])),
    }
}

fn print_text(r: &Report) {
    say!("robot {}: {} joints, base '{}', tip '{}'", r.robot, r.dof, r.base, r.tip);
    say!("\n  #  {:<24} {:<10} {:>9} {:>9}", "joint", "type", "lower", "upper");
    for (i, j) in r.joints.iter().enumerate() {
        let (lo, hi) = j.limits.map_or(("-".into(), "-".into()), |l| (fixed(l.lower), fixed(l.upper)));
        let kind = format!("{:?}", j.kind).to_lowercase();
        let why = j.unlimited.as_ref().map_or(String::new(), |w| format!("  unlimited: {w}"));
        say!("  {:<2} {:<24} {:<10} {:>9} {:>9}{why}", i + 1, j.name, kind, lo, hi);
    }
    let mimics: Vec<&ChainJoint> = r.chain_joints.iter().filter(|c| c.joint.mimic.is_some()).collect();
    if !mimics.is_empty() {
        say!("\nmimic joints on the chain (θ = multiplier · q + offset):");
        for c in mimics {
            let m = c.joint.mimic.as_ref().expect("filtered");
            let limits = c
                .joint
                .limits
                .map_or("unlimited".into(), |l| format!("[{}, {}]", fixed(l.lower), fixed(l.upper)));
            say!(
                "  {:<24} follows {} (#{}) × {} + {}, limits {limits}",
                c.joint.name,
                m.joint,
                c.coordinate + 1,
                short(m.multiplier),
                short(m.offset)
            );
        }
    }
    if !r.branches.is_empty() {
        say!("\nlinks off the chain that its coordinates move (the dynamics hold them):");
        for b in &r.branches {
            let joints: Vec<String> = b
                .joints
                .iter()
                .map(|c| match &c.joint.mimic {
                    Some(m) => format!(
                        "{} follows {} (#{}) × {}",
                        c.joint.name,
                        m.joint,
                        c.coordinate + 1,
                        short(m.multiplier)
                    ),
                    None => format!("{} is #{}", c.joint.name, c.coordinate + 1),
                })
                .collect();
            say!("  {:<24} {} kg, through {}", b.link, fixed(b.mass), joints.join(", then "));
        }
    }
    if !r.inertia_warnings.is_empty() {
        say!("\ninertias (kinematics ignore them; the dynamics use the non-physical ones as given):");
        for n in r.inertia_warnings {
            say!("  {} {n}", if n.fatal { "unusable:" } else { "warning:" });
        }
    }
    let axes = |title: &str, screws: &[[f64; 6]]| {
        say!("\n{title}, (ω, v):");
        for (i, s) in screws.iter().enumerate() {
            let cells: Vec<String> = s.iter().map(|x| format!("{:>8.4}", tidy(*x))).collect();
            say!("  {:<2} {}", i + 1, cells.join(" "));
        }
    };
    axes("screw axes in the base frame at zero (S_i)", &r.space_screws);
    axes("screw axes in the tool frame (B_i)", &r.body_screws);
    say!("\nhome pose of the tip (M):");
    for row in &r.home {
        let cells: Vec<String> = row.iter().map(|x| format!("{:>8.4}", tidy(*x))).collect();
        say!("  {}", cells.join(" "));
    }
}

/// Rounding residue (1e-17) prints as 0, not -0.0000.
fn tidy(x: f64) -> f64 {
    if x.abs() < 1e-12 { 0.0 } else { x }
}

/// `x` to four decimals, as the tables print limits and masses, or short where that would be
/// long (a hostile file's 1e300 is not printed in 301 digits).
fn fixed(x: f64) -> String {
    if x.abs() < 1e7 { format!("{x:.4}") } else { short(x) }
}

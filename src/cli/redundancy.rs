//! `screwbatch redundancy`: the self-motion of a redundant arm at one target pose.

use std::path::{Path, PathBuf};

use clap::Args;
use nalgebra::{Quaternion, Rotation3, UnitQuaternion, Vector3};

use super::{Backend, GpuArgs, InertiaArgs, RobotArgs, parse_numbers};
use screwbatch::batch::Robot;
use screwbatch::io::plots::{self, LinePlot, Series};
use screwbatch::io::{npy, write_whole};
use screwbatch::lie::Pose;
use screwbatch::studies::redundancy::{self, Options, Study, sample_columns};
use screwbatch::{Chain, Error, Result};

#[derive(Args)]
pub struct RedundancyArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// The target as the tip pose of a configuration: "q1 ... qn".
    #[arg(long, conflicts_with = "target", required_unless_present = "target", allow_hyphen_values = true)]
    target_q: Option<String>,
    /// The target pose: "x y z qw qx qy qz" (metres; a unit quaternion).
    #[arg(long, allow_hyphen_values = true)]
    target: Option<String>,
    /// IK seeds at the target, uniform within the joint limits: 1 to 4294967296 (2^32).
    #[arg(long, allow_negative_numbers = true, default_value_t = 100_000, value_parser = super::values::whole_usize(1, 1 << 32))]
    seeds: usize,
    /// The seeds' seed: any whole number from 0 to 2^64 − 1.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0, value_parser = super::values::any_whole)]
    seed: u64,
    /// Output folder (default redundancy-<robot>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Where the seeds are solved: gpu or cpu (the fast f32 path), the converged ones then
    /// polished in f64, or cpu-ref (the f64 reference). Default: gpu where an adapter opens,
    /// else cpu.
    #[arg(long, value_parser = super::values::named::<Backend>())]
    backend: Option<Backend>,
    #[command(flatten)]
    gpu: GpuArgs,
    #[command(flatten)]
    inertia: InertiaArgs,
}

fn target_pose(chain: &Chain, args: &RedundancyArgs) -> Result<Pose> {
    if let Some(s) = &args.target_q {
        let q = parse_numbers("--target-q", s, chain.dof())?;
        chain.check_configuration(&q, "--target-q", 0, true)?;
        return Ok(screwbatch::kinematics::fk_space(chain, &q));
    }
    let v = parse_numbers("--target", args.target.as_deref().unwrap_or(""), 7)?;
    let quat = Quaternion::new(v[3], v[4], v[5], v[6]);
    if (quat.norm() - 1.0).abs() > 1e-3 {
        return Err(Error::Usage(format!("--target: the quaternion has norm {:.4}, not 1", quat.norm())));
    }
    let r = UnitQuaternion::from_quaternion(quat).to_rotation_matrix().into_inner();
    Ok(Pose::new(r, Vector3::new(v[0], v[1], v[2])))
}

pub fn run(args: RedundancyArgs) -> Result<()> {
    let chain = args.robot.load()?;
    // The study weighs joint velocities by the mass matrix: it uses the inertias.
    args.inertia.check(&chain)?;
    let options = Options { seed: args.seed, ..Options::new(args.seeds) };
    options.check(&chain)?;
    let target = target_pose(&chain, &args)?;
    let out =
        args.out.clone().unwrap_or_else(|| PathBuf::from(format!("redundancy-{}", args.robot.robot_stem())));
    let folder = screwbatch::io::folder::StudyFolder::create(&out)?;
    let backend = super::open_or_fall_back(args.backend, &args.gpu, npy::Dtype::F32)?;
    let study = redundancy::run(&Robot::new(&chain, &backend)?, &target, &options)?;
    let backend = backend.name();
    write_outputs(folder.path(), &chain, &args, &options, &study, backend)?;
    folder.commit()?;
    Ok(())
}

fn range(xs: impl Iterator<Item = f64>) -> [f64; 2] {
    xs.filter(|x| x.is_finite()).fold([f64::INFINITY, f64::NEG_INFINITY], |[a, b], x| [a.min(x), b.max(x)])
}

fn write_outputs(
    out: &Path,
    chain: &Chain,
    args: &RedundancyArgs,
    options: &Options,
    study: &Study,
    backend: &str,
) -> Result<()> {
    let s = &study.samples;
    let rows: Vec<f64> = s.iter().flat_map(|x| x.row()).collect();
    let cols = chain.dof() + sample_columns().len();
    npy::write(&out.join("samples.npy"), &[s.len(), cols], &rows)?;
    let by_manip = |best: bool| {
        s.iter()
            .max_by(|a, b| {
                let o = a.measures.manipulability.total_cmp(&b.measures.manipulability);
                if best { o } else { o.reverse() }
            })
            .map(|x| serde_json::json!({"manipulability": x.measures.manipulability, "arm_angle": x.arm_angle, "q": x.q}))
    };
    let r = study.target.r;
    let quat = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    let summary = serde_json::json!({
        "robot": chain.name(),
        "tip": chain.tip_link(),
        "target": {"position": [study.target.p.x, study.target.p.y, study.target.p.z],
                   "quaternion_wxyz": [quat.w, quat.i, quat.j, quat.k]},
        "seeds": args.seeds,
        "seed": options.seed,
        "backend": backend,
        "converged": study.converged,
        "branches": study.branches,
        "branch_radius_rad": options.branch_radius,
        "samples": s.len(),
        "arm_angle_range_rad": range(s.iter().filter_map(|x| x.arm_angle)),
        "manipulability_best": by_manip(true),
        "manipulability_worst": by_manip(false),
        "sigma_min_range": range(s.iter().map(|x| x.measures.sigma_min)),
        "joint_limit_margin_range_rad": range(s.iter().map(|x| x.limit_margin)),
        "task_twist": options.task,
        "kinetic_energy_range_euclidean": range(s.iter().map(|x| x.euclidean_energy)),
        "kinetic_energy_range_weighted": range(s.iter().map(|x| x.weighted_energy)),
        "samples_columns": chain.joints().iter().map(|j| j.name.clone()).chain(sample_columns().into_iter().map(String::from)).collect::<Vec<_>>(),
    });
    let text = serde_json::to_string_pretty(&summary).expect("serialisable");
    write_whole(&out.join("summary.json"), |w| w.write_all(text.as_bytes()))?;

    let psi: Vec<Option<f64>> = s.iter().map(|x| x.arm_angle).collect();
    let against = |f: &dyn Fn(&redundancy::Sample) -> f64| -> Vec<(f64, f64)> {
        s.iter().zip(&psi).filter_map(|(x, a)| a.map(|a| (a, f(x)))).collect()
    };
    let joints: Vec<Series> = chain
        .joints()
        .iter()
        .enumerate()
        .map(|(k, j)| Series::scatter(j.name.clone(), against(&|x| x.q[k]), k))
        .collect();
    let title = format!("{}: the self-motion at the target, {} branch(es)", chain.name(), study.branches);
    let plot = |file: &str, title: &str, y: &str, series: &[Series], log_y: bool| {
        plots::lines(
            &out.join(file),
            &LinePlot { title, x_label: "arm angle (rad)", y_label: y, log_x: false, log_y, series },
        )
    };
    plot("joints_vs_arm_angle.png", &title, "joint value (rad)", &joints, false)?;
    plot(
        "dexterity_vs_arm_angle.png",
        &title,
        "manipulability, σ_min",
        &[
            Series::scatter("manipulability sqrt(det J Jᵀ)", against(&|x| x.measures.manipulability), 0),
            Series::scatter("σ_min(J)", against(&|x| x.measures.sigma_min), 1),
            Series::scatter("limit margin / 10 (rad)", against(&|x| x.limit_margin / 10.0), 2),
        ],
        false,
    )?;
    plot(
        "resolution_vs_arm_angle.png",
        &format!("kinetic energy of q̇ for the task twist {:?}", options.task),
        "½ q̇ᵀ M q̇ (J)",
        &[
            Series::scatter("Euclidean, J⁺ T", against(&|x| x.euclidean_energy), 0),
            Series::scatter("inertia-weighted, J# T (2.24)", against(&|x| x.weighted_energy), 1),
        ],
        false,
    )?;
    say!(
        "{}: {} of {} seeds reached the target; {} branch(es), {} samples along the self-motion\nwrote {}",
        chain.name(),
        study.converged,
        args.seeds,
        study.branches,
        s.len(),
        out.display()
    );
    Ok(())
}

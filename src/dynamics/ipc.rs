//! The intrinsically passive controller of section 3.3.4, coupled to a robot's dynamics: a
//! virtual object of mass `m_b` with a damper on it, a spatial spring from the object to each
//! fingertip (or to an arm's tool frame), and a spring `k_v` from the object to the
//! supervisor's frame `x_v`. The springs' wrenches on the fingertips drive the joints,
//! `τ = −J_rᵀ w_r` (eq. 3.24, `w_r` the wrench the fingertip puts into its spring), so the robot
//! and its controller form one passive network: with the supervisor still, their total energy
//! never rises.
//!
//! The robot is a tree on a fixed base (a hand's fingers are chains from its palm; an arm is a
//! tree of one branch), in zero gravity: its weight is taken as compensated, `τ_g = g(q)` added
//! outside the controller, which is what passivity is stated for. Joint friction is an optional
//! damper on every joint, `τ = −b q̇`.
//!
//! The step is the splitting of [`super::network`]: half a kick (the springs' wrenches on the
//! fingertips and the object at the poses held, the dampers by the implicit midpoint), the drift
//! (the robot free by RK4 on ABA, the object by the free bodies' midpoint step), the supervisor's
//! move, and the second half kick. One f64 item at a time, items on every core.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3};
use rayon::prelude::*;

use super::network::Supervisor;
use super::rigid::{BodyState, Integrator, Principal, from_principal, step, to_principal};
use super::tree::{aba, crba};
use crate::error::{Error, Result};
use crate::kinematics::Frame;
use crate::kinematics::tree::{frame_jacobian, frame_pose};
use crate::lie::{Damper, Pose, SpatialInertia, Spring, Twist, Wrench};
use crate::model::Tree;

/// The controller's parameters, one set per item.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IpcGains {
    /// Each fingertip spring's translational and rotational stiffness (N/m, N·m/rad).
    pub k_tip: f64,
    pub k_tip_rot: f64,
    /// The supervisor's spring, translational and rotational.
    pub k_v: f64,
    pub k_v_rot: f64,
    /// The object's damper (N·s/m; its rotational part is `damping · ROTATIONAL` N·m·s/rad).
    pub damping: f64,
    /// The object's mass (kg; its rotational inertia is `mass · ROTATIONAL` kg m², a sphere's
    /// of radius 0.16 m).
    pub mass: f64,
    /// Friction on every joint, `τ = −b q̇` (N·m·s/rad), 0 for none.
    pub joint_damping: f64,
}

/// The joint speed (rad/s, or m/s at a prismatic joint) below which a run counts as settled,
/// [`IpcRun::settled`]'s threshold on the command line and in Python.
pub const SETTLED: f64 = 1e-2;

/// The object's rotational inertia and damping per unit of its mass and damping (m²).
pub const ROTATIONAL: f64 = 0.01;

impl IpcGains {
    fn check(&self) -> Result<()> {
        let named = [
            ("k_tip", self.k_tip),
            ("k_tip_rot", self.k_tip_rot),
            ("k_v", self.k_v),
            ("k_v_rot", self.k_v_rot),
            ("damping", self.damping),
            ("joint_damping", self.joint_damping),
        ];
        for (name, x) in named {
            if !(x >= 0.0 && x.is_finite()) {
                return Err(Error::parameter(name, x, "a finite value ≥ 0"));
            }
        }
        if !(self.mass > 0.0 && self.mass.is_finite()) {
            return Err(Error::parameter(
                "mass",
                self.mass,
                "the virtual object needs a finite mass above 0",
            ));
        }
        Ok(())
    }
}

/// One item: the robot's initial configuration (at rest), the gains, and the supervisor's frame
/// `x_v(t)` in the world; `None` holds it still at the object's initial pose (the grasp kept
/// where it starts).
#[derive(Clone, Debug)]
pub struct IpcItem {
    pub q0: Vec<f64>,
    pub gains: IpcGains,
    pub supervisor: Option<Supervisor>,
}

/// The controller's structure, shared by a batch: the robot, its fingertip frames, and how far
/// the springs' rest points are drawn towards the object (`squeeze`, 0 to 1: 0 leaves every
/// spring at rest at the start, 0.3 rests each fingertip 30% of the way to the object's centre,
/// so that the fingers close on it).
#[derive(Clone, Debug)]
pub struct Ipc<'a> {
    pub tree: &'a Tree,
    pub tips: Vec<usize>,
    pub squeeze: f64,
}

/// One item's run, recorded at the start, every `record_every` steps and at the end.
#[derive(Clone, Debug, Default)]
pub struct IpcRun {
    pub time: Vec<f64>,
    /// The robot's kinetic energy `½ q̇ᵀ M q̇`.
    pub robot_energy: Vec<f64>,
    /// The controller's: the object's kinetic energy and every spring's.
    pub controller_energy: Vec<f64>,
    /// Dissipated by the object's damper and the joints' friction since the start.
    pub dissipated: Vec<f64>,
    /// Put in by the supervisor since the start.
    pub supervisor_work: Vec<f64>,
    /// Each fingertip's position at each record.
    pub tip_path: Vec<Vec<Vector3<f64>>>,
    /// The final configuration and velocity.
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    /// The fingertips' final poses, and their rest poses there (where the springs pull them).
    pub tips: Vec<Pose>,
    pub tip_targets: Vec<Pose>,
    /// The largest rise of the total energy between consecutive records, beyond the
    /// supervisor's work in between (≤ 0 up to the integrator's error, for a passive run).
    pub largest_rise: f64,
}

impl IpcRun {
    /// `H(t) − H(0) + dissipated(t) − work(t)` at record `k`: the integrator's error.
    pub fn residual(&self, k: usize) -> f64 {
        let h = |k: usize| self.robot_energy[k] + self.controller_energy[k];
        h(k) - h(0) + self.dissipated[k] - self.supervisor_work[k]
    }

    /// Whether the run kept passivity: the total energy never rose between records by more than
    /// the integrator's own error, twice the balance's largest residual (and 1e-12 of the energy,
    /// for rounding).
    pub fn passive(&self) -> bool {
        let worst = (0..self.time.len()).map(|k| self.residual(k).abs()).fold(0.0, f64::max);
        let scale = (0..self.time.len())
            .map(|k| self.robot_energy[k] + self.controller_energy[k])
            .fold(0.0, f64::max);
        self.largest_rise <= 2.0 * worst + 1e-12 * scale
    }

    /// Whether the robot and the object are at rest to `speed` (m/s at the fingertips' scale;
    /// rad/s at the joints), at the end.
    pub fn settled(&self, speed: f64) -> bool {
        self.v.iter().all(|x| x.abs() <= speed)
    }
}

/// The state of one item as it runs.
struct State {
    q: Vec<f64>,
    v: DVector<f64>,
    object: BodyState,
}

struct Item<'a> {
    ipc: &'a Ipc<'a>,
    gains: IpcGains,
    supervisor: Supervisor,
    /// The object's initial pose, and the fingertips' rest frames on it, `H_rest^object`.
    start: Pose,
    offsets: Vec<Pose>,
    springs: (Spring, Spring),
    object: SpatialInertia,
    principal: Principal,
    object_inverse: Matrix6<f64>,
    zero: Vector3<f64>,
}

impl<'a> Item<'a> {
    fn tips(&self, q: &[f64]) -> (Vec<Pose>, Vec<Pose>) {
        self.ipc.tip_poses(q)
    }

    /// The springs' energy at time `t`.
    fn spring_energy(&self, s: &State, t: f64) -> f64 {
        let (_, tips) = self.tips(&s.q);
        let (tip_spring, v_spring) = &self.springs;
        let fingers: f64 = tips
            .iter()
            .zip(&self.offsets)
            .map(|(h, off)| tip_spring.energy(&((s.object.pose * *off).inverse() * *h)))
            .sum();
        fingers + v_spring.energy(&(self.supervisor.at(t).inverse() * s.object.pose))
    }

    fn energies(&self, s: &State, t: f64) -> (f64, f64) {
        let robot = 0.5 * s.v.dot(&(crba(self.ipc.tree, &s.q) * &s.v));
        (robot, self.object.co_energy(&s.object.twist) + self.spring_energy(s, t))
    }

    /// Half a kick of `h`: the springs' impulse, then the dampers; in the reverse order for the
    /// step's second half kick (`second`), so that the step is symmetric. Returns the energy the
    /// dampers took.
    fn kick(&self, s: &mut State, t: f64, h: f64, second: bool) -> Result<f64> {
        if second {
            let dissipated = self.damp(s, h)?;
            self.impulse(s, t, h)?;
            Ok(dissipated)
        } else {
            self.impulse(s, t, h)?;
            self.damp(s, h)
        }
    }

    /// The springs' impulse over `h`, the poses held.
    fn impulse(&self, s: &mut State, t: f64, h: f64) -> Result<()> {
        let tree = self.ipc.tree;
        let (placements, tips) = self.tips(&s.q);
        let (tip_spring, v_spring) = &self.springs;
        let mut tau = DVector::zeros(tree.nv());
        let mut on_object = Wrench::zero();
        for ((&f, tip), off) in self.ipc.tips.iter().zip(&tips).zip(&self.offsets) {
            let rest = s.object.pose * *off;
            let relative = rest.inverse() * *tip;
            // On the fingertip, in its frame (3.15); the robot feels it through its body
            // Jacobian, τ = J_bᵀ W = −J_rᵀ w_r.
            let w = tip_spring.wrench(&relative);
            tau += frame_jacobian(tree, &placements, f, Frame::Body).transpose() * w.to_vector();
            on_object = on_object + off.act_wrench(&-relative.act_wrench(&w));
        }
        on_object = on_object + v_spring.wrench(&(self.supervisor.at(t).inverse() * s.object.pose));
        let zero_v = vec![0.0; tree.nv()];
        let accel = aba(tree, &s.q, &zero_v, tau.as_slice(), &self.zero, &[]).ok_or_else(singular)?;
        s.v += accel * h;
        s.object.twist =
            s.object.twist + Twist::from_vector(&(self.object_inverse * on_object.to_vector() * h));
        Ok(())
    }

    /// The dampers over `h`, by the implicit midpoint: exactly `h T̄ᵀ R T̄` taken, returned.
    fn damp(&self, s: &mut State, h: f64) -> Result<f64> {
        let tree = self.ipc.tree;
        let mut dissipated = 0.0;
        if self.gains.damping > 0.0 {
            let c = self.gains.damping;
            let (twist, taken) =
                Damper::isotropic(c * ROTATIONAL, c).midpoint(&self.object, &s.object.twist, h);
            s.object.twist = twist;
            dissipated += taken;
        }
        if self.gains.joint_damping > 0.0 {
            let b = self.gains.joint_damping;
            let m = crba(tree, &s.q);
            let v0 = s.v.clone();
            let lhs = &m + DMatrix::identity(tree.nv(), tree.nv()) * (0.5 * h * b);
            let rhs = (&m - DMatrix::identity(tree.nv(), tree.nv()) * (0.5 * h * b)) * &v0;
            let v1 = lhs.cholesky().ok_or_else(singular)?.solve(&rhs);
            let mean = (&v0 + &v1) * 0.5;
            dissipated += h * b * mean.dot(&mean);
            s.v = v1;
        }
        Ok(dissipated)
    }

    /// The robot free (no torque, no gravity) for `dt` by RK4 on ABA.
    fn drift_robot(&self, s: &mut State, dt: f64) -> Result<()> {
        let tree = self.ipc.tree;
        let zero_tau = vec![0.0; tree.nv()];
        let a = |q: &[f64], v: &DVector<f64>| {
            aba(tree, q, v.as_slice(), &zero_tau, &self.zero, &[]).ok_or_else(singular)
        };
        let (q0, v0) = (s.q.clone(), s.v.clone());
        let a1 = a(&q0, &v0)?;
        let (q2, v2) = (tree.integrate(&q0, v0.as_slice(), dt / 2.0), &v0 + &a1 * (dt / 2.0));
        let a2 = a(&q2, &v2)?;
        let (q3, v3) = (tree.integrate(&q0, v2.as_slice(), dt / 2.0), &v0 + &a2 * (dt / 2.0));
        let a3 = a(&q3, &v3)?;
        let (q4, v4) = (tree.integrate(&q0, v3.as_slice(), dt), &v0 + &a3 * dt);
        let a4 = a(&q4, &v4)?;
        let mean_v = (&v0 + &v2 * 2.0 + &v3 * 2.0 + &v4) / 6.0;
        s.q = tree.integrate(&q0, mean_v.as_slice(), dt);
        s.v = &v0 + (&a1 + &a2 * 2.0 + &a3 * 2.0 + &a4) * (dt / 6.0);
        Ok(())
    }

    fn run(&self, q0: &[f64], steps: &super::network::NetworkSteps) -> Result<IpcRun> {
        let tree = self.ipc.tree;
        let start = self.start;
        let mut s = State {
            q: q0.to_vec(),
            v: DVector::zeros(tree.nv()),
            object: BodyState { pose: start, twist: Twist::zero() },
        };
        let mut out = IpcRun::default();
        let (mut dissipated, mut work) = (0.0, 0.0);
        let record = |s: &State, t: f64, dissipated: f64, work: f64, out: &mut IpcRun| {
            let (robot, controller) = self.energies(s, t);
            out.time.push(t);
            out.robot_energy.push(robot);
            out.controller_energy.push(controller);
            out.dissipated.push(dissipated);
            out.supervisor_work.push(work);
            out.tip_path.push(self.tips(&s.q).1.iter().map(|t| t.p).collect());
        };
        record(&s, 0.0, 0.0, 0.0, &mut out);
        let moving = self.supervisor.twist != Twist::zero();
        let dt = steps.dt;
        for k in 0..steps.steps {
            let t = k as f64 * dt;
            // The supervisor's half moves about the kicks and the drift, the robot held: its
            // work is the springs' change.
            let mid = t + dt / 2.0;
            if moving {
                work += self.spring_energy(&s, mid) - self.spring_energy(&s, t);
            }
            dissipated += self.kick(&mut s, mid, dt / 2.0, false)?;
            self.drift_robot(&mut s, dt)?;
            let c = to_principal(&self.principal, &s.object);
            s.object = from_principal(
                &self.principal,
                &step(Integrator::Midpoint, &self.principal, &c, &Wrench::zero(), &self.zero, dt),
            );
            dissipated += self.kick(&mut s, mid, dt / 2.0, true)?;
            if moving {
                work += self.spring_energy(&s, t + dt) - self.spring_energy(&s, mid);
            }
            if (steps.record_every > 0 && (k + 1) % steps.record_every == 0) || k + 1 == steps.steps {
                record(&s, t + dt, dissipated, work, &mut out);
            }
        }
        if !s.v.iter().chain(&s.q).all(|x| x.is_finite()) {
            return Err(Error::parameter(
                "dt",
                dt,
                "the run left f64's range: the springs are too stiff for the step (take a smaller one)",
            ));
        }
        let (_, tips) = self.tips(&s.q);
        out.tip_targets = self.offsets.iter().map(|off| s.object.pose * *off).collect();
        out.tips = tips;
        out.largest_rise = (1..out.time.len())
            .map(|k| {
                let h = |k: usize| out.robot_energy[k] + out.controller_energy[k];
                h(k) - h(k - 1) - (out.supervisor_work[k] - out.supervisor_work[k - 1])
            })
            .fold(f64::NEG_INFINITY, f64::max);
        out.q = s.q;
        out.v = s.v.iter().copied().collect();
        Ok(out)
    }
}

fn singular() -> Error {
    Error::parameter("q0", "the robot", "its mass matrix is singular there (a joint that moves no mass)")
}

/// The object's initial pose: at the fingertips' centroid, turned as the first fingertip.
pub fn object_pose(tips: &[Pose]) -> Pose {
    let centre = tips.iter().map(|t| t.p).sum::<Vector3<f64>>() / tips.len() as f64;
    Pose::new(tips[0].r, centre)
}

impl Ipc<'_> {
    /// Runs every item of `items` for `steps`, on every core. Refuses a tree on a floating base,
    /// no fingertips, a `q0` of the wrong length or outside the model's checks, and gains that
    /// are not finite and ≥ 0 (a mass above 0), naming the item.
    pub fn simulate(&self, items: &[IpcItem], steps: &super::network::NetworkSteps) -> Result<Vec<IpcRun>> {
        if self.tree.base() != crate::model::Base::Fixed {
            return Err(Error::Usage(format!(
                "the passive controller drives a robot on a fixed base; '{}' is on a {} base",
                self.tree.name(),
                self.tree.base().name()
            )));
        }
        if self.tips.is_empty() {
            return Err(Error::Usage("the passive controller needs at least one fingertip".into()));
        }
        if !(0.0..1.0).contains(&self.squeeze) {
            return Err(Error::parameter("squeeze", self.squeeze, "from 0 to below 1"));
        }
        if !(steps.dt > 0.0 && steps.dt.is_finite()) || steps.steps == 0 {
            return Err(Error::parameter("dt", steps.dt, "a finite step above 0, and at least one step"));
        }
        let runs: Vec<Result<IpcRun>> = items
            .par_iter()
            .map(|item| {
                item.gains.check()?;
                if item.q0.len() != self.tree.nq() {
                    return Err(Error::parameter(
                        "q0",
                        format!("{} values", item.q0.len()),
                        format!("the robot has {} coordinates", self.tree.nq()),
                    ));
                }
                self.tree.check_rows(&item.q0, "q0", false)?;
                self.item(item)?.run(&item.q0, steps)
            })
            .collect();
        runs.into_iter()
            .enumerate()
            .map(|(i, r)| {
                r.map_err(|e| Error::Shape { input: "items".into(), message: format!("item {i}: {e}") })
            })
            .collect()
    }

    /// Where the object starts for the configuration `q0`: at the fingertips' centroid, turned
    /// as the first fingertip ([`object_pose`]).
    pub fn object_start(&self, q0: &[f64]) -> Pose {
        object_pose(&self.tip_poses(q0).1)
    }

    /// The joint placements at `q`, and the fingertips' poses.
    fn tip_poses(&self, q: &[f64]) -> (Vec<Pose>, Vec<Pose>) {
        let placements = self.tree.placements(q);
        let poses = self.tips.iter().map(|&f| frame_pose(self.tree, &placements, f)).collect();
        (placements, poses)
    }

    fn item(&self, item: &IpcItem) -> Result<Item<'_>> {
        let g = &item.gains;
        let (_, tips0) = self.tip_poses(&item.q0);
        let start = object_pose(&tips0);
        let offsets = tips0
            .iter()
            .map(|t| {
                let off = start.inverse() * *t;
                Pose::new(off.r, off.p * (1.0 - self.squeeze))
            })
            .collect();
        let object =
            SpatialInertia::new(g.mass, Vector3::zeros(), Matrix3::identity() * (g.mass * ROTATIONAL))
                .map_err(|e| Error::parameter("mass", g.mass, e.to_string()))?;
        let principal = Principal::of(&object)?;
        let object_inverse = object.matrix().try_inverse().expect("a positive mass and inertia");
        Ok(Item {
            ipc: self,
            gains: *g,
            supervisor: item.supervisor.unwrap_or(Supervisor::still(start)),
            start,
            offsets,
            springs: (Spring::isotropic(g.k_tip_rot, g.k_tip), Spring::isotropic(g.k_v_rot, g.k_v)),
            object,
            principal,
            object_inverse,
            zero: Vector3::zeros(),
        })
    }
}

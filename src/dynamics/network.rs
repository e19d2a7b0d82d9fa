//! Chapter 3's interaction networks, simulated: rigid bodies (masses, eqs. 3.20–3.21) joined by
//! spatial springs (3.15) to each other, to fixed frames and to a moving supervisor frame, with
//! dampers (3.22) on the bodies and gravity. Each run reports its energy balance over time: the
//! total energy `H`, what the dampers dissipated and what the supervisor's port put in, so that
//! `H(t) − H(0) + dissipated(t) − work(t)` is the integrator's error alone.
//!
//! The step is a symmetric splitting of the port-Hamiltonian system into flows that each keep
//! their own energy account:
//!
//! 1. the **supervisor** moves its frame along its twist for `½Δt` with the bodies held: the
//!    springs' change of energy is the work done through its port, recorded;
//! 2. a half **kick**: the springs' wrenches at the current poses change each body's momentum,
//!    `P ← P + ½Δt W` (eq. 3.21 with the poses held), and the dampers act by the implicit
//!    midpoint, `(I + ¼Δt R) T₁ = (I − ¼Δt R) T₀`, which removes exactly `½Δt T̄ᵀ R T̄ ≥ 0` of
//!    kinetic energy (`T̄` the mean of `T₀` and `T₁`), the dissipation recorded;
//! 3. the **drift**: each body flies free under gravity for `Δt` by the energy-momentum midpoint
//!    of `bodies` ([`super::rigid::Integrator::Midpoint`]), which keeps its kinetic plus
//!    gravitational energy;
//! 4. the second half kick, its dampers first, and the supervisor's second half move.
//!
//! The composition is symmetric, so second order, with or without dampers and a moving
//! supervisor.
//!
//! Without dampers and with the supervisor still, `H` is conserved to the splitting's second
//! order (`tests/network.rs` measures the slope of its error against `Δt`), and never drifts.

use nalgebra::{Matrix6, Vector3};
use rayon::prelude::*;

use super::rigid::{BodyState, Integrator, Principal, from_principal, step, to_principal};
use crate::error::{Error, Result};
use crate::lie::{Damper, Pose, SpatialInertia, Spring, Twist, Wrench};

/// One end of a spring.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum End {
    /// A frame on body `i`, at `offset` in the body's frame (`H_end^body`).
    Body { body: usize, offset: Pose },
    /// A frame fixed in the inertial frame, at this pose.
    Fixed(Pose),
    /// The supervisor's frame `x_v(t)` ([`Supervisor`]).
    Supervisor,
}

/// A spatial spring between the frames of two ends, at rest where they coincide: `a`'s frame
/// is body i of section 3.3.1, `b`'s body j.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpringLink {
    pub spring: Spring,
    pub a: End,
    pub b: End,
}

/// A damper on a body, against the inertial frame: `W = −R T` with `T` the body's twist in its
/// own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DamperLink {
    pub damper: Damper,
    pub body: usize,
}

/// The supervisor's frame: `x_v(t) = x_v(0) exp(t T_v)`, moving at the constant body twist
/// `twist`. Still, it does no work.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Supervisor {
    pub start: Pose,
    pub twist: Twist,
}

impl Supervisor {
    /// Still at `pose`.
    pub fn still(pose: Pose) -> Self {
        Self { start: pose, twist: Twist::zero() }
    }

    /// Its frame at time `t`.
    pub fn at(&self, t: f64) -> Pose {
        self.start * Pose::exp(&(self.twist * t))
    }
}

/// One network: its bodies (inertia in the body's frame and initial state), springs, dampers,
/// supervisor and gravity (m/s², in the inertial frame).
#[derive(Clone, Debug)]
pub struct Network {
    pub bodies: Vec<SpatialInertia>,
    pub states: Vec<BodyState>,
    pub springs: Vec<SpringLink>,
    pub dampers: Vec<DamperLink>,
    pub supervisor: Supervisor,
    pub gravity: Vector3<f64>,
}

/// How long, and what to record: `steps` of `dt`; the balance at the start, every
/// `record_every` steps (never, for 0), and at the end.
#[derive(Clone, Copy, Debug)]
pub struct NetworkSteps {
    pub dt: f64,
    pub steps: usize,
    pub record_every: usize,
}

/// A network's energy account at one time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Balance {
    pub time: f64,
    /// Kinetic energy, `Σ ½ Tᵀ I T`.
    pub kinetic: f64,
    /// The springs' energy plus gravity's, `Σ V + Σ −m gᵀ c`.
    pub potential: f64,
    /// Dissipated by the dampers since the start (≥ 0, never decreasing).
    pub dissipated: f64,
    /// Put in through the supervisor's port since the start.
    pub work: f64,
}

impl Balance {
    /// The total energy `H = kinetic + potential`.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential
    }
}

/// A run: the bodies' final states and the balance at every record.
#[derive(Clone, Debug)]
pub struct NetworkRun {
    pub states: Vec<BodyState>,
    pub balances: Vec<Balance>,
}

impl NetworkRun {
    /// The balance's residual at record `k`: `H(t) − H(0) + dissipated(t) − work(t)`, zero but
    /// for the integrator's error.
    pub fn residual(&self, k: usize) -> f64 {
        let (b, b0) = (&self.balances[k], &self.balances[0]);
        b.total() - b0.total() + b.dissipated - b.work
    }
}

impl Network {
    /// Refuses what cannot be simulated, by name: a body without positive mass or with a
    /// non-physical inertia, a state, gravity or step that is not finite, an end or damper on a
    /// body that is not there.
    pub fn check(&self, steps: &NetworkSteps) -> Result<()> {
        let bad = |what: String, why: &str| Err(Error::parameter("network", what, why.to_string()));
        if self.states.len() != self.bodies.len() {
            return bad(format!("{} states", self.states.len()), "one initial state per body");
        }
        if !(steps.dt > 0.0 && steps.dt.is_finite()) {
            return Err(Error::parameter("dt", steps.dt, "the time step must be positive and finite"));
        }
        if steps.steps == 0 || steps.steps > 1 << 24 {
            return Err(Error::parameter("steps", steps.steps, "give 1 to 16,777,216 steps"));
        }
        for (i, body) in self.bodies.iter().enumerate() {
            if let Err(e) = body.check() {
                return bad(format!("body {i}"), &e.to_string());
            }
            if !(body.mass > 0.0) {
                return bad(format!("body {i}"), "a free body needs a positive mass");
            }
        }
        for (i, s) in self.states.iter().enumerate() {
            let finite = s.pose.r.iter().chain(s.pose.p.iter()).all(|x| x.is_finite()) && s.twist.is_finite();
            if !finite {
                return bad(format!("body {i}'s state"), "not finite");
            }
        }
        if !self.gravity.iter().all(|g| g.is_finite()) {
            return bad("gravity".into(), "not finite");
        }
        let n = self.bodies.len();
        for (k, link) in self.springs.iter().enumerate() {
            for end in [link.a, link.b] {
                if let End::Body { body, .. } = end
                    && body >= n
                {
                    return bad(format!("spring {k}"), &format!("its end is on body {body}, of {n}"));
                }
            }
        }
        for (k, d) in self.dampers.iter().enumerate() {
            if d.body >= n {
                return bad(format!("damper {k}"), &format!("it is on body {}, of {n}", d.body));
            }
        }
        Ok(())
    }

    /// The frame of `end` at time `t` with the bodies in `states`.
    fn frame(&self, end: &End, states: &[BodyState], t: f64) -> Pose {
        match end {
            End::Body { body, offset } => states[*body].pose * *offset,
            End::Fixed(pose) => *pose,
            End::Supervisor => self.supervisor.at(t),
        }
    }

    /// The springs' energy at time `t`.
    fn spring_energy(&self, states: &[BodyState], t: f64) -> f64 {
        self.springs
            .iter()
            .map(|l| {
                let (a, b) = (self.frame(&l.a, states, t), self.frame(&l.b, states, t));
                l.spring.energy(&(b.inverse() * a))
            })
            .sum()
    }

    /// The energy account at time `t` (with `dissipated` and `work` as given).
    pub fn balance(&self, states: &[BodyState], t: f64, dissipated: f64, work: f64) -> Balance {
        let kinetic = self.bodies.iter().zip(states).map(|(b, s)| b.co_energy(&s.twist)).sum();
        let gravity: f64 = self
            .bodies
            .iter()
            .zip(states)
            .map(|(b, s)| -b.mass * self.gravity.dot(&s.pose.transform_point(&b.com)))
            .sum();
        Balance { time: t, kinetic, potential: self.spring_energy(states, t) + gravity, dissipated, work }
    }

    /// Each body's wrench from the springs, in its own frame, at time `t`.
    fn spring_wrenches(&self, states: &[BodyState], t: f64) -> Vec<Wrench> {
        let mut out = vec![Wrench::zero(); self.bodies.len()];
        for l in &self.springs {
            let (a, b) = (self.frame(&l.a, states, t), self.frame(&l.b, states, t));
            let relative = b.inverse() * a;
            // On a's frame, in a's frame (3.15); on b's, the opposite, in b's frame.
            let on_a = l.spring.wrench(&relative);
            let on_b = -relative.act_wrench(&on_a);
            for (end, w) in [(l.a, on_a), (l.b, on_b)] {
                if let End::Body { body, offset } = end {
                    out[body] = out[body] + offset.act_wrench(&w);
                }
            }
        }
        out
    }

    /// Half a kick of `dt`: the springs' impulse, then the dampers by the implicit midpoint; in
    /// the reverse order for the step's second half kick (`second`), so that the step is
    /// symmetric, and so second order. Returns the energy the dampers took.
    fn kick(&self, states: &mut [BodyState], inverse: &[Matrix6<f64>], t: f64, dt: f64, second: bool) -> f64 {
        if second {
            let dissipated = self.damp(states, dt);
            self.impulse(states, inverse, t, dt);
            dissipated
        } else {
            self.impulse(states, inverse, t, dt);
            self.damp(states, dt)
        }
    }

    /// The springs' impulse over `dt` at the poses held.
    fn impulse(&self, states: &mut [BodyState], inverse: &[Matrix6<f64>], t: f64, dt: f64) {
        let wrenches = self.spring_wrenches(states, t);
        for ((s, w), i_inv) in states.iter_mut().zip(&wrenches).zip(inverse) {
            s.twist = s.twist + Twist::from_vector(&(i_inv * w.to_vector() * dt));
        }
    }

    /// The dampers over `dt` by the implicit midpoint; returns the energy they took.
    fn damp(&self, states: &mut [BodyState], dt: f64) -> f64 {
        let mut dissipated = 0.0;
        for d in &self.dampers {
            let s = &mut states[d.body];
            let (twist, taken) = d.damper.midpoint(&self.bodies[d.body], &s.twist, dt);
            s.twist = twist;
            dissipated += taken;
        }
        dissipated
    }

    /// The run of `steps` from the network's initial states.
    pub fn simulate(&self, steps: &NetworkSteps) -> Result<NetworkRun> {
        self.check(steps)?;
        let principal: Vec<Principal> = self.bodies.iter().map(Principal::of).collect::<Result<_>>()?;
        let inverse: Vec<Matrix6<f64>> = self
            .bodies
            .iter()
            .enumerate()
            .map(|(i, b)| {
                b.matrix().try_inverse().ok_or_else(|| {
                    Error::parameter(
                        "network",
                        format!("body {i}"),
                        "its spatial inertia is singular".to_string(),
                    )
                })
            })
            .collect::<Result<_>>()?;
        let dt = steps.dt;
        let mut states = self.states.clone();
        let (mut dissipated, mut work) = (0.0, 0.0);
        let mut balances = vec![self.balance(&states, 0.0, 0.0, 0.0)];
        let moving = self.supervisor.twist != Twist::zero()
            && self.springs.iter().any(|l| l.a == End::Supervisor || l.b == End::Supervisor);
        for k in 0..steps.steps {
            let t = k as f64 * dt;
            // The supervisor's half move, with the bodies held: its work is the springs' change.
            let mid = t + dt / 2.0;
            if moving {
                work += self.spring_energy(&states, mid) - self.spring_energy(&states, t);
            }
            dissipated += self.kick(&mut states, &inverse, mid, dt / 2.0, false);
            for (s, p) in states.iter_mut().zip(&principal) {
                let c = to_principal(p, s);
                *s =
                    from_principal(p, &step(Integrator::Midpoint, p, &c, &Wrench::zero(), &self.gravity, dt));
            }
            dissipated += self.kick(&mut states, &inverse, mid, dt / 2.0, true);
            if moving {
                work += self.spring_energy(&states, t + dt) - self.spring_energy(&states, mid);
            }
            if (steps.record_every > 0 && (k + 1) % steps.record_every == 0) || k + 1 == steps.steps {
                balances.push(self.balance(&states, t + dt, dissipated, work));
            }
        }
        if let Some(i) =
            states.iter().position(|s| !s.twist.is_finite() || !s.pose.p.iter().all(|x| x.is_finite()))
        {
            return Err(Error::parameter(
                "network",
                format!("body {i}"),
                "its state left f64's range: the springs are too stiff for dt (take a smaller step)"
                    .to_string(),
            ));
        }
        Ok(NetworkRun { states, balances })
    }
}

/// Runs every network of `networks` on every core, each with the same `steps`; the first error
/// by index names its item.
pub fn simulate_batch(networks: &[Network], steps: &NetworkSteps) -> Result<Vec<NetworkRun>> {
    let runs: Vec<Result<NetworkRun>> = networks.par_iter().map(|n| n.simulate(steps)).collect();
    runs.into_iter()
        .enumerate()
        .map(|(i, r)| {
            r.map_err(|e| Error::Shape { input: "networks".into(), message: format!("item {i}: {e}") })
        })
        .collect()
}

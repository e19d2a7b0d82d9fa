//! Free rigid bodies (section 1.6.3): Euler's equation in body coordinates (1.40),
//! `Ṅ = ad_Tᵀ N + W`, with the pose following the body twist, `Ḣ = H T̃`.
//!
//! The integrators work in each body's principal frame at its centre of mass, where the
//! inertia is `diag(J1, J2, J3, m, m, m)` and (1.40) reads `J ω̇ = (J ω) × ω + τ`,
//! `m v̇ = (m v) × ω + f` (`CONVENTIONS.md`). States come in and go out in the body's own frame.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::error::{Error, Result};
use crate::lie::{Pose, SpatialInertia, Twist, Wrench, so3};

/// A time-stepping scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// The explicit Lie–Euler step: `H ← H exp(T̃ Δt)`, `T ← T + Δt Ṫ(H, T)`. First order.
    LieEuler,
    /// Runge–Kutta–Munthe-Kaas with the classical fourth-order tableau: the pose moves by
    /// `exp(u)`, `u` integrated through `dexp⁻¹` truncated after its `[u, [u, T]]` term.
    Rkmk4,
    /// Implicit midpoint on the angular momentum (Lie–Poisson), the rotation by the Cayley map of
    /// the midpoint velocity, the centre of mass exactly. Torque-free, it keeps the kinetic
    /// energy, `|J ω|` and the momentum in the inertial frame to rounding. Second order.
    Midpoint,
}

impl Integrator {
    pub const ALL: [Integrator; 3] = [Integrator::LieEuler, Integrator::Rkmk4, Integrator::Midpoint];

    /// ```
    /// use screwbatch::dynamics::rigid::Integrator;
    /// assert_eq!(Integrator::ALL.map(Integrator::name), ["lie-euler", "rkmk4", "midpoint"]);
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Integrator::LieEuler => "lie-euler",
            Integrator::Rkmk4 => "rkmk4",
            Integrator::Midpoint => "midpoint",
        }
    }

    /// The integrator spelled `s` (its `FromStr`).
    ///
    /// ```
    /// use screwbatch::dynamics::rigid::Integrator;
    /// assert_eq!(Integrator::parse("rkmk4")?, Integrator::Rkmk4);
    /// let e = Integrator::parse("euler").unwrap_err().to_string();
    /// assert_eq!(e, "integrator = euler: the integrators are 'lie-euler', 'rkmk4' and 'midpoint'");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn parse(s: &str) -> Result<Self> {
        s.parse()
    }
}

crate::names::named!(Integrator, "integrators", "integrator");

/// A body's inertia in its principal frame at the centre of mass.
#[derive(Clone, Copy, Debug)]
pub struct Principal {
    /// `J1, J2, J3`.
    pub moments: Vector3<f64>,
    pub mass: f64,
    /// The principal frame in the body's frame, `H_c^b`.
    pub frame: Pose,
}

impl Principal {
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use screwbatch::{Pose, SpatialInertia, Twist};
    /// let body = SpatialInertia::new(2.0, Vector3::new(0.1, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.04)))?;
    /// use screwbatch::dynamics::rigid::Principal;
    /// let p = Principal::of(&body)?;
    /// assert_eq!((p.mass, p.frame.p), (2.0, Vector3::new(0.1, 0.0, 0.0))); // at the centre of mass
    /// assert!((p.moments.sum() - 0.09).abs() < 1e-15); // the trace is kept
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn of(inertia: &SpatialInertia) -> Result<Self> {
        if !(inertia.mass > 0.0) {
            return Err(Error::parameter("mass", inertia.mass, "a free body needs a positive mass"));
        }
        let eig = SymmetricEigen::new(inertia.inertia_com);
        let mut r = eig.eigenvectors;
        if r.determinant() < 0.0 {
            r.column_mut(2).neg_mut();
        }
        Ok(Self { moments: eig.eigenvalues, mass: inertia.mass, frame: Pose::new(r, inertia.com) })
    }
}

/// A body's state: its pose `H` (body frame in the inertial frame) and body twist `T`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState {
    pub pose: Pose,
    pub twist: Twist,
}

/// What acts on a body: a wrench constant in its own frame, and gravity (a force `m g` at the
/// centre of mass, constant in the inertial frame).
#[derive(Clone, Copy, Debug)]
pub struct Loads {
    pub body_wrench: Wrench,
    pub gravity: Vector3<f64>,
}

impl Loads {
    /// ```
    /// let loads = screwbatch::dynamics::rigid::Loads::none();
    /// assert_eq!((loads.body_wrench, loads.gravity), (screwbatch::Wrench::zero(), nalgebra::Vector3::zeros()));
    /// ```
    pub fn none() -> Self {
        Self { body_wrench: Wrench::zero(), gravity: Vector3::zeros() }
    }
}

/// The state in the principal frame: `H_c = H H_c^b`, `T_c = Ad_{(H_c^b)⁻¹} T`.
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use screwbatch::{Pose, SpatialInertia, Twist};
/// let body = SpatialInertia::new(2.0, Vector3::new(0.1, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.04)))?;
/// use screwbatch::dynamics::rigid::{BodyState, Principal, from_principal, to_principal};
/// let p = Principal::of(&body)?;
/// let s = BodyState { pose: Pose::from_xyz_rpy([1.0, 0.0, 0.5], [0.1, 0.2, 0.3]), twist: Twist::new(Vector3::z(), Vector3::x()) };
/// let c = to_principal(&p, &s);
/// assert!((c.pose.p - s.pose.transform_point(&body.com)).norm() < 1e-15); // the centre of mass
/// let back = from_principal(&p, &c);
/// assert!((back.twist.to_vector() - s.twist.to_vector()).amax() < 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn to_principal(p: &Principal, s: &BodyState) -> BodyState {
    BodyState { pose: s.pose * p.frame, twist: p.frame.inverse().act_twist(&s.twist) }
}

/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use screwbatch::{Pose, SpatialInertia, Twist};
/// let body = SpatialInertia::new(2.0, Vector3::new(0.1, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.04)))?;
/// use screwbatch::dynamics::rigid::{BodyState, Principal, from_principal, to_principal};
/// let p = Principal::of(&body)?;
/// let s = BodyState { pose: Pose::identity(), twist: Twist::new(Vector3::x(), Vector3::zeros()) };
/// assert!((from_principal(&p, &to_principal(&p, &s)).pose.to_matrix() - s.pose.to_matrix()).amax() < 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn from_principal(p: &Principal, s: &BodyState) -> BodyState {
    BodyState { pose: s.pose * p.frame.inverse(), twist: p.frame.act_twist(&s.twist) }
}

/// The body wrench in principal coordinates: `W_c = Ad_{H_c^b}ᵀ W_b`.
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use screwbatch::{Pose, SpatialInertia, Twist};
/// let body = SpatialInertia::new(2.0, Vector3::new(0.1, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.04)))?;
/// use screwbatch::Wrench;
/// use screwbatch::dynamics::rigid::{Principal, principal_wrench};
/// // A force along y at the body origin is, at the centre of mass (0.1, 0, 0), that force and a
/// // moment −0.1 about z; the power on any twist is the same in both frames.
/// let p = Principal::of(&body)?;
/// let w = Wrench::new(Vector3::zeros(), Vector3::y());
/// let wc = principal_wrench(&p, &w);
/// assert!((wc.f.norm() - 1.0).abs() < 1e-15 && (wc.m.norm() - 0.1).abs() < 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn principal_wrench(p: &Principal, w: &Wrench) -> Wrench {
    p.frame.inverse().act_wrench(w)
}

/// `Ṫ` in the principal frame, (1.40): `ω̇ = J⁻¹((J ω) × ω + τ)`, `v̇ = v × ω + f/m + Rᵀ g`.
fn acceleration(p: &Principal, s: &BodyState, w: &Wrench, g: &Vector3<f64>) -> Twist {
    let jw = p.moments.component_mul(&s.twist.w);
    Twist::new(
        (jw.cross(&s.twist.w) + w.m).component_div(&p.moments),
        s.twist.v.cross(&s.twist.w) + w.f / p.mass + s.pose.r.transpose() * g,
    )
}

/// The Cayley map `(1 − x̃/2)⁻¹ (1 + x̃/2) = 1 + 4/(4 + |x|²) (x̃ + x̃²/2)`: a rotation.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::dynamics::rigid::cayley;
/// use screwbatch::lie::so3::{exp, is_rotation};
/// let x = Vector3::new(0.02, -0.01, 0.03);
/// assert!(is_rotation(&cayley(&x), 1e-15));
/// assert!((cayley(&x) - exp(&x)).amax() < 1e-5); // the exponential to third order in |x|
/// ```
pub fn cayley(x: &Vector3<f64>) -> Matrix3<f64> {
    let h = so3::hat(x);
    Matrix3::identity() + (h + h * h * 0.5) * (4.0 / (4.0 + x.norm_squared()))
}

/// One Newton step towards the nearest rotation (the polar factor), `R ← R (3 − RᵀR)/2`: it
/// squares the distance from orthogonality. The midpoint scheme carries `v` through the inertial
/// frame every step, where a drifting `RᵀR` would add up.
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use screwbatch::dynamics::rigid::reorthonormalise;
/// use screwbatch::lie::so3::exp;
/// let r = exp(&Vector3::new(0.3, 0.2, -0.1)) * 1.000001; // off by 1e-6
/// let fixed = reorthonormalise(&r);
/// assert!((fixed.transpose() * fixed - Matrix3::identity()).amax() < 1e-11); // squared: ~1e-12
/// ```
pub fn reorthonormalise(r: &Matrix3<f64>) -> Matrix3<f64> {
    r * (Matrix3::identity() * 3.0 - r.transpose() * r) * 0.5
}

/// One step in the principal frame; `w` is the principal body wrench.
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use screwbatch::{Pose, SpatialInertia, Twist};
/// let body = SpatialInertia::new(2.0, Vector3::new(0.1, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.04)))?;
/// use screwbatch::Wrench;
/// use screwbatch::dynamics::rigid::{BodyState, Integrator, Principal, step};
/// // Free fall from rest for 0.1 s: v = g t, whatever the scheme.
/// let p = Principal::of(&body)?;
/// let rest = BodyState { pose: Pose::identity(), twist: Twist::zero() };
/// let g = Vector3::new(0.0, 0.0, -9.81);
/// for integrator in Integrator::ALL {
///     let s = step(integrator, &p, &rest, &Wrench::zero(), &g, 0.1);
///     assert!((s.pose.r * s.twist.v - g * 0.1).norm() < 1e-12, "{integrator:?}");
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn step(
    integrator: Integrator,
    p: &Principal,
    s: &BodyState,
    w: &Wrench,
    g: &Vector3<f64>,
    dt: f64,
) -> BodyState {
    match integrator {
        Integrator::LieEuler => BodyState {
            pose: s.pose * Pose::exp(&(s.twist * dt)),
            twist: s.twist + acceleration(p, s, w, g) * dt,
        },
        Integrator::Rkmk4 => {
            // u̇ = dexp⁻¹_{−u}(T) = T + ½[u, T] + 1/12 [u, [u, T]] for H = H_k exp(u).
            let dexpinv = |u: &Twist, t: &Twist| {
                let b = u.bracket(t);
                *t + b * 0.5 + u.bracket(&b) * (1.0 / 12.0)
            };
            let stage = |u: &Twist, t: &Twist| {
                let at = BodyState { pose: s.pose * Pose::exp(u), twist: *t };
                (dexpinv(u, t), acceleration(p, &at, w, g))
            };
            let (du1, dt1) = stage(&Twist::zero(), &s.twist);
            let (du2, dt2) = stage(&(du1 * (dt / 2.0)), &(s.twist + dt1 * (dt / 2.0)));
            let (du3, dt3) = stage(&(du2 * (dt / 2.0)), &(s.twist + dt2 * (dt / 2.0)));
            let (du4, dt4) = stage(&(du3 * dt), &(s.twist + dt3 * dt));
            let u = (du1 + du2 * 2.0 + du3 * 2.0 + du4) * (dt / 6.0);
            BodyState {
                pose: s.pose * Pose::exp(&u),
                twist: s.twist + (dt1 + dt2 * 2.0 + dt3 * 2.0 + dt4) * (dt / 6.0),
            }
        }
        Integrator::Midpoint => {
            let world = with_world_velocity(s);
            with_body_velocity(&midpoint(p, &world, w, g, dt))
        }
    }
}

/// The state with `v` replaced by the centre's velocity in the inertial frame, `R v`, as the
/// midpoint scheme carries it: no round trip through `R` each step.
fn with_world_velocity(s: &BodyState) -> BodyState {
    BodyState { pose: s.pose, twist: Twist::new(s.twist.w, s.pose.r * s.twist.v) }
}

fn with_body_velocity(s: &BodyState) -> BodyState {
    BodyState { pose: s.pose, twist: Twist::new(s.twist.w, s.pose.r.transpose() * s.twist.v) }
}

/// The most fixed-point iterations of a midpoint step: each gains a factor of about `Δt |ω|`, so
/// 20 reach rounding for `Δt |ω|` up to about 0.15.
pub const MIDPOINT_ITERATIONS: usize = 20;

/// The midpoint step on a state whose `v` is the centre's inertial velocity.
fn midpoint(p: &Principal, s: &BodyState, w: &Wrench, g: &Vector3<f64>, dt: f64) -> BodyState {
    let j = &p.moments;
    let m0 = j.component_mul(&s.twist.w);
    // m1 = m0 + Δt (m̄ × J⁻¹ m̄ + τ), m̄ = (m0 + m1)/2, by fixed-point iteration.
    let mut m1 = m0;
    for _ in 0..MIDPOINT_ITERATIONS {
        let mbar = (m0 + m1) * 0.5;
        let next = m0 + (mbar.cross(&mbar.component_div(j)) + w.m) * dt;
        let change = (next - m1).norm();
        m1 = next;
        if change <= 4.0 * f64::EPSILON * m1.norm() {
            break;
        }
    }
    let wbar = ((m0 + m1) * 0.5).component_div(j);
    let r1 = reorthonormalise(&(s.pose.r * cayley(&(wbar * dt))));
    let rhalf = s.pose.r * cayley(&(wbar * (dt / 2.0)));
    // The centre of mass in the inertial frame: exact for a constant force.
    let vw1 = s.twist.v + (rhalf * w.f / p.mass + g) * dt;
    BodyState {
        pose: Pose::new(r1, s.pose.p + (s.twist.v + vw1) * (dt / 2.0)),
        twist: Twist::new(m1.component_div(j), vw1),
    }
}

/// Kinetic plus potential energy, `½ Tᵀ I T − m gᵀ c`.
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use screwbatch::{Pose, SpatialInertia, Twist};
/// let body = SpatialInertia::new(2.0, Vector3::new(0.1, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.04)))?;
/// use screwbatch::dynamics::rigid::{BodyState, energy};
/// // At rest, 1 m up: m g h = 2 · 9.81 · 1 (the centre of mass is at z = 1 too).
/// let s = BodyState { pose: Pose::from_translation(Vector3::new(0.0, 0.0, 1.0)), twist: Twist::zero() };
/// assert!((energy(&body, &s, &Vector3::new(0.0, 0.0, -9.81)) - 19.62).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn energy(inertia: &SpatialInertia, s: &BodyState, gravity: &Vector3<f64>) -> f64 {
    inertia.co_energy(&s.twist) - inertia.mass * gravity.dot(&s.pose.transform_point(&inertia.com))
}

/// The momentum in the inertial frame, `N_s = Ad_{H⁻¹}ᵀ I T` (moment about the origin, force).
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use screwbatch::{Pose, SpatialInertia, Twist};
/// let body = SpatialInertia::new(2.0, Vector3::new(0.1, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.04)))?;
/// use screwbatch::dynamics::rigid::{BodyState, world_momentum};
/// // Moving at 3 m/s along x without turning: linear momentum m v = (6, 0, 0).
/// let s = BodyState { pose: Pose::identity(), twist: Twist::new(Vector3::zeros(), Vector3::new(3.0, 0.0, 0.0)) };
/// assert!((world_momentum(&body, &s).f - Vector3::new(6.0, 0.0, 0.0)).norm() < 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn world_momentum(inertia: &SpatialInertia, s: &BodyState) -> Wrench {
    s.pose.act_wrench(&inertia.momentum(&s.twist))
}

/// `steps` steps of `dt` from `state`; with `record_every = M > 0` also the state after every
/// M steps. Returns the final state and the records.
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use screwbatch::{Pose, SpatialInertia, Twist};
/// let body = SpatialInertia::new(2.0, Vector3::new(0.1, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.04)))?;
/// use screwbatch::dynamics::rigid::{BodyState, Integrator, Loads, drift, simulate};
/// // Torque-free tumbling for 1 s: the midpoint scheme keeps the energy and the momentum.
/// let s0 = BodyState { pose: Pose::identity(), twist: Twist::new(Vector3::new(0.1, 5.0, 0.2), Vector3::zeros()) };
/// let (s1, records) = simulate(&body, &s0, &Loads::none(), Integrator::Midpoint, 1e-3, 1000, 250)?;
/// assert_eq!(records.len(), 4);
/// let (energy, momentum) = drift(&body, &s0, &s1, &Vector3::zeros());
/// assert!(energy < 1e-12 && momentum < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn simulate(
    inertia: &SpatialInertia,
    state: &BodyState,
    loads: &Loads,
    integrator: Integrator,
    dt: f64,
    steps: usize,
    record_every: usize,
) -> Result<(BodyState, Vec<BodyState>)> {
    let p = Principal::of(inertia)?;
    let w = principal_wrench(&p, &loads.body_wrench);
    let mut s = to_principal(&p, state);
    let midpoint_loop = integrator == Integrator::Midpoint;
    if midpoint_loop {
        s = with_world_velocity(&s);
    }
    let out = |s: &BodyState| from_principal(&p, &if midpoint_loop { with_body_velocity(s) } else { *s });
    let mut records = Vec::new();
    for k in 1..=steps {
        s = if midpoint_loop {
            midpoint(&p, &s, &w, &loads.gravity, dt)
        } else {
            step(integrator, &p, &s, &w, &loads.gravity, dt)
        };
        if record_every > 0 && k % record_every == 0 {
            records.push(out(&s));
        }
    }
    Ok((out(&s), records))
}

/// The run: a time step, a step count, and optionally a record every `record_every` steps.
#[derive(Clone, Copy, Debug)]
pub struct Steps {
    pub integrator: Integrator,
    pub dt: f64,
    pub steps: usize,
    pub record_every: usize,
}

impl Steps {
    /// ```
    /// use screwbatch::dynamics::rigid::{Integrator, Steps};
    /// let s = Steps { integrator: Integrator::Midpoint, dt: 1e-3, steps: 1000, record_every: 300 };
    /// assert_eq!(s.records(), 3); // after steps 300, 600, 900
    /// assert_eq!(Steps { record_every: 0, ..s }.records(), 0);
    /// ```
    pub fn records(&self) -> usize {
        self.steps.checked_div(self.record_every).unwrap_or(0)
    }

    /// ```
    /// use screwbatch::dynamics::rigid::{Integrator, Steps};
    /// let s = Steps { integrator: Integrator::Rkmk4, dt: 1e-3, steps: 10, record_every: 0 };
    /// assert!(s.check().is_ok());
    /// assert!(Steps { dt: -1.0, ..s }.check().unwrap_err().to_string().starts_with("dt = -1"));
    /// ```
    pub fn check(&self) -> Result<()> {
        if !(self.dt > 0.0 && self.dt.is_finite()) {
            return Err(Error::parameter("dt", self.dt, "the time step must be positive and finite"));
        }
        if self.steps == 0 || self.steps > 1 << 24 {
            return Err(Error::parameter("steps", self.steps, "give 1 to 16,777,216 steps"));
        }
        Ok(())
    }
}

/// A body ready for the batched integrators: its principal inertia, and its state and body
/// wrench in the principal frame.
#[derive(Clone, Copy, Debug)]
pub struct PrincipalBody {
    pub principal: Principal,
    pub state: BodyState,
    pub wrench: Wrench,
}

/// Each body in its principal frame, on every core; an error names the body that has no positive mass or a
/// state or wrench that is not finite.
///
/// ```
/// use screwbatch::dynamics::rigid::{prepare, random_bodies};
/// let (bodies, states) = random_bodies(3, 0)?;
/// let ready = prepare(&bodies, &states, &[])?; // no body wrenches
/// assert_eq!(ready.len(), 3);
/// assert!(ready.iter().zip(&bodies).all(|(p, b)| p.principal.mass == b.mass));
/// let mut bad = states.clone();
/// bad[2].twist.w.x = f64::NAN;
/// assert!(prepare(&bodies, &bad, &[]).unwrap_err().to_string().contains("body 2"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn prepare(
    bodies: &[SpatialInertia],
    states: &[BodyState],
    body_wrenches: &[Wrench],
) -> Result<Vec<PrincipalBody>> {
    use rayon::prelude::*;
    check_batch(bodies, states, body_wrenches)?;
    bodies
        .par_iter()
        .zip(states)
        .enumerate()
        .map(|(i, (b, s))| {
            let w = &body_wrenches.get(i).copied().unwrap_or_else(Wrench::zero);
            let principal = Principal::of(b)
                .map_err(|e| Error::Shape { input: "bodies".into(), message: format!("body {i}: {e}") })?;
            let state = to_principal(&principal, s);
            let wrench = principal_wrench(&principal, w);
            let finite = state.pose.is_finite()
                && state.twist.to_vector().iter().chain(wrench.to_vector().iter()).all(|x| x.is_finite());
            if !finite {
                return Err(Error::Shape {
                    input: "bodies".into(),
                    message: format!("body {i}: its state or wrench is not finite"),
                });
            }
            Ok(PrincipalBody { principal, state, wrench })
        })
        .collect()
}

/// `n` random bodies, a pure function of `(seed, index)`: 0.2–3 kg, centre of mass within 0.1 m
/// of the body origin, principal moments from the second moments of a mass distribution (so
/// the triangle inequality holds), rotated at random; posed within 1 m, spinning at up to
/// 5 rad/s about a random axis and moving at up to 1 m/s.
///
/// ```
/// use screwbatch::dynamics::rigid::random_bodies;
/// let (bodies, states) = random_bodies(100, 7)?;
/// assert_eq!((bodies.len(), states.len()), (100, 100));
/// assert!(bodies.iter().all(|b| (0.2..=3.0).contains(&b.mass) && b.check().is_ok()));
/// assert_eq!(random_bodies(100, 7)?.0[42], bodies[42]); // a pure function of (seed, index)
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn random_bodies(n: usize, seed: u64) -> Result<(Vec<SpatialInertia>, Vec<BodyState>)> {
    use crate::sampling::{random_bits, seed_word, unit};
    let each = size_of::<SpatialInertia>() + size_of::<BodyState>();
    crate::memory::fits(n as u128 * each as u128)
        .map_err(|why| Error::parameter("bodies", n, format!("{n} random bodies need {why}; take fewer")))?;
    let seed = seed_word(seed);
    let mut bodies = Vec::with_capacity(n);
    let mut states = Vec::with_capacity(n);
    for i in 0..n {
        let mut k = 0;
        let mut u = |lo: f64, hi: f64| {
            k += 1;
            lo + (hi - lo) * unit(random_bits(seed, i as u32, k))
        };
        let vector = |s: f64, u: &mut dyn FnMut(f64, f64) -> f64| Vector3::new(u(-s, s), u(-s, s), u(-s, s));
        let m = u(0.2, 3.0);
        let (a, b, c) = (u(0.001, 0.02), u(0.001, 0.02), u(0.001, 0.02));
        let r = so3::exp(&vector(2.0, &mut u));
        let com = vector(0.1, &mut u);
        bodies.push(
            SpatialInertia::from_second_moments(m, com, [a, b, c], &r).expect("physical by construction"),
        );
        let pose = Pose::new(so3::exp(&vector(2.0, &mut u)), vector(1.0, &mut u));
        let axis = vector(1.0, &mut u);
        let w = axis.try_normalize(1e-9).unwrap_or(Vector3::z()) * u(0.0, 5.0);
        states.push(BodyState { pose, twist: Twist::new(w, vector(0.6, &mut u)) });
    }
    Ok((bodies, states))
}

/// Checks that a simulation's results fit in memory before any is allocated: each body's final
/// state and its records, and the backends' copies of the bodies and states (at most twice as
/// large again); an error names `steps` where the records are the most of it, else `bodies`.
///
/// ```
/// use screwbatch::dynamics::rigid::{Integrator, Steps, check_memory};
/// let s = Steps { integrator: Integrator::Midpoint, dt: 1e-3, steps: 1000, record_every: 10 };
/// assert!(check_memory(1000, &s).is_ok());
/// let e = check_memory(1 << 40, &s).unwrap_err().to_string();
/// assert!(e.starts_with("steps = 1000: 1099511627776 bodies with 100 records each need"), "{e}");
/// ```
pub fn check_memory(bodies: usize, steps: &Steps) -> Result<()> {
    let state = size_of::<BodyState>() as u128;
    let each = state * (1 + steps.records() as u128) + 2 * (state + size_of::<SpatialInertia>() as u128);
    crate::memory::fits(bodies as u128 * each).map_err(|why| {
        let records = steps.records();
        let what = format!("{bodies} bodies with {records} records each need {why}");
        if records > 2 {
            Error::parameter("steps", steps.steps, format!("{what}; record fewer steps, or fewer bodies"))
        } else {
            Error::parameter("bodies", bodies, format!("{what}; simulate fewer bodies"))
        }
    })
}

/// [`simulate`] for every body, on every core: `body_wrenches` one per body (or none, for no
/// body wrenches), `gravity` in the inertial frame; the batched signature of the fast path and
/// the GPU.
///
/// ```
/// use nalgebra::Vector3;
/// use screwbatch::dynamics::rigid::{Integrator, Loads, Steps, random_bodies, simulate, simulate_batch};
/// let (bodies, states) = random_bodies(4, 1)?;
/// let steps = Steps { integrator: Integrator::Midpoint, dt: 1e-3, steps: 200, record_every: 100 };
/// let g = Vector3::new(0.0, 0.0, -9.81);
/// let (finals, records) = simulate_batch(&bodies, &states, &[], &g, &steps)?;
/// assert_eq!((finals.len(), records[0].len()), (4, 2));
/// let loads = Loads { gravity: g, ..Loads::none() };
/// let (one, _) = simulate(&bodies[3], &states[3], &loads, Integrator::Midpoint, 1e-3, 200, 0)?;
/// assert_eq!(finals[3], one); // body by body, the single-body integrator
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn simulate_batch(
    bodies: &[SpatialInertia],
    states: &[BodyState],
    body_wrenches: &[Wrench],
    gravity: &Vector3<f64>,
    steps: &Steps,
) -> Result<(Vec<BodyState>, Vec<Vec<BodyState>>)> {
    use rayon::prelude::*;
    steps.check()?;
    // The checks of the batched paths (a state per body, finite, positive mass), by name.
    prepare(bodies, states, body_wrenches)?;
    let runs: Vec<Result<(BodyState, Vec<BodyState>)>> = (0..bodies.len())
        .into_par_iter()
        .map(|i| {
            let body_wrench = body_wrenches.get(i).copied().unwrap_or_else(Wrench::zero);
            let loads = Loads { body_wrench, gravity: *gravity };
            simulate(
                &bodies[i],
                &states[i],
                &loads,
                steps.integrator,
                steps.dt,
                steps.steps,
                steps.record_every,
            )
        })
        .collect();
    let mut finals = Vec::with_capacity(runs.len());
    let mut records = Vec::with_capacity(runs.len());
    for r in runs {
        let (f, rec) = r?;
        finals.push(f);
        records.push(rec);
    }
    Ok((finals, records))
}

/// A state per body, and a body wrench per body or none.
pub(crate) fn check_batch(
    bodies: &[SpatialInertia],
    states: &[BodyState],
    body_wrenches: &[Wrench],
) -> Result<()> {
    if states.len() != bodies.len() || !(body_wrenches.is_empty() || body_wrenches.len() == bodies.len()) {
        return Err(Error::Shape {
            input: "bodies".into(),
            message: format!(
                "{} bodies, {} states and {} body wrenches: give a state per body, and a wrench per body or none",
                bodies.len(),
                states.len(),
                body_wrenches.len()
            ),
        });
    }
    Ok(())
}

/// Refuses what `precision` cannot hold (finite in f64, beyond f32's 3.4e38), by name: the time
/// step, gravity, and each body's inertia, pose, twist and wrench, the body named by its index.
pub(crate) fn check_precision(
    precision: crate::layout::Precision,
    bodies: &[SpatialInertia],
    states: &[BodyState],
    body_wrenches: &[Wrench],
    gravity: &Vector3<f64>,
    steps: &Steps,
) -> Result<()> {
    use crate::error::short;
    if precision == crate::layout::Precision::F64 {
        return Ok(()); // the inputs are f64s
    }
    if !precision.holds(steps.dt) {
        return Err(Error::parameter(
            "dt",
            short(steps.dt),
            format!(
                "beyond what {} holds (|x| ≤ {}): compute in f64",
                precision.name(),
                precision.largest_text()
            ),
        ));
    }
    crate::dynamics::check_gravity(precision, gravity)?;
    let fits = |xs: Vec<f64>| xs.into_iter().find(|&x| !precision.holds(x));
    for (i, body) in bodies.iter().enumerate() {
        let parts: [(&str, Option<f64>); 6] = [
            ("mass", fits(vec![body.mass])),
            ("centre of mass", fits(body.com.iter().copied().collect())),
            ("inertia", fits(body.inertia_com.iter().copied().collect())),
            ("pose", states.get(i).and_then(|s| fits(s.pose.p.iter().copied().collect()))),
            (
                "twist",
                states.get(i).and_then(|s| fits(s.twist.w.iter().chain(s.twist.v.iter()).copied().collect())),
            ),
            (
                "body wrench",
                body_wrenches.get(i).and_then(|w| fits(w.m.iter().chain(w.f.iter()).copied().collect())),
            ),
        ];
        if let Some((what, Some(value))) = parts.into_iter().find(|(_, v)| v.is_some()) {
            return Err(Error::Shape {
                input: "bodies".into(),
                message: format!(
                    "body {i}: its {what} holds {}, beyond what {} holds (|x| ≤ {}): compute in f64",
                    short(value),
                    precision.name(),
                    precision.largest_text()
                ),
            });
        }
    }
    Ok(())
}

/// Relative drifts from `s0` to `s1`: of the energy, `|E1 − E0| / |E0|`, and of the momentum
/// in the inertial frame, `|N1 − N0| / |N0|` (conserved only without loads).
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use screwbatch::{Pose, SpatialInertia, Twist};
/// let body = SpatialInertia::new(2.0, Vector3::new(0.1, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.04)))?;
/// use screwbatch::dynamics::rigid::{BodyState, drift};
/// let s = BodyState { pose: Pose::identity(), twist: Twist::new(Vector3::z(), Vector3::x()) };
/// assert_eq!(drift(&body, &s, &s, &Vector3::zeros()), (0.0, 0.0));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn drift(body: &SpatialInertia, s0: &BodyState, s1: &BodyState, gravity: &Vector3<f64>) -> (f64, f64) {
    let (e0, e1) = (energy(body, s0, gravity), energy(body, s1, gravity));
    let (n0, n1) = (world_momentum(body, s0).to_vector(), world_momentum(body, s1).to_vector());
    ((e1 - e0).abs() / e0.abs().max(f64::MIN_POSITIVE), (n1 - n0).norm() / n0.norm().max(f64::MIN_POSITIVE))
}

/// The columns of a body's row in the bodies' file format (`screwbatch bodies --input`, an
/// `(N, 28)` float64 array, one body a row): its inertia, then its state.
pub const BODY_COLUMNS: [&str; 28] = [
    "mass", "com_x", "com_y", "com_z", // the centre of mass, in the body frame (m)
    "j_xx", "j_yy", "j_zz", "j_xy", "j_xz", "j_yz", // J about the centre of mass (kg m²)
    "r_00", "r_01", "r_02", "r_10", "r_11", "r_12", "r_20", "r_21", "r_22", // R, row-major
    "p_x", "p_y", "p_z", // the body frame's origin in the inertial frame (m)
    "w_x", "w_y", "w_z", "v_x", "v_y", "v_z", // the body twist (ω, v), in the body frame
];

/// The bodies and their states that rows of [`BODY_COLUMNS`] hold (the format of
/// `screwbatch bodies --input`): per row, the mass, the centre of mass (3), the inertia about
/// it `J_xx, J_yy, J_zz, J_xy, J_xz, J_yz`, the pose's `R` row-major (9) and `p` (3), and the
/// body twist `ω` (3), `v` (3). Every value must be finite, the inertia physical
/// ([`SpatialInertia::new`]) and `R` a rotation (to 1e-6); an error names `input` and the row.
/// [`rows_of`] writes the rows back.
///
/// ```
/// use screwbatch::dynamics::rigid::{bodies_from_rows, rows_of};
/// // 2 kg, its centre of mass 0.1 m along x, J = diag(0.02, 0.03, 0.04) kg m², at rest at the
/// // inertial origin but spinning at 5 rad/s about its own z axis.
/// let row = [
///     2.0, 0.1, 0.0, 0.0, //
///     0.02, 0.03, 0.04, 0.0, 0.0, 0.0, //
///     1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, //
///     0.0, 0.0, 0.0, //
///     0.0, 0.0, 5.0, 0.0, 0.0, 0.0,
/// ];
/// let (bodies, states) = bodies_from_rows(&row, "bodies.npy")?;
/// assert_eq!((bodies[0].mass, bodies[0].inertia_com[(2, 2)], states[0].twist.w.z), (2.0, 0.04, 5.0));
/// assert_eq!(rows_of(&bodies, &states)?, row);
/// let mut bad = row;
/// bad[10] = 2.0; // R is no longer a rotation
/// let e = bodies_from_rows(&bad, "bodies.npy").unwrap_err().to_string();
/// assert_eq!(e, "bodies.npy: row 0: R (columns 10–18) is not a rotation");
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub fn bodies_from_rows(rows: &[f64], input: &str) -> Result<(Vec<SpatialInertia>, Vec<BodyState>)> {
    let cols = BODY_COLUMNS.len();
    let bad = |message: String| Error::Shape { input: input.into(), message };
    if !rows.len().is_multiple_of(cols) {
        return Err(bad(format!(
            "{} values: expected rows of {cols} ({})",
            rows.len(),
            BODY_COLUMNS.join(", ")
        )));
    }
    let mut bodies = Vec::with_capacity(rows.len() / cols);
    let mut states = Vec::with_capacity(rows.len() / cols);
    for (i, r) in rows.chunks_exact(cols).enumerate() {
        let bad = |message: String| bad(format!("row {i}: {message}"));
        if let Some(k) = r.iter().position(|x| !x.is_finite()) {
            return Err(bad(format!("column {k} is {}, not finite", r[k])));
        }
        let j = Matrix3::new(r[4], r[7], r[8], r[7], r[5], r[9], r[8], r[9], r[6]);
        let body = SpatialInertia::new(r[0], Vector3::new(r[1], r[2], r[3]), j)
            .map_err(|e| bad(format!("inertia: {e}")))?;
        let rot = Matrix3::from_row_slice(&r[10..19]);
        if !so3::is_rotation(&rot, 1e-6) {
            return Err(bad("R (columns 10–18) is not a rotation".into()));
        }
        bodies.push(body);
        states.push(BodyState {
            pose: Pose::new(rot, Vector3::new(r[19], r[20], r[21])),
            twist: Twist::new(Vector3::new(r[22], r[23], r[24]), Vector3::new(r[25], r[26], r[27])),
        });
    }
    Ok((bodies, states))
}

/// The rows of [`BODY_COLUMNS`] that hold `bodies` and their `states`, pairwise: what
/// [`bodies_from_rows`] reads (`J` as its upper triangle, which a physical inertia's symmetry
/// makes whole); refuses states that are not one per body.
pub fn rows_of(bodies: &[SpatialInertia], states: &[BodyState]) -> Result<Vec<f64>> {
    if bodies.len() != states.len() {
        return Err(Error::Shape {
            input: "states".into(),
            message: format!("{} states for {} bodies", states.len(), bodies.len()),
        });
    }
    let mut rows = Vec::with_capacity(bodies.len() * BODY_COLUMNS.len());
    for (b, s) in bodies.iter().zip(states) {
        let j = &b.inertia_com;
        rows.push(b.mass);
        rows.extend(b.com.iter());
        rows.extend([j[(0, 0)], j[(1, 1)], j[(2, 2)], j[(0, 1)], j[(0, 2)], j[(1, 2)]]);
        rows.extend(s.pose.r.transpose().iter()); // column-major storage of Rᵀ: R row by row
        rows.extend(s.pose.p.iter());
        rows.extend(s.twist.w.iter().chain(s.twist.v.iter()));
    }
    Ok(rows)
}

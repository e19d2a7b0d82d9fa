//! Free rigid bodies on the fast path: the integrators of [`crate::dynamics::rigid`] in f32,
//! [`LANES`] bodies per block, every core. As there and on the GPU, each body is integrated in its
//! principal frame at its centre of mass (moved there and back in f64, [`rigid::prepare`]), where
//! Euler's equation (1.40) reads `J ω̇ = (J ω) × ω + τ`, `m v̇ = (m v) × ω + f`.

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

use super::lanes::{
    F, LANES, M3, V3, add, array, cayley, cross, dot, identity, mat_mul, mat_t_vec, mat_vec, scale, se3_exp,
    splat_all, sub, transpose, with_best_simd,
};
use crate::dynamics::rigid::{self, BodyState, Integrator, MIDPOINT_ITERATIONS, PrincipalBody, Steps};
use crate::error::Result;
use crate::lie::{Pose, SpatialInertia, Twist, Wrench};

/// Blocks per rayon task.
const TASK: usize = 4;

/// Each body's final state, and per body its records (`steps.records()` of them, in order): as
/// [`crate::gpu::bodies::simulate`], on the CPU.
pub fn simulate(
    bodies: &[SpatialInertia],
    states: &[BodyState],
    body_wrenches: &[Wrench],
    gravity: &Vector3<f64>,
    steps: &Steps,
) -> Result<(Vec<BodyState>, Vec<Vec<BodyState>>)> {
    steps.check()?;
    let prepared = rigid::prepare(bodies, states, body_wrenches)?;
    let g = [gravity.x, gravity.y, gravity.z].map(|x| x as f32);
    let runs: Vec<(Vec<BodyState>, Vec<Vec<BodyState>>)> = prepared
        .par_chunks(TASK * LANES)
        .flat_map_iter(|task| task.chunks(LANES).map(|block| run_block(block, &g, steps)))
        .collect();
    let mut finals = Vec::with_capacity(bodies.len());
    let mut records = Vec::with_capacity(bodies.len());
    for (f, r) in runs {
        finals.extend(f);
        records.extend(r);
    }
    Ok((finals, records))
}

/// A block's states in the principal frame; for the midpoint scheme `v` is the centre's
/// velocity in the inertial frame.
#[derive(Clone, Copy)]
struct State {
    r: M3,
    p: V3,
    w: V3,
    v: V3,
}

struct Bodies {
    j: V3,
    /// `1/J` and `1/m`: a division is a dozen multiplications' time.
    inv_j: V3,
    inv_m: F,
    tau: V3,
    f: V3,
    g: V3,
}

fn run_block(block: &[PrincipalBody], g: &[f32; 3], steps: &Steps) -> (Vec<BodyState>, Vec<Vec<BodyState>>) {
    let count = block.len();
    let lane = |f: &dyn Fn(&PrincipalBody) -> f64| {
        F(array(
            #[inline(always)]
            |l| if l < count { f(&block[l]) as f32 } else { 0.0 },
        ))
    };
    let v3 = |f: &dyn Fn(&PrincipalBody) -> Vector3<f64>| -> V3 {
        array(
            #[inline(always)]
            |a| lane(&|b: &PrincipalBody| f(b)[a]),
        )
    };
    let midpoint = steps.integrator == Integrator::Midpoint;
    // Inactive lanes: a unit body at rest.
    let one_if_empty = |x: F| padded(x, count, 1.0);
    let j = v3(&|b| b.principal.moments).map(one_if_empty);
    let bodies = Bodies {
        j,
        inv_j: j.map(|x| x.map(|x| 1.0 / x)),
        inv_m: one_if_empty(lane(&|b| b.principal.mass)).map(|x| 1.0 / x),
        tau: v3(&|b| b.wrench.m),
        f: v3(&|b| b.wrench.f),
        g: splat_all(g),
    };
    let mut s = State {
        r: array(
            #[inline(always)]
            |i| {
                array(
                    #[inline(always)]
                    |k| padded(lane(&|b| b.state.pose.r[(i, k)]), count, if i == k { 1.0 } else { 0.0 }),
                )
            },
        ),
        p: v3(&|b| b.state.pose.p),
        w: v3(&|b| b.state.twist.w),
        v: v3(&|b| if midpoint { b.state.pose.r * b.state.twist.v } else { b.state.twist.v }),
    };
    let dt = steps.dt as f32;
    let mut recorded: Vec<Vec<BodyState>> = vec![Vec::with_capacity(steps.records()); count];
    let out = |s: &State, l: usize| -> BodyState {
        let r = Matrix3::from_fn(|i, k| f64::from(s.r[i][k].0[l]));
        let p = Vector3::from_fn(|a, _| f64::from(s.p[a].0[l]));
        let w = Vector3::from_fn(|a, _| f64::from(s.w[a].0[l]));
        let v = Vector3::from_fn(|a, _| f64::from(s.v[a].0[l]));
        let v = if midpoint { r.transpose() * v } else { v };
        rigid::from_principal(
            &block[l].principal,
            &BodyState { pose: Pose::new(r, p), twist: Twist::new(w, v) },
        )
    };
    let mut done = 0;
    while done < steps.steps {
        // Run to the next record (or the end) in one SIMD call.
        let until = match steps.record_every {
            0 => steps.steps,
            m => ((done / m + 1) * m).min(steps.steps),
        };
        s = with_best_simd(
            #[inline(always)]
            || {
                let mut s = s;
                for _ in done..until {
                    s = match steps.integrator {
                        Integrator::LieEuler => lie_euler(&bodies, &s, dt),
                        Integrator::Rkmk4 => rkmk4(&bodies, &s, dt),
                        Integrator::Midpoint => midpoint_step(&bodies, &s, dt),
                    };
                }
                s
            },
        );
        done = until;
        if steps.record_every > 0 && done % steps.record_every == 0 {
            for (l, r) in recorded.iter_mut().enumerate() {
                r.push(out(&s, l));
            }
        }
    }
    ((0..count).map(|l| out(&s, l)).collect(), recorded)
}

/// `x` in the first `count` lanes, `fill` in the rest (a unit body at rest, an identity rotation).
fn padded(x: F, count: usize, fill: f32) -> F {
    F(array(
        #[inline(always)]
        |l| if l < count { x.0[l] } else { fill },
    ))
}

/// `Ṫ` of (1.40) in the principal frame, gravity turned into body coordinates.
#[inline(always)]
fn acceleration(b: &Bodies, r: &M3, w: &V3, v: &V3) -> (V3, V3) {
    let jw: V3 = array(
        #[inline(always)]
        |a| b.j[a] * w[a],
    );
    let tw = add(&cross(&jw, w), &b.tau);
    (
        array(
            #[inline(always)]
            |a| tw[a] * b.inv_j[a],
        ),
        add(&add(&cross(v, w), &scale(&b.f, b.inv_m)), &mat_t_vec(r, &b.g)),
    )
}

/// `[X, Y]` of twists, `ad_X Y = (ω × ω', ω × v' + v × ω')`.
#[inline(always)]
fn bracket(x: &(V3, V3), y: &(V3, V3)) -> (V3, V3) {
    (cross(&x.0, &y.0), add(&cross(&x.0, &y.1), &cross(&x.1, &y.0)))
}

#[inline(always)]
fn axpy(x: &(V3, V3), a: F, y: &(V3, V3)) -> (V3, V3) {
    (add(&y.0, &scale(&x.0, a)), add(&y.1, &scale(&x.1, a)))
}

/// `H ← H exp(u)`.
#[inline(always)]
fn moved(s: &State, u: &(V3, V3)) -> (M3, V3) {
    let (e, q) = se3_exp(&u.0, &u.1);
    (mat_mul(&s.r, &e), add(&s.p, &mat_vec(&s.r, &q)))
}

#[inline(always)]
fn lie_euler(b: &Bodies, s: &State, dt: f32) -> State {
    let dt = F::splat(dt);
    let (r, p) = moved(s, &(scale(&s.w, dt), scale(&s.v, dt)));
    let (dw, dv) = acceleration(b, &s.r, &s.w, &s.v);
    State { r, p, w: add(&s.w, &scale(&dw, dt)), v: add(&s.v, &scale(&dv, dt)) }
}

/// RKMK4 as [`rigid::step`]: `u̇ = T + ½[u, T] + 1/12 [u, [u, T]]` for `H = H_k exp(u)`.
#[inline(always)]
fn rkmk4(b: &Bodies, s: &State, dt: f32) -> State {
    let (h, full) = (F::splat(0.5 * dt), F::splat(dt));
    let t0 = (s.w, s.v);
    let dexpinv = |u: &(V3, V3), t: &(V3, V3)| {
        let c = bracket(u, t);
        axpy(&bracket(u, &c), F::splat(1.0 / 12.0), &axpy(&c, F::splat(0.5), t))
    };
    let stage = |u: &(V3, V3), t: &(V3, V3)| {
        let (r, _) = moved(s, u);
        (dexpinv(u, t), acceleration(b, &r, &t.0, &t.1))
    };
    let zero = ([F::ZERO; 3], [F::ZERO; 3]);
    let (du1, dt1) = (t0, acceleration(b, &s.r, &s.w, &s.v));
    let (du2, dt2) = stage(&axpy(&du1, h, &zero), &axpy(&dt1, h, &t0));
    let (du3, dt3) = stage(&axpy(&du2, h, &zero), &axpy(&dt2, h, &t0));
    let (du4, dt4) = stage(&axpy(&du3, full, &zero), &axpy(&dt3, full, &t0));
    let sixth = F::splat(dt / 6.0);
    let two = F::splat(2.0);
    let sum = |a: &(V3, V3), b: &(V3, V3), c: &(V3, V3), d: &(V3, V3)| axpy(&add6(b, c), two, &add6(a, d));
    let u = sum(&du1, &du2, &du3, &du4);
    let (r, p) = moved(s, &(scale(&u.0, sixth), scale(&u.1, sixth)));
    let dtw = sum(&dt1, &dt2, &dt3, &dt4);
    State { r, p, w: add(&s.w, &scale(&dtw.0, sixth)), v: add(&s.v, &scale(&dtw.1, sixth)) }
}

#[inline(always)]
fn add6(a: &(V3, V3), b: &(V3, V3)) -> (V3, V3) {
    (add(&a.0, &b.0), add(&a.1, &b.1))
}

/// `R (3 − RᵀR)/2`, one Newton step towards the nearest rotation.
#[inline(always)]
fn reorthonormalise(r: &M3) -> M3 {
    let rtr = mat_mul(&transpose(r), r);
    let id = identity();
    let m: M3 = array(
        #[inline(always)]
        |i| {
            array(
                #[inline(always)]
                |k| (id[i][k] * 3.0 - rtr[i][k]) * 0.5,
            )
        },
    );
    mat_mul(r, &m)
}

/// The midpoint step of [`rigid::step`], on states whose `v` is the centre's inertial velocity;
/// each lane's fixed point stops on its own, as there.
#[inline(always)]
fn midpoint_step(b: &Bodies, s: &State, dt: f32) -> State {
    let dtl = F::splat(dt);
    let m0: V3 = array(
        #[inline(always)]
        |a| b.j[a] * s.w[a],
    );
    let mut m1 = m0;
    let mut done = [false; LANES];
    for _ in 0..MIDPOINT_ITERATIONS {
        let mbar = scale(&add(&m0, &m1), F::splat(0.5));
        let wbar: V3 = array(
            #[inline(always)]
            |a| mbar[a] * b.inv_j[a],
        );
        let next = add(&m0, &scale(&add(&cross(&mbar, &wbar), &b.tau), dtl));
        let d = sub(&next, &m1);
        let (change, size) = (dot(&d, &d), dot(&next, &next));
        let tol = size * (4.0 * f32::EPSILON) * (4.0 * f32::EPSILON);
        m1 = array(
            #[inline(always)]
            |a| F::select(&done, m1[a], next[a]),
        );
        let converged = tol.lt(change).map(|x| !x);
        for l in 0..LANES {
            done[l] |= converged[l];
        }
        if done.iter().all(|&x| x) {
            break;
        }
    }
    let mbar = scale(&add(&m0, &m1), F::splat(0.5));
    let wbar: V3 = array(
        #[inline(always)]
        |a| mbar[a] * b.inv_j[a],
    );
    let r1 = reorthonormalise(&mat_mul(&s.r, &cayley(&scale(&wbar, dtl))));
    let rhalf = mat_mul(&s.r, &cayley(&scale(&wbar, F::splat(0.5 * dt))));
    let vw1 = add(&s.v, &scale(&add(&scale(&mat_vec(&rhalf, &b.f), b.inv_m), &b.g), dtl));
    State {
        r: r1,
        p: add(&s.p, &scale(&add(&s.v, &vw1), F::splat(0.5 * dt))),
        // Divided, not multiplied by 1/J: the next step takes m back as J ω, and 1/J's rounding,
        // the same every step, would scale m by the same 1 + δ each time (bodies.wgsl).
        w: array(
            #[inline(always)]
            |a| m1[a] / b.j[a],
        ),
        v: vw1,
    }
}

//! Screws: Chasles' decomposition of twists (1.25, 1.27), Poinsot's of wrenches (1.33), and
//! Plücker lines.

use nalgebra::Vector3;

use super::twist::Twist;
use super::wrench::Wrench;

/// A directed line in Plücker coordinates: unit direction `d` and moment `m = r × d` for any
/// point `r` on the line, so that `d·m = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PluckerLine {
    pub direction: Vector3<f64>,
    pub moment: Vector3<f64>,
}

impl PluckerLine {
    /// The line through `point` along `direction` (normalised here).
    pub fn through(point: &Vector3<f64>, direction: &Vector3<f64>) -> Self {
        let d = direction.normalize();
        Self { direction: d, moment: point.cross(&d) }
    }

    /// The point of the line closest to the origin, `d × m`.
    pub fn closest_point_to_origin(&self) -> Vector3<f64> {
        self.direction.cross(&self.moment)
    }
}

/// The screw of a twist or a wrench: a line, a pitch and a magnitude.
///
/// The two cases without a finite axis are explicit, never NaN: a pure translation (a twist with
/// `ω = 0`) or a pure couple (a wrench with `f = 0`) has infinite pitch and only a direction.
/// A pure rotation is a [`Screw::Finite`] of pitch 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Screw {
    /// Finite pitch `λ` about `axis`, magnitude `|ω|` (twists) or `|f|` (wrenches).
    Finite { axis: PluckerLine, pitch: f64, magnitude: f64 },
    /// Infinite pitch along the unit `direction`, magnitude `|v|` (twists) or `|m|` (wrenches).
    Infinite { direction: Vector3<f64>, magnitude: f64 },
    /// The zero twist or wrench.
    Zero,
}

impl Screw {
    /// Chasles (1.25, 1.27): axis point `r = ω × v / |ω|²`, pitch `λ = ωᵀv / |ω|²`.
    pub fn of_twist(t: &Twist) -> Screw {
        Self::decompose(&t.w, &t.v)
    }

    /// Poinsot (1.33): the roles swap, `r = f × m / |f|²`, `λ = fᵀm / |f|²`.
    pub fn of_wrench(w: &Wrench) -> Screw {
        Self::decompose(&w.f, &w.m)
    }

    /// The twist back: `ω = |ω| d`, `v = r × ω + λ ω`.
    pub fn to_twist(&self) -> Twist {
        let (primary, secondary) = self.compose();
        Twist::new(primary, secondary)
    }

    /// The wrench back: `f = |f| d`, `m = r × f + λ f`.
    pub fn to_wrench(&self) -> Wrench {
        let (primary, secondary) = self.compose();
        Wrench::new(secondary, primary)
    }

    /// Whether the screw has pitch 0 within `tol` (a pure rotation, or a pure force).
    pub fn is_pure_rotation(&self, tol: f64) -> bool {
        matches!(self, Screw::Finite { pitch, .. } if pitch.abs() <= tol)
    }

    /// One decomposition serves both: `primary` is ω (twists) or f (wrenches), the vector whose
    /// direction gives the axis; `secondary` is v or m.
    fn decompose(primary: &Vector3<f64>, secondary: &Vector3<f64>) -> Screw {
        let n2 = primary.norm_squared();
        if n2 > 0.0 {
            let magnitude = n2.sqrt();
            let point = primary.cross(secondary) / n2;
            Screw::Finite {
                axis: PluckerLine::through(&point, primary),
                pitch: primary.dot(secondary) / n2,
                magnitude,
            }
        } else if secondary.norm_squared() > 0.0 {
            let magnitude = secondary.norm();
            Screw::Infinite { direction: secondary / magnitude, magnitude }
        } else {
            Screw::Zero
        }
    }

    fn compose(&self) -> (Vector3<f64>, Vector3<f64>) {
        match *self {
            Screw::Finite { axis, pitch, magnitude } => {
                let primary = axis.direction * magnitude;
                // r × d = m, the line's moment, for every point r on it.
                (primary, axis.moment * magnitude + primary * pitch)
            }
            Screw::Infinite { direction, magnitude } => (Vector3::zeros(), direction * magnitude),
            Screw::Zero => (Vector3::zeros(), Vector3::zeros()),
        }
    }
}

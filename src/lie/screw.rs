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
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::lie::screw::PluckerLine;
    /// let l = PluckerLine::through(&Vector3::new(1.0, 0.0, 0.0), &Vector3::new(0.0, 0.0, 2.0));
    /// assert_eq!((l.direction, l.moment), (Vector3::z(), Vector3::new(0.0, -1.0, 0.0)));
    /// assert_eq!(l.direction.dot(&l.moment), 0.0);
    /// ```
    pub fn through(point: &Vector3<f64>, direction: &Vector3<f64>) -> Self {
        let d = direction.normalize();
        Self { direction: d, moment: point.cross(&d) }
    }

    /// The point of the line closest to the origin, `d × m`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::lie::screw::PluckerLine;
    /// let l = PluckerLine::through(&Vector3::new(1.0, 2.0, 5.0), &Vector3::z());
    /// assert_eq!(l.closest_point_to_origin(), Vector3::new(1.0, 2.0, 0.0));
    /// ```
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
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Twist;
    /// use screwbatch::lie::screw::Screw;
    /// // Turning about z through (1, 0, 0) at 2 rad/s while sliding 0.2 m/s along it: pitch 0.1.
    /// let t = Twist::new(Vector3::new(0.0, 0.0, 2.0), Vector3::new(0.0, -2.0, 0.2));
    /// let Screw::Finite { axis, pitch, magnitude } = Screw::of_twist(&t) else { panic!("a finite screw") };
    /// assert!((axis.closest_point_to_origin() - Vector3::x()).norm() < 1e-15);
    /// assert!((pitch - 0.1).abs() < 1e-15 && magnitude == 2.0);
    /// assert!(matches!(Screw::of_twist(&Twist::new(Vector3::zeros(), Vector3::x())), Screw::Infinite { .. }));
    /// ```
    pub fn of_twist(t: &Twist) -> Screw {
        Self::decompose(&t.w, &t.v)
    }

    /// Poinsot (1.33): the roles swap, `r = f × m / |f|²`, `λ = fᵀm / |f|²`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Wrench;
    /// use screwbatch::lie::screw::Screw;
    /// // A force of 3 along z through (0, 1, 0): m = r × f = (3, 0, 0); pitch 0 (a pure force).
    /// let w = Wrench::new(Vector3::new(3.0, 0.0, 0.0), Vector3::new(0.0, 0.0, 3.0));
    /// let s = Screw::of_wrench(&w);
    /// assert!(s.is_pure_rotation(1e-15));
    /// let Screw::Finite { axis, magnitude, .. } = s else { panic!("a finite screw") };
    /// assert!((axis.closest_point_to_origin() - Vector3::y()).norm() < 1e-15 && magnitude == 3.0);
    /// ```
    pub fn of_wrench(w: &Wrench) -> Screw {
        Self::decompose(&w.f, &w.m)
    }

    /// The twist back: `ω = |ω| d`, `v = r × ω + λ ω`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Twist;
    /// use screwbatch::lie::screw::Screw;
    /// let t = Twist::new(Vector3::new(0.3, -0.2, 1.0), Vector3::new(0.5, 0.1, -0.4));
    /// assert!((Screw::of_twist(&t).to_twist().to_vector() - t.to_vector()).amax() < 1e-15);
    /// ```
    pub fn to_twist(&self) -> Twist {
        let (primary, secondary) = self.compose();
        Twist::new(primary, secondary)
    }

    /// The wrench back: `f = |f| d`, `m = r × f + λ f`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Wrench;
    /// use screwbatch::lie::screw::Screw;
    /// let w = Wrench::new(Vector3::new(0.5, 0.1, -0.4), Vector3::new(0.3, -0.2, 1.0));
    /// assert!((Screw::of_wrench(&w).to_wrench().to_vector() - w.to_vector()).amax() < 1e-15);
    /// ```
    pub fn to_wrench(&self) -> Wrench {
        let (primary, secondary) = self.compose();
        Wrench::new(secondary, primary)
    }

    /// Whether the screw has pitch 0 within `tol` (a pure rotation, or a pure force).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use screwbatch::Twist;
    /// use screwbatch::lie::screw::Screw;
    /// assert!(Screw::of_twist(&Twist::revolute(&Vector3::z(), &Vector3::x())).is_pure_rotation(1e-12));
    /// assert!(!Screw::of_twist(&Twist::new(Vector3::z(), Vector3::new(0.0, 0.0, 0.1))).is_pure_rotation(1e-12));
    /// ```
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

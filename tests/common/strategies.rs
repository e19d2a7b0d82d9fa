//! proptest strategies for the Lie-group objects, in one place (as nalgebra does).

use nalgebra::Vector3;
use proptest::prelude::*;
use screwbatch::lie::{Pose, SpatialInertia, Twist, Wrench};

pub fn vector3(scale: f64) -> impl Strategy<Value = Vector3<f64>> {
    [-scale..scale, -scale..scale, -scale..scale].prop_map(|[x, y, z]| Vector3::new(x, y, z))
}

pub fn unit_vector() -> impl Strategy<Value = Vector3<f64>> {
    vector3(1.0).prop_filter("not too short", |v| v.norm() > 0.1).prop_map(|v| v.normalize())
}

/// Twists with rotation angle below `max_angle`, mixed with the pure translations.
pub fn twist(max_angle: f64) -> impl Strategy<Value = Twist> {
    prop_oneof![
        8 => (unit_vector(), 0.0..max_angle, vector3(2.0)).prop_map(|(a, t, v)| Twist::new(a * t, v)),
        1 => vector3(2.0).prop_map(|v| Twist::new(Vector3::zeros(), v)),
        1 => (unit_vector(), 0.0..1e-6, vector3(2.0)).prop_map(|(a, t, v)| Twist::new(a * t, v)),
    ]
}

pub fn wrench() -> impl Strategy<Value = Wrench> {
    (vector3(5.0), vector3(5.0)).prop_map(|(m, f)| Wrench::new(m, f))
}

/// Poses covering all rotations, up to and including angles near π.
pub fn pose() -> impl Strategy<Value = Pose> {
    prop_oneof![
        8 => twist(std::f64::consts::PI).prop_map(|t| Pose::exp(&t)),
        1 => (unit_vector(), 0.0..1e-6, vector3(1.0)).prop_map(|(a, d, p)| {
            Pose::new(Pose::exp(&Twist::new(a * (std::f64::consts::PI - d), Vector3::zeros())).r, p)
        }),
    ]
}

/// Physical inertias: positive principal moments that obey the triangle inequality, rotated.
pub fn inertia() -> impl Strategy<Value = SpatialInertia> {
    (0.1..10.0f64, vector3(0.3), [0.01..1.0f64, 0.01..1.0, 0.01..1.0], pose()).prop_map(
        |(m, c, [a, b, d], h)| {
            // Principal moments from a mass distribution's second moments: always physical.
            SpatialInertia::from_second_moments(m, c, [a, b, d].map(|x| 0.1 * x), &h.r).unwrap()
        },
    )
}

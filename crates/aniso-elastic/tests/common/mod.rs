//! Proptest strategies shared by the integration tests.

use glam::{DQuat, DVec3};
use proptest::prelude::*;

/// A unit quaternion (a rotation), normalised from a non-degenerate 4-vector.
pub fn unit_quat() -> impl Strategy<Value = DQuat> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("non-degenerate", |(a, b, c, d)| {
            a * a + b * b + c * c + d * d > 1e-2
        })
        .prop_map(|(a, b, c, d)| DQuat::from_xyzw(a, b, c, d).normalize())
}

/// A unit direction, normalised from a non-degenerate 3-vector.
pub fn direction() -> impl Strategy<Value = DVec3> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("non-degenerate", |(a, b, c)| a * a + b * b + c * c > 1e-2)
        .prop_map(|(a, b, c)| DVec3::new(a, b, c).normalize())
}

//! Orientations as unit quaternions (Appendix G, eq 62) into the crystal-from-global matrices the
//! law takes, against glam's own quaternion rotation and closed-form rotations; bad quaternions are
//! errors; Algorithm 3 from quaternions equals it from the matrices.

use contact_table::law::{
    composite_modulus, composite_modulus_of_orientations, crystal_from_global,
};
use contact_table::{Law, TableError};
use glam::{DMat3, DQuat, DVec3};

mod common;
use common::{default_table, quaternions};

/// Eq 62 gives the transpose of the matrix that rotates vectors by q (glam's quaternion product,
/// a second method), for q and −q alike; it is orthogonal with determinant 1.
#[test]
fn eq_62_is_the_rotation_of_the_quaternion() {
    for q in quaternions(500, 0x9e37_79b9_7f4a_7c15) {
        for q in [q, -q] {
            let rt = crystal_from_global(q).unwrap();
            for v in [DVec3::X, DVec3::Y, DVec3::Z, DVec3::new(0.3, -0.7, 0.2)] {
                // R v = q v q*, so Rᵀ (q v q*) = v.
                let back = rt * (q * v);
                assert!((back - v).length() < 1e-14, "{q}: {back} vs {v}");
            }
            assert!((rt * rt.transpose() - DMat3::IDENTITY).abs_diff_eq(DMat3::ZERO, 1e-14));
            assert!((rt.determinant() - 1.0).abs() < 1e-14);
        }
    }
    // A quarter turn about z takes the crystal's x axis to the global y axis, so the global y
    // direction is the crystal's x direction.
    let q = DQuat::from_axis_angle(DVec3::Z, std::f64::consts::FRAC_PI_2);
    let rt = crystal_from_global(q).unwrap();
    assert!((rt * DVec3::Y - DVec3::X).length() < 1e-15);
    assert!((rt * DVec3::X + DVec3::Y).length() < 1e-15);
}

/// A quaternion that is not of unit length, or not finite, is an error that says so, both alone
/// and inside Algorithm 3; lengths within 1e-9 of 1 are accepted.
#[test]
fn non_unit_quaternions_are_errors() {
    for bad in [
        DQuat::from_xyzw(0.0, 0.0, 0.0, 1.1),
        DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0),
        DQuat::from_xyzw(f64::NAN, 0.0, 0.0, 1.0),
        DQuat::from_xyzw(f64::INFINITY, 0.0, 0.0, 1.0),
    ] {
        let e = crystal_from_global(bad).unwrap_err();
        assert!(matches!(e, TableError::NotUnitQuaternion { .. }), "{e}");
        assert!(e.to_string().contains("not 1"), "{e}");
    }
    assert!(crystal_from_global(DQuat::from_xyzw(0.0, 0.0, 0.0, 1.0 + 5e-10)).is_ok());
    let t = default_table("iron", Law::Truncated);
    let bad = DQuat::from_xyzw(0.1, 0.0, 0.0, 1.0);
    assert!(composite_modulus_of_orientations(&t, bad, None, DVec3::Z).is_err());
    assert!(
        composite_modulus_of_orientations(&t, DQuat::IDENTITY, Some((&t, bad)), DVec3::Z).is_err()
    );
}

/// Algorithm 3 from quaternions equals it from the matrices of eq 62, with a second body and
/// against a rigid one; a body in the identity orientation presents the global normal itself.
#[test]
fn composite_modulus_from_quaternions() {
    let t = default_table("quartz", Law::Truncated);
    let qs = quaternions(40, 0x9e37_79b9_7f4a_7c15);
    let n = DVec3::new(0.2, 0.9, -0.4).normalize();
    for w in qs.windows(2) {
        let (r1, r2) = (
            crystal_from_global(w[0]).unwrap(),
            crystal_from_global(w[1]).unwrap(),
        );
        let from_q = composite_modulus_of_orientations(&t, w[0], Some((&t, w[1])), n).unwrap();
        assert_eq!(from_q, composite_modulus(&t, &r1, Some((&t, &r2)), n));
        let rigid = composite_modulus_of_orientations(&t, w[0], None, n).unwrap();
        assert_eq!(rigid, t.lookup(r1 * n));
    }
    let e = composite_modulus_of_orientations(&t, DQuat::IDENTITY, None, n).unwrap();
    assert_eq!(e, t.lookup(n));
}

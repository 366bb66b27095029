//! Periodic boundaries per axis: a pair that touches only across one seam feels the closed-form
//! Hertz force (Johnson 1985, eq 4.23: F = 4/3 E* R*^½ δ^{3/2}) exactly when that axis is
//! periodic, crosses the seam and is wrapped back, and a periodic axis narrower than twice the
//! interaction range is refused by name.

use dem_core::{DemError, MaterialModel, Params, Particles, SimBox, Sphere, World};
use glam::DVec3;

const E_BODY: f64 = 200e9 / (1.0 - 0.09); // per body: E/(1 − ν²)
const D: f64 = 0.01;

/// Two steel spheres (d = 10 mm) in the box [0, 0.1 m)³ on a line along `axis` through its
/// centre, one at (D − δ)/2 from the low face and one as far from the high face: they overlap by
/// δ across that seam only.
fn seam_pair(axis: usize, periodic: [bool; 3], delta: f64) -> Result<World, DemError> {
    let mut p = Particles::default();
    let half = 0.5 * (D - delta);
    for at in [half, 0.1 - half] {
        let mut x = DVec3::splat(0.05);
        x[axis] = at;
        p.push(Sphere::new(x, D, 7850.0));
    }
    let bx = SimBox {
        lo: DVec3::ZERO,
        hi: DVec3::splat(0.1),
        periodic,
    };
    let params = Params {
        dt: 1e-7,
        gravity: DVec3::ZERO,
        gamma_n: 0.0,
        skin: 1e-4,
        ..Params::default()
    };
    World::new(
        p,
        vec![MaterialModel::Isotropic { e_star: E_BODY }],
        vec![],
        bx,
        params,
    )
}

/// Across the seam of each axis in turn, with that axis periodic (alone, or with the others)
/// the pair's force is the closed-form Hertz force along the axis, pushing each sphere away from
/// the other's image; with that axis open (the others periodic) there is no force.
#[test]
fn a_pair_touches_across_the_seam_of_each_periodic_axis_only() {
    let delta = 1e-5_f64;
    let e_star = 0.5 * E_BODY;
    let r_eff = 0.25 * D;
    let hertz = 4.0 / 3.0 * e_star * r_eff.sqrt() * delta.powf(1.5);
    for axis in 0..3 {
        let mut alone = [false; 3];
        alone[axis] = true;
        let mut others = [true; 3];
        others[axis] = false;
        for periodic in [alone, [true; 3], others] {
            let w = seam_pair(axis, periodic, delta).unwrap();
            let f = w.force()[0];
            if periodic[axis] {
                // Sphere 0 sits just above the low face; its partner's image is below it.
                let mut expect = DVec3::ZERO;
                expect[axis] = hertz;
                assert!(
                    (f - expect).length() < 1e-9 * hertz,
                    "axis {axis}, {periodic:?}: {f} N, Hertz {hertz} N"
                );
                assert_eq!(w.force()[1], -f, "axis {axis}: equal and opposite");
                assert_eq!(w.contact_pairs(), 1);
            } else {
                assert_eq!(f, DVec3::ZERO, "axis {axis}, {periodic:?}");
                assert_eq!(w.contact_pairs(), 0);
            }
        }
    }
}

/// A sphere moving down through the low z face of a box periodic in z comes back in at the top
/// (wrapped into [lo, hi)), at the position the free flight gives; in an open box it leaves.
#[test]
fn a_sphere_crosses_the_z_seam_and_is_wrapped() {
    for periodic_z in [true, false] {
        let mut p = Particles::default();
        let mut s = Sphere::new(DVec3::new(0.05, 0.05, 0.006), D, 7850.0);
        s.velocity = DVec3::new(0.0, 0.0, -1.0);
        p.push(s);
        let bx = SimBox {
            lo: DVec3::ZERO,
            hi: DVec3::splat(0.1),
            periodic: [false, false, periodic_z],
        };
        let params = Params {
            dt: 1e-6,
            gravity: DVec3::ZERO,
            skin: 1e-3,
            ..Params::default()
        };
        let mats = vec![MaterialModel::Isotropic { e_star: E_BODY }];
        let mut w = World::new(p, mats, vec![], bx, params).unwrap();
        w.run(10_000).unwrap(); // 10 ms at 1 m/s: 10 mm down, from z = 6 mm to −4 mm
        let z = w.particles().position[0].z;
        let free = 0.006 - 0.01;
        let expect = if periodic_z { free + 0.1 } else { free };
        assert!(
            (z - expect).abs() < 1e-9,
            "periodic z {periodic_z}: z = {z} m"
        );
    }
}

/// A box periodic along z only and shallower than twice the interaction range is refused,
/// naming the axis and both lengths; the same box open in z is accepted.
#[test]
fn a_narrow_periodic_axis_is_refused_by_name() {
    let mut p = Particles::default();
    p.push(Sphere::new(DVec3::splat(0.01), D, 7850.0));
    let mats = vec![MaterialModel::Isotropic { e_star: E_BODY }];
    let bx = |periodic| SimBox {
        lo: DVec3::ZERO,
        hi: DVec3::new(1.0, 1.0, 0.015),
        periodic,
    };
    let params = Params {
        gravity: DVec3::ZERO,
        ..Params::default()
    };
    let e = World::new(
        p.clone(),
        mats.clone(),
        vec![],
        bx([false, false, true]),
        params.clone(),
    )
    .err()
    .expect("a box 15 mm deep is too shallow for 10 mm spheres");
    let m = e.to_string();
    assert!(m.contains("along z") && m.contains("0.015"), "{m}");
    World::new(p, mats, vec![], bx([true, true, false]), params).unwrap();
}

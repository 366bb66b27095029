//! Moving walls against closed forms: a sphere carried by a floor rising at constant speed
//! (static Hertz overlap, Johnson 1985 eq 4.23, and the floor's speed), the damping of eq 59 on
//! the velocity relative to the wall, the bouncing-ball threshold Γ = Aω²/g = 1 on an
//! oscillating floor (Mehta & Luck 1990; quasi-statically the overlap follows the weight times
//! 1 + a_floor/g), an elastic bounce off a moving wall (v' = 2 v_wall − v), exact restarts, and
//! the checks of a motion's values.

use dem_core::{
    DemError, MaterialModel, Params, Particles, SimBox, Sphere, Wall, WallMotion, World,
};
use glam::DVec3;

const E_BODY: f64 = 200e9 / (1.0 - 0.09); // steel, per body: E/(1 − ν²); a rigid wall adds none
const D: f64 = 0.01;
const RHO: f64 = 7850.0;
const G: f64 = 9.81;

fn r() -> f64 {
    0.5 * D
}

fn mass() -> f64 {
    RHO * std::f64::consts::PI / 6.0 * D.powi(3)
}

/// The Hertz force of a sphere of radius r on a rigid wall at overlap δ (N).
fn hertz(delta: f64) -> f64 {
    4.0 / 3.0 * E_BODY * r().sqrt() * delta.powf(1.5)
}

/// The overlap at which the Hertz force carries the weight times `load` (m).
fn static_overlap(load: f64) -> f64 {
    (load * mass() * G / (4.0 / 3.0 * E_BODY * r().sqrt())).powf(2.0 / 3.0)
}

fn open_box() -> SimBox {
    SimBox {
        lo: DVec3::splat(-1.0),
        hi: DVec3::splat(1.0),
        periodic: [false; 3],
    }
}

/// One steel sphere (d = 10 mm) at `z` with velocity `vz` along z, above `floor`.
fn on_floor(floor: Wall, z: f64, vz: f64, params: Params) -> Result<World, DemError> {
    let mut p = Particles::default();
    let mut s = Sphere::new(DVec3::new(0.0, 0.0, z), D, RHO);
    s.velocity = DVec3::new(0.0, 0.0, vz);
    p.push(s);
    let mats = vec![MaterialModel::Isotropic { e_star: E_BODY }];
    World::new(p, mats, vec![floor], open_box(), params)
}

/// Gravity g, damping ratio about 0.2 on the resting contact, Δt = 0.5 µs (some 400 steps per
/// period of the contact's oscillation).
fn damped() -> Params {
    Params {
        dt: 5e-7,
        gravity: DVec3::new(0.0, 0.0, -G),
        gamma_n: 50.0,
        skin: 1e-4,
        ..Params::default()
    }
}

/// The overlap of the sphere with wall 0 now (m).
fn overlap(w: &World) -> f64 {
    let wall = &w.walls()[0];
    r() - (w.particles().position[0] - wall.point_at(w.time())).dot(wall.normal)
}

/// A sphere resting on a floor that starts rising at v = 2 cm/s is struck, rings down, and then
/// moves with it: after 20 ms (some 120 decay times) its velocity is v, its overlap the static
/// Hertz overlap under its weight, and the floor carries exactly the weight (no damping force at
/// zero relative velocity).
#[test]
fn a_sphere_on_a_floor_rising_at_constant_speed_moves_with_it() {
    let v = 0.02;
    let floor = Wall::floor(0.0).with_motion(WallMotion::Velocity(DVec3::new(0.0, 0.0, v)));
    let mut w = on_floor(floor, r() - static_overlap(1.0), 0.0, damped()).unwrap();
    w.run(40_000).unwrap();
    let vz = w.particles().velocity[0].z;
    assert!(
        (vz / v - 1.0).abs() < 1e-6,
        "sphere at {vz} m/s, floor {v} m/s"
    );
    let (delta, expect) = (overlap(&w), static_overlap(1.0));
    assert!(
        (delta / expect - 1.0).abs() < 1e-6,
        "overlap {delta} m, static {expect} m"
    );
    let carried = -w.wall_force()[0].z;
    assert!(
        (carried / (mass() * G) - 1.0).abs() < 1e-6,
        "floor carries {carried} N"
    );
    // It rose with the floor: 0.4 mm in 20 ms.
    assert!((w.particles().position[0].z - (r() - expect + v * w.time())).abs() < 1e-12);
}

/// The damping force (eq 59) acts on the velocity relative to the wall: a sphere at overlap δ
/// approaching a fixed floor at 0.25 m/s, one moving up at 0.25 m/s over a floor rising at
/// 0.5 m/s, and one moving with an oscillating floor's velocity at t = 0 minus 0.25 m/s feel the
/// same force, F = 4/3 E* R^½ δ^{3/2} + γ_n · 0.25 m/s − m g (a force on the absolute
/// velocity would differ by γ_n · 0.5 m/s in the second case).
#[test]
fn wall_damping_acts_on_the_relative_velocity() {
    let (delta, gamma) = (1e-7, 2.0);
    let params = Params {
        gamma_n: gamma,
        allow_unstable_dt: true,
        ..damped()
    };
    let z = r() - delta;
    let oscillating = Wall::floor(0.0).with_motion(WallMotion::Oscillate {
        amplitude: DVec3::new(0.0, 0.0, 1e-4),
        frequency_hz: 300.0,
    });
    let v_osc = oscillating.velocity_at(0.0).z;
    assert!(
        v_osc > 0.1,
        "the oscillating floor moves at t = 0: {v_osc} m/s"
    );
    let rising = Wall::floor(0.0).with_motion(WallMotion::Velocity(DVec3::new(0.0, 0.0, 0.5)));
    let cases = [
        (Wall::floor(0.0), -0.25),
        (rising, 0.25),
        (oscillating, v_osc - 0.25),
    ];
    let mut forces = vec![];
    for (floor, vz) in cases {
        let w = on_floor(floor, z, vz, params.clone()).unwrap();
        // (The overlap as the world finds it, δ to within the rounding of z.)
        let delta = overlap(&w);
        let expect = hertz(delta) + gamma * 0.25 - mass() * G;
        let f = w.force()[0];
        assert!(f.x == 0.0 && f.y == 0.0);
        assert!(
            (f.z / expect - 1.0).abs() < 1e-12,
            "{} N, expected {expect} N",
            f.z
        );
        forces.push(f.z);
    }
    assert_eq!(forces[0], forces[1], "fixed and rising floors to the bit");
}

/// The bouncing-ball threshold: on a floor oscillating at f = 100 Hz with amplitude A, a sphere
/// that starts at rest relative to it (at the static overlap, with the floor's velocity) stays
/// in contact while Γ = A (2π f)²/g < 1 — its overlap never reaches zero, and its least overlap
/// is the quasi-static δ_s (1 − Γ)^{2/3} (the contact's own frequency is 50 times the floor's)
/// — and loses contact when Γ > 1, over three periods.
#[test]
fn a_sphere_leaves_an_oscillating_floor_only_above_one_g() {
    let f = 100.0;
    let omega = 2.0 * std::f64::consts::PI * f;
    for gamma_ratio in [0.9, 1.1] {
        let a = gamma_ratio * G / (omega * omega);
        let floor = Wall::floor(0.0).with_motion(WallMotion::Oscillate {
            amplitude: DVec3::new(0.0, 0.0, a),
            frequency_hz: f,
        });
        let mut w = on_floor(floor, r() - static_overlap(1.0), a * omega, damped()).unwrap();
        let mut least = f64::INFINITY;
        for _ in 0..60_000 {
            w.advance().unwrap();
            least = least.min(overlap(&w));
        }
        let quasi_static = static_overlap(1.0 - gamma_ratio.min(1.0));
        if gamma_ratio < 1.0 {
            assert!(least > 0.0, "Γ = {gamma_ratio}: overlap fell to {least} m");
            assert!(
                (least / quasi_static - 1.0).abs() < 0.05,
                "Γ = {gamma_ratio}: least overlap {least} m, quasi-static {quasi_static} m"
            );
        } else {
            assert!(
                least < 0.0,
                "Γ = {gamma_ratio}: stayed in contact ({least} m)"
            );
        }
    }
}

/// A ceiling coming down at 1 m/s onto a free sphere at rest (no gravity, no damping), starting
/// 2 mm above it (outside the near-wall list: the sphere never moves until struck, so the
/// Verlet list is never rebuilt): the world finds the sphere near the wall as the wall
/// approaches, and the elastic bounce off the moving wall sends it away at 2 v_wall − v = −2 m/s.
#[test]
fn a_moving_wall_reaches_a_sphere_at_rest_and_bounces_it() {
    let mut p = Particles::default();
    p.push(Sphere::new(DVec3::new(0.0, 0.0, 0.05), D, RHO));
    let top = 0.05 + r() + 2e-3;
    let ceiling = Wall::plane(DVec3::new(0.0, 0.0, top), -DVec3::Z)
        .with_motion(WallMotion::Velocity(DVec3::new(0.0, 0.0, -1.0)));
    let params = Params {
        dt: 1e-7,
        gravity: DVec3::ZERO,
        skin: 1e-4,
        ..Params::default()
    };
    let mats = vec![MaterialModel::Isotropic { e_star: E_BODY }];
    let mut w = World::new(p, mats, vec![ceiling], open_box(), params).unwrap();
    w.run(30_000).unwrap(); // 3 ms: the wall arrives after 2 ms, the contact lasts ~30 µs
    let v = w.particles().velocity[0].z;
    assert!((v + 2.0).abs() < 1e-3, "sphere leaves at {v} m/s");
    assert_eq!(
        w.list_builds(),
        w.list_builds().max(2),
        "it moved, so the list was rebuilt"
    );
    assert!(overlap(&w) < 0.0, "and it is clear of the wall");
}

/// A world with an oscillating floor (Γ = 0.3) under a few spheres resumed from a checkpoint
/// (through its bytes) continues bit for bit: the floor is where the restored time puts it.
#[test]
fn a_moving_wall_restarts_exactly_from_a_checkpoint() {
    let (a_z, f) = (2e-5, 60.0);
    let v0 = a_z * 2.0 * std::f64::consts::PI * f;
    let make = || {
        let mut p = Particles::default();
        for k in 0..4 {
            let z = r() - static_overlap(1.0) + 1e-8 * k as f64;
            let mut s = Sphere::new(DVec3::new(0.011 * k as f64, 0.0, z), D, RHO);
            s.velocity.z = v0;
            p.push(s);
        }
        let floor = Wall::floor(0.0).with_motion(WallMotion::Oscillate {
            amplitude: DVec3::new(0.0, 0.0, a_z),
            frequency_hz: f,
        });
        let mats = vec![MaterialModel::Isotropic { e_star: E_BODY }];
        World::new(p, mats, vec![floor], open_box(), damped()).unwrap()
    };
    let mut a = make();
    a.run(4_000).unwrap();
    let saved = a.checkpoint().to_bytes();
    a.run(4_000).unwrap();
    let mut b = make();
    b.restore(dem_core::Checkpoint::from_bytes(&saved).unwrap())
        .unwrap();
    b.run(4_000).unwrap();
    let bits = |w: &World| {
        let p = w.particles();
        let v3 = |v: DVec3| v.to_array().map(f64::to_bits);
        (
            p.position.iter().map(|&x| v3(x)).collect::<Vec<_>>(),
            p.velocity.iter().map(|&x| v3(x)).collect::<Vec<_>>(),
            v3(w.wall_force()[0]),
            w.time().to_bits(),
        )
    };
    assert!(bits(&a) == bits(&b));
    assert!(a.wall_force()[0].z < 0.0, "the floor carries the spheres");
}

/// A motion with a non-finite velocity or amplitude, or a negative or non-finite frequency, is
/// refused by `World::new` and `World::set_wall`, naming the value; the wall is then unchanged.
#[test]
fn bad_wall_motions_are_refused_by_name() {
    let nan = DVec3::new(f64::NAN, 0.0, 0.0);
    let osc = |amplitude, frequency_hz| WallMotion::Oscillate {
        amplitude,
        frequency_hz,
    };
    let cases = [
        (WallMotion::Velocity(nan), "wall velocity DVec3(NaN"),
        (
            WallMotion::Velocity(DVec3::new(0.0, 0.0, f64::INFINITY)),
            "wall velocity DVec3(0.0, 0.0, inf) m/s",
        ),
        (osc(nan, 10.0), "amplitude DVec3(NaN"),
        (osc(DVec3::Z, -3.0), "frequency -3 Hz"),
        (osc(DVec3::Z, f64::NAN), "frequency NaN Hz"),
    ];
    for (motion, words) in cases {
        let floor = Wall::floor(0.0).with_motion(motion);
        let e = on_floor(floor.clone(), 1.0, 0.0, damped()).err().unwrap();
        assert!(e.to_string().contains(words), "{e} lacks {words:?}");
        let mut w = on_floor(Wall::floor(0.0), 1.0, 0.0, damped()).unwrap();
        let e = w.set_wall(0, floor).unwrap_err();
        assert!(e.to_string().contains(words), "{e} lacks {words:?}");
        assert_eq!(w.walls()[0], Wall::floor(0.0));
    }
}

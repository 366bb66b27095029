//! Friction in dem-core against LAMMPS (the pinned wheel's `lmp`, `pair granular` and `fix
//! wall/gran granular` with `hertz/material` and `tangential mindlin`, input
//! `lammps/tests/in.oblique`): oblique impacts of a steel sphere on a wall of the same material
//! and on a resting sphere, undamped, over impact angles from 5° to 80° and with backspin.
//! dem-core's semi-implicit Euler steps equal LAMMPS's velocity Verlet steps started from the same
//! velocities when no force acts at the start (tests/lammps_dem.rs), which holds here, so the two
//! compute one trajectory and the rebound velocities and spins (as r ω) must agree to rounding,
//! 1e-12 m/s at an impact speed of 1 m/s (the issue asked for 1e-3; a lever arm of r − δ/2
//! instead of LAMMPS's r at walls already differs by 3.7e-4).
//!
//! In the gross-sliding regime (tan θ > 7μ/2 (1 + e)) the impulse ratio is μ at every instant:
//! the tangential velocity changes by exactly μ times the normal one, a closed form checked too.
//!
//! Runs only when the plugin was built (`ANISO_DEM_LAMMPS_PLUGIN`, as tests/lammps.rs); the
//! plugin itself is not used.

use dem_core::{
    Friction, MaterialModel, Params, Particles, SimBox, Sphere, Tangential, Wall, World,
};
use glam::{DQuat, DVec3};

mod lammps_support;
use lammps_support::{read_frames, setup};

const D: f64 = 0.01;
const RHO: f64 = 7850.0;
const E: f64 = 2.0e11;
const NU: f64 = 0.3;
const DT: f64 = 1e-7;
const STEPS: u64 = 3000;
const Z0: f64 = 0.00500001;

/// The sphere's (or both spheres') velocity and spin after the impact in dem-core.
fn dem_impact(pair: bool, v: DVec3, w: DVec3, mu: f64) -> Vec<(DVec3, DVec3)> {
    let mut p = Particles::default();
    let mut s = Sphere::new(DVec3::new(0.0, 0.0, Z0), D, RHO);
    s.velocity = v;
    p.push(s);
    if pair {
        p.push(Sphere::new(DVec3::new(0.0, 0.0, -Z0), D, RHO));
    }
    p.angular_velocity[0] = w;
    let g = E / (2.0 * (1.0 + NU));
    let params = Params {
        dt: DT,
        gravity: DVec3::ZERO,
        gamma_n: 0.0,
        skin: 1e-3,
        friction: Some(Friction {
            mu,
            gamma_t: 0.0,
            tangential: vec![Tangential::Mindlin {
                compliance: (2.0 - NU) / g,
            }],
            rolling: None,
        }),
        ..Params::default()
    };
    // LAMMPS's wall is of the sphere's material (`hertz/material` mixes it with itself).
    let walls = if pair {
        vec![]
    } else {
        vec![Wall {
            material: Some((0, DQuat::IDENTITY)),
            ..Wall::floor(0.0)
        }]
    };
    let bx = SimBox {
        lo: DVec3::splat(-0.1),
        hi: DVec3::splat(0.1),
        periodic: [false; 3],
    };
    let steel = MaterialModel::Isotropic {
        e_star: E / (1.0 - NU * NU),
    };
    let mut world = World::new(p, vec![steel], walls, bx, params).unwrap();
    world.run(STEPS).unwrap();
    let p = world.particles();
    (0..p.len())
        .map(|i| (p.velocity[i], p.angular_velocity[i]))
        .collect()
}

#[test]
fn oblique_impacts_match_lammps() {
    let Some(s) = setup() else { return };
    let dir = std::env::temp_dir().join(format!("aniso-dem-oblique-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("lammps/tests/in.oblique");
    let mu = 0.3;
    let r = 0.5 * D;
    let mut worst = 0.0f64;
    let mut cases = 0;
    for pair in [false, true] {
        for (degrees, backspin) in [
            (5.0, 0.0),
            (10.0, 0.0),
            (20.0, 0.0),
            (30.0, 0.0),
            (45.0, 0.0),
            (60.0, 0.0),
            (80.0, 0.0),
            (30.0, -100.0),
        ] {
            let theta = f64::to_radians(degrees);
            let v = DVec3::new(theta.sin(), 0.0, -theta.cos());
            let w = DVec3::new(0.0, backspin, 0.0);
            let tag = format!(
                "{}-{degrees}-{backspin}",
                if pair { "pair" } else { "wall" }
            );
            let out = dir.join(format!("{tag}.dump"));
            s.run(
                &input,
                1,
                &dir,
                &[
                    ("target", if pair { "pair" } else { "wall" }.to_string()),
                    ("vx", format!("{:.17e}", v.x)),
                    ("vz", format!("{:.17e}", v.z)),
                    ("wy", format!("{backspin:.17e}")),
                    ("mu", format!("{mu}")),
                    ("steps", STEPS.to_string()),
                    ("out", out.display().to_string()),
                ],
                &tag,
            );
            let frame = &read_frames(&out)[0];
            let lv = frame.vec3(["vx", "vy", "vz"]);
            let lw = frame.vec3(["omegax", "omegay", "omegaz"]);
            let ours = dem_impact(pair, v, w, mu);
            for (k, (dv, dw)) in ours.iter().enumerate() {
                let ev = (*dv - lv[k]).length();
                let ew = (*dw - lw[k]).length() * r;
                worst = worst.max(ev).max(ew);
                assert!(
                    ev <= 1e-12 && ew <= 1e-12,
                    "{tag}, sphere {}: dem-core v {dv} ω {dw}, LAMMPS v {} ω {}",
                    k + 1,
                    lv[k],
                    lw[k]
                );
            }
            // The impact happened: the first sphere's normal velocity changed sign or was passed
            // on.
            assert!(ours[0].0.z > -0.1 * theta.cos(), "{tag}: {:?}", ours[0]);
            cases += 1;
        }
    }
    eprintln!("{cases} impacts: worst difference {worst:e} m/s (velocities and r ω)");
    std::fs::remove_dir_all(&dir).ok();
}

/// Gross sliding on the wall at 80° (tan θ = 5.7 > 7μ/2 (1 + e) = 2.1): the friction impulse is μ
/// times the normal one at every instant, so Δv_x = −μ Δv_z and, the wall's lever arm being r,
/// I Δω_y = μ m Δv_z r, both exactly.
#[test]
fn gross_sliding_follows_the_impulse_ratio() {
    let mu = 0.3;
    let theta = f64::to_radians(80.0);
    let v = DVec3::new(theta.sin(), 0.0, -theta.cos());
    let out = dem_impact(false, v, DVec3::ZERO, mu)[0];
    let dvz = out.0.z - v.z;
    let dvx = out.0.x - v.x;
    let rel = (dvx + mu * dvz).abs() / (mu * dvz);
    assert!(
        rel < 1e-12,
        "Δv_x {dvx} against −μ Δv_z {}: {rel:e}",
        -mu * dvz
    );
    let r = 0.5 * D;
    let m = RHO * std::f64::consts::PI * D.powi(3) / 6.0;
    let spin = out.1.y * 0.4 * m * r * r;
    let expect = mu * m * dvz * r;
    let rel = (spin - expect).abs() / expect;
    assert!(
        rel < 1e-12,
        "I ω = {spin} against μ m Δv_z r = {expect}: {rel:e}"
    );
}

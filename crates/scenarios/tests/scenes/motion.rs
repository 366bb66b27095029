//! Moving walls and periodic axes as a scene gives them, against kinematics: a sphere at rest hit
//! by a wall moving at v leaves at 2v (an elastic impact seen from the wall's frame); hit by an
//! oscillating wall, at twice the wall's velocity at the moment of contact; and a sphere crossing
//! a periodic z boundary comes back in at the other side.

use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "aniso-dem-scene-motion-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `scene` (with one steel sphere of d = 0.01 m at `z` m, velocity `vz` m/s, in the box
/// [0, 0.1]³) in `dir`; returns the final z, vz and time.
fn run(dir: &Path, z: f64, vz: f64, scene: &str) -> (f64, f64, f64) {
    std::fs::write(
        dir.join("one.data"),
        format!(
            "one sphere\n\n1 atoms\n1 atom types\n\n0 0.1 xlo xhi\n0 0.1 ylo yhi\n0 0.1 zlo zhi\n\n\
             Atoms # sphere\n\n1 1 0.01 7850 0.05 0.05 {z:e}\n\nVelocities\n\n1 0 0 {vz:e}\n"
        ),
    )
    .unwrap();
    let path = dir.join("scene.toml");
    std::fs::write(
        &path,
        format!(
            "[particles]\ndata = \"one.data\"\n[[material]]\ntype = 1\nname = \"steel\"\n{scene}\n\
             [output]\nvtk = false\n"
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let r = Command::new(env!("CARGO_BIN_EXE_dem"))
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let d =
        dem_core::lammps::parse(&std::fs::read_to_string(out.join("final.data")).unwrap()).unwrap();
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    (
        d.position[0].z,
        d.velocity[0].z,
        s["final_time_s"].as_f64().unwrap(),
    )
}

/// A floor moving up at 0.1 m/s meets a sphere at rest 0.5 mm above it after 5 ms, without
/// gravity or damping: the sphere leaves at 0.2 m/s, and is where a sphere leaving the wall at
/// the moment of contact would be (to the contact's duration times the speed).
#[test]
fn a_wall_moving_at_v_throws_a_sphere_at_rest_at_2v() {
    let dir = tmp("velocity");
    let (z, vz, t) = run(
        &dir,
        0.0055,
        0.0,
        "[[wall]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nvelocity = [0.0, 0.0, 0.1]\n\
         [run]\ndt = \"auto\"\nsteps = 12000\ngravity = [0.0, 0.0, 0.0]",
    );
    assert!(
        t > 0.0051,
        "the run ends at {t} s, before the impact is over"
    );
    assert!((vz - 0.2).abs() < 1e-3 * 0.2, "leaves at {vz} m/s");
    let expected = 0.0055 + 0.2 * (t - 0.005);
    assert!(
        (z - expected).abs() < 0.2 * 1e-4,
        "at {z} m, expected about {expected} m"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A floor oscillating as A sin(2π f t), A = 1 mm, f = 10 Hz, reaches a sphere 0.5 mm above it
/// at 2π f t = π/6, moving at 2π f A cos(π/6): the sphere leaves at twice that (to 1%: the
/// wall's speed changes little during the contact).
#[test]
fn an_oscillating_wall_throws_a_sphere_at_twice_its_speed_at_contact() {
    let dir = tmp("oscillate");
    let (_, vz, t) = run(
        &dir,
        0.0055,
        0.0,
        "[[wall]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n\
         oscillate = { amplitude = [0.0, 0.0, 0.001], frequency = 10.0 }\n\
         [run]\ndt = \"auto\"\nsteps = 25000\ngravity = [0.0, 0.0, 0.0]",
    );
    let omega = 2.0 * std::f64::consts::PI * 10.0;
    let contact = (std::f64::consts::PI / 6.0) / omega;
    assert!(
        t > contact + 1e-3,
        "the run ends at {t} s, before the impact is over"
    );
    // thermo.csv's last row has the floor where A sin(2π f t) puts it.
    let thermo = std::fs::read_to_string(dir.join("out/thermo.csv")).unwrap();
    let header: Vec<&str> = thermo.lines().next().unwrap().split(',').collect();
    let last: Vec<&str> = thermo.lines().last().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|&h| h == name).unwrap();
    let floor_z: f64 = last[col("wall1_z_m")].parse().unwrap();
    assert_eq!(last[col("time_s")].parse::<f64>().unwrap(), t);
    assert!(
        (floor_z - 0.001 * (omega * t).sin()).abs() < 1e-15,
        "floor at {floor_z} m"
    );
    let expected = 2.0 * omega * 0.001 * (std::f64::consts::PI / 6.0).cos();
    assert!(
        (vz - expected).abs() < 0.01 * expected,
        "leaves at {vz} m/s, expected {expected}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// With z periodic (no walls, no gravity), a sphere moving up at 1 m/s from z = 0.05 m is, at
/// time t, at 0.05 + t wrapped into [0, 0.1).
#[test]
fn a_sphere_crossing_a_periodic_z_boundary_comes_back_in() {
    let dir = tmp("periodic");
    let (z, vz, t) = run(
        &dir,
        0.05,
        1.0,
        "[box]\nperiodic = [true, true, true]\n[run]\ndt = \"auto\"\nsteps = 60000\n\
         gravity = [0.0, 0.0, 0.0]",
    );
    assert!(
        t > 0.05,
        "the run ends at {t} s, before the sphere crosses z = 0.1 m"
    );
    assert_eq!(vz, 1.0);
    let expected = (0.05 + t).rem_euclid(0.1);
    assert!(
        (0.0..0.1).contains(&z) && (z - expected).abs() < 1e-9,
        "at {z} m, expected {expected}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

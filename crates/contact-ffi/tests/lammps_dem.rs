//! LAMMPS with pair style `aniso/hertz` against dem-core, the engine the law was built in:
//!
//! - a dense packing (`lammps/tests/pack2k.data.gz`: the 2134 spheres of the benchmark packing
//!   below z = 4.5 cm, periodic in x and y, on a rigid floor, with gravity, damping and their
//!   velocities) as zirconia grains in random orientations: each atom's step-0 force on 1, 2 and
//!   4 MPI ranks against dem-core's;
//! - the same packing after 1000 steps on 2 ranks: LAMMPS integrates with velocity Verlet,
//!   dem-core with the semi-implicit Euler step of App. H. The two are one method started
//!   differently: with F(x, v) the force, dem-core steps
//!   v₁ = v₀ + Δt F(x₀, v₀)/m, x₁ = x₀ + Δt v₁, …, and LAMMPS
//!   v_½ = v₀ + Δt/2 F(x₀, v₀)/m, x₁ = x₀ + Δt v_½, F₁ = F(x₁, v_½), v_{3/2} = v_½ + Δt F₁/m, …;
//!   so dem-core's (xₙ, vₙ) are LAMMPS's (xₙ, vₙ₋½) once dem-core starts from the v₀ᴰ with
//!   v₀ᴰ + Δt F(x₀, v₀ᴰ)/m = v₀ + Δt/2 F(x₀, v₀)/m (found by fixed-point iteration), and LAMMPS's
//!   dumped vₙ is vₙ₋½ + Δt/2 Fₙ/m. Started so, the trajectories must agree to rounding; started
//!   from the same v₀ they differ by the integrators' difference, which the test measures too;
//! - the zirconia pyramid of §6.2, arrangement (b): the floor reactions under the 100 base
//!   spheres once settled, against `scenarios::pyramid::run`.
//!
//! Runs only when the plugin was built (`ANISO_DEM_LAMMPS_PLUGIN`, as tests/lammps.rs).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use contact_table::{Law, Material, ModulusTable, TableStore};
use dem_core::{MaterialModel, Params, Particles, SimBox, Sphere, Wall, World};
use glam::{DQuat, DVec3};
use scenarios::pyramid::{self, Arrangement, PyramidConfig};

mod lammps_support;
use lammps_support::{read_frames, setup, Frame, Setup};

const DT: f64 = 1e-6;
const GAMMA: f64 = 10.0;

fn zirconia() -> Arc<ModulusTable> {
    Arc::new(
        TableStore::new()
            .load_existing(&Material::builtin("zirconia").unwrap(), Law::Truncated)
            .unwrap()
            .0,
    )
}

fn tests_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("lammps/tests")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("aniso-dem-lammps-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `pack2k.data.gz` unpacked into `dir`.
fn packing_data(dir: &Path) -> PathBuf {
    let gz = tests_dir().join("pack2k.data.gz");
    let out = std::process::Command::new("gzip")
        .arg("-dc")
        .arg(&gz)
        .output()
        .expect("cannot run gzip");
    assert!(out.status.success(), "gzip -dc {gz:?} failed");
    let path = dir.join("pack2k.data");
    std::fs::write(&path, out.stdout).unwrap();
    path
}

/// Runs `in.dem_packing` for `steps` steps on `ranks` ranks; its frames (step 0, then every 1000).
fn lammps_packing(s: &Setup, dir: &Path, ranks: usize, steps: u64, tag: &str) -> Vec<Frame> {
    let data = packing_data(dir);
    let dump = dir.join(format!("{tag}.dump"));
    s.run(
        &tests_dir().join("in.dem_packing"),
        ranks,
        dir,
        &[
            ("data", data.display().to_string()),
            ("dump", dump.display().to_string()),
            ("gamma", format!("{GAMMA}")),
            ("steps", steps.to_string()),
        ],
        tag,
    );
    read_frames(&dump)
}

/// The particles of a LAMMPS frame, with velocities `v`: positions, radii, masses and
/// quaternions as LAMMPS holds them (not renormalised), all of material 0.
fn particles_of(frame: &Frame, v: &[DVec3]) -> Particles {
    let x = frame.vec3(["x", "y", "z"]);
    let (radius, mass) = (frame.col("radius"), frame.col("mass"));
    let [qw, qx, qy, qz] = ["c_q[1]", "c_q[2]", "c_q[3]", "c_q[4]"].map(|c| frame.col(c));
    let mut p = Particles::default();
    for k in 0..x.len() {
        let mut s = Sphere::new(x[k], 2.0 * radius[k], 1000.0);
        s.velocity = v[k];
        p.push(s);
        p.mass[k] = mass[k];
        p.orientation[k] = DQuat::from_xyzw(qx[k], qy[k], qz[k], qw[k]);
    }
    p
}

/// dem-core's world of the packing: the box of `pack2k.data`, periodic in x and y, a rigid
/// floor, gravity, γ_n, and lookups at every step (`refresh`: the modulus reuse's angle).
fn packing_world(p: Particles, table: &Arc<ModulusTable>, refresh: f64) -> World {
    let bx = SimBox {
        lo: DVec3::ZERO,
        hi: DVec3::new(0.2, 0.2, 0.3193000000000001),
        periodic: [true, true, false],
    };
    let params = Params {
        dt: DT,
        gravity: DVec3::new(0.0, 0.0, -9.81),
        gamma_n: GAMMA,
        skin: 0.001,
        modulus_refresh_angle: refresh,
        ..Params::default()
    };
    World::new(
        p,
        vec![MaterialModel::Table(table.clone())],
        vec![Wall::floor(0.0)],
        bx,
        params,
    )
    .unwrap()
}

/// The largest |a − b| over atoms, with minimum-image differences along x and y (period 0.2 m).
fn worst_difference(a: &[DVec3], b: &[DVec3], periodic: bool) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| {
            let mut d = *a - *b;
            if periodic {
                for c in [0, 1] {
                    d[c] -= 0.2 * (d[c] / 0.2).round();
                }
            }
            d.length()
        })
        .fold(0.0, f64::max)
}

/// A bound on the difference two correct evaluations of an atom's force may have: 1e-12 of
/// `sums` (Σ_j |F_ij| + m g) for the arithmetic of the law, plus the force's sensitivity to the
/// rounding of the overlap, Σ_j k_ij ε_ij. The overlap δ = r₁ + r₂ − |x₂ − x₁| of a light
/// contact is a small difference of large numbers. x₂ − x₁ is exact for neighbours (Sterbenz),
/// but |x₂ − x₁| rounds by up to an ulp of the distance in each engine, and across a periodic
/// boundary LAMMPS's ghost is at x + L, rounded to half an ulp of 0.4 m: so
/// ε_ij = 2 ulp(|x₂ − x₁|), plus ulp(0.4 m) across the boundary. For δ = 1e-9 m that is 4e-9 of
/// δ (1e-10 away from the boundary). k_ij ≤ 2 E*_max √(R* δ_ij) is the Hertz stiffness with the
/// largest composite modulus.
fn rounding_bounds(frame: &Frame, table: &ModulusTable, sums: &[f64]) -> Vec<f64> {
    let x = frame.vec3(["x", "y", "z"]);
    let r = frame.col("radius");
    let e_max = 0.5 * table.max_value();
    let ulp = |v: f64| v * f64::EPSILON;
    // Σ_j k_ij ε_ij per atom (N)
    let mut stiffness = vec![0.0; x.len()];
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            let mut d = x[j] - x[i];
            let mut crossing = false;
            for c in [0, 1] {
                let shift = (d[c] / 0.2).round();
                crossing |= shift != 0.0;
                d[c] -= 0.2 * shift;
            }
            let delta = r[i] + r[j] - d.length();
            if delta > 0.0 {
                let eps = 2.0 * ulp(d.length()) + if crossing { ulp(0.4) } else { 0.0 };
                let k = 2.0 * e_max * (r[i] * r[j] / (r[i] + r[j]) * delta).sqrt() * eps;
                stiffness[i] += k;
                stiffness[j] += k;
            }
        }
        // the floor: δ = r − z, rounded to an ulp of r
        if x[i].z < r[i] {
            stiffness[i] += 2.0 * e_max * (r[i] * (r[i] - x[i].z)).sqrt() * ulp(r[i]);
        }
    }
    sums.iter()
        .zip(stiffness)
        .map(|(s, k)| 1e-12 * s + k)
        .collect()
}

/// Each atom's step-0 force (pairs, floor, gravity) in LAMMPS on 1, 2 and 4 ranks against
/// dem-core's with lookups at every step: within 1e-10 of the atom's Σ_j |F_ij| + m g (the
/// issue's bar) and within the rounding bound of [`rounding_bounds`]. dem-core's default modulus reuse
/// differs from its lookups by less than its documented bound, 1.6e-7 (`Params`).
#[test]
fn packing_forces_match_dem_core_on_1_2_and_4_ranks() {
    let Some(s) = setup() else { return };
    let dir = scratch("dem-packing");
    let table = zirconia();
    for ranks in [1, 2, 4] {
        let tag = format!("packing-np{ranks}");
        let frames = lammps_packing(&s, &dir, ranks, 0, &tag);
        let f0 = &frames[0];
        let v0 = f0.vec3(["vx", "vy", "vz"]);
        let lammps = f0.vec3(["fx", "fy", "fz"]);
        let exact = packing_world(particles_of(f0, &v0), &table, 0.0);
        let reuse = packing_world(
            particles_of(f0, &v0),
            &table,
            dem_core::DEFAULT_REFRESH_ANGLE,
        );
        // Σ_j |F_ij| + m g: the magnitudes of every force on the atom (some are rattlers, held
        // by no contact).
        let sums: Vec<f64> = exact
            .contact_force_sum()
            .iter()
            .zip(f0.col("mass"))
            .map(|(s, m)| s + m * 9.81)
            .collect();
        let sums = &sums[..];
        let bounds = rounding_bounds(f0, &table, sums);
        let (mut worst_sum, mut worst_bound, mut worst_reuse) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..lammps.len() {
            let d = (lammps[k] - exact.force()[k]).length();
            let dr = (reuse.force()[k] - exact.force()[k]).length();
            worst_sum = worst_sum.max(d / sums[k]);
            worst_bound = worst_bound.max(d / bounds[k]);
            worst_reuse = worst_reuse.max(dr / sums[k]);
            assert!(
                d <= 1e-10 * sums[k] && d <= bounds[k],
                "{tag}: atom {}: LAMMPS {} against dem-core {}: {:e} of Σ|F_ij|, {:e} of the \
                 rounding bound",
                k + 1,
                lammps[k],
                exact.force()[k],
                d / sums[k],
                d / bounds[k]
            );
        }
        assert!(worst_reuse <= 1.6e-7, "{tag}: reuse {worst_reuse:e}");
        eprintln!(
            "{tag}: {} atoms, {} contact pairs: worst |ΔF|/Σ|F_ij| {worst_sum:e}, {worst_bound:.3} \
             of the rounding bound; dem-core's default reuse against lookups {worst_reuse:e}",
            lammps.len(),
            exact.contact_pairs()
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The packing's trajectory over 1000 steps on 2 ranks: dem-core started at the v₀ᴰ that makes
/// its semi-implicit Euler steps LAMMPS's velocity Verlet steps (module documentation) against
/// LAMMPS, and dem-core started at LAMMPS's v₀ (the integrators' difference).
#[test]
fn trajectories_match_dem_core_after_1000_steps() {
    let Some(s) = setup() else { return };
    let dir = scratch("dem-trajectory");
    let table = zirconia();
    let steps = 1000;
    let frames = lammps_packing(&s, &dir, 2, steps, "trajectory");
    assert_eq!(frames.len(), 2, "frames at steps 0 and {steps}");
    let (f0, f1) = (&frames[0], &frames[1]);
    assert_eq!(f1.step, steps);
    let mass = f0.col("mass");
    let v0 = f0.vec3(["vx", "vy", "vz"]);
    let a0: Vec<DVec3> = f0
        .vec3(["fx", "fy", "fz"])
        .iter()
        .zip(mass)
        .map(|(f, m)| *f / *m)
        .collect();
    // LAMMPS's first half-step velocity, which dem-core's first step must reach.
    let target: Vec<DVec3> = (0..v0.len()).map(|k| v0[k] + 0.5 * DT * a0[k]).collect();
    let mut vd = v0.clone();
    let mut change = f64::INFINITY;
    for _ in 0..20 {
        let w = packing_world(particles_of(f0, &vd), &table, 0.0);
        let next: Vec<DVec3> = (0..vd.len())
            .map(|k| target[k] - DT * w.force()[k] / mass[k])
            .collect();
        change = worst_difference(&next, &vd, false);
        vd = next;
        if change == 0.0 {
            break;
        }
    }
    assert!(
        change <= 1e-18,
        "the start did not converge: {change:e} m/s"
    );

    let x1 = f1.vec3(["x", "y", "z"]);
    let v1 = f1.vec3(["vx", "vy", "vz"]);
    let a1: Vec<DVec3> = f1
        .vec3(["fx", "fy", "fz"])
        .iter()
        .zip(f1.col("mass"))
        .map(|(f, m)| *f / *m)
        .collect();
    // LAMMPS's half-step velocity before step `steps`, dem-core's velocity there.
    let v_half: Vec<DVec3> = (0..v1.len()).map(|k| v1[k] - 0.5 * DT * a1[k]).collect();
    let speed = v_half.iter().map(|v| v.length()).fold(0.0, f64::max);
    let travelled = worst_difference(&x1, &f0.vec3(["x", "y", "z"]), true);

    let mut same = packing_world(particles_of(f0, &vd), &table, 0.0);
    same.run(steps).unwrap();
    let dx_same = worst_difference(&same.particles().position, &x1, true);
    let dv_same = worst_difference(&same.particles().velocity, &v_half, false);

    let mut plain = packing_world(particles_of(f0, &v0), &table, 0.0);
    plain.run(steps).unwrap();
    let dx_plain = worst_difference(&plain.particles().position, &x1, true);
    let dv_plain = worst_difference(&plain.particles().velocity, &v_half, false);
    // Rounding: a few ulps of the box length per step, accumulated over the steps.
    let rounding = steps as f64 * 8.0 * 0.2 * f64::EPSILON;
    assert!(
        dx_same <= rounding && dv_same <= 1e-7 * speed,
        "started as LAMMPS, dem-core is {dx_same:e} m (allowed {rounding:e}) and {dv_same:e} m/s \
         (allowed {:e}) away after {steps} steps",
        1e-7 * speed
    );
    // Started at the same v₀, the difference is the integrators': Δt/2 |a₀| of velocity at the
    // start, which must show (else the comparison above could not tell the two starts apart).
    assert!(
        dx_plain >= 1e3 * dx_same.max(1e-15),
        "started at LAMMPS's v₀, dem-core is only {dx_plain:e} m away"
    );
    eprintln!(
        "{steps} steps, {} atoms: largest displacement {travelled:e} m, largest speed {speed:e} \
         m/s; dem-core started as LAMMPS: |Δx| ≤ {dx_same:e} m, |Δv| ≤ {dv_same:e} m/s; started \
         at LAMMPS's v₀: |Δx| ≤ {dx_plain:e} m, |Δv| ≤ {dv_plain:e} m/s",
        x1.len()
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The zirconia pyramid (b) of §6.2 settled in LAMMPS on 2 ranks (`lammps/tests/in.pyramid`: the sites,
/// orientation 2 for every sphere, the floor and four side walls, γ_n = 200 N s/m, for as many
/// steps as `scenarios::pyramid::run` took to settle): each base sphere's floor reaction (the
/// fix's per-atom force) within 1e-6 of dem-core's, once both have settled (LAMMPS's largest net
/// force below 1e-6 weights).
#[test]
fn pyramid_b_floor_reactions_match_dem_core() {
    let Some(s) = setup() else { return };
    let dir = scratch("dem-pyramid");
    let table = zirconia();
    let cfg = PyramidConfig::default();
    let pole = scenarios::orientation::band_pole(&table);
    let (result, _) =
        pyramid::run(&cfg, table.clone(), Arrangement::B, pole, &|_| ()).expect("pyramid (b)");
    assert!(result.settled, "dem-core's pyramid did not settle");

    let sites = pyramid::sites(&cfg);
    let qs = pyramid::orientations(&sites, Arrangement::B, pole);
    let mut data = format!(
        "LAMMPS data file: the zirconia pyramid (b)\n\n{} atoms\n1 atom types\n\n0 0.1 xlo xhi\n\
         0 0.1 ylo yhi\n0 0.1 zlo zhi\n\nAtoms # bpm/sphere\n\n",
        sites.len()
    );
    let mut quats = String::new();
    for (k, (site, q)) in sites.iter().zip(&qs).enumerate() {
        let p = site.position;
        data += &format!(
            "{} 0 1 {:e} {:e} {:.17e} {:.17e} {:.17e}\n",
            k + 1,
            cfg.diameter,
            cfg.density,
            p.x,
            p.y,
            p.z
        );
        // `set atom ... quat` takes a unit axis and the angle in degrees.
        let (axis, angle) = q.to_axis_angle();
        quats += &format!(
            "set atom {} quat {:.17e} {:.17e} {:.17e} {:.17e}\n",
            k + 1,
            axis.x,
            axis.y,
            axis.z,
            angle.to_degrees()
        );
    }
    std::fs::write(dir.join("pyramid.data"), data).unwrap();
    std::fs::write(dir.join("pyramid.quat"), quats).unwrap();
    let dump = dir.join("pyramid.dump");
    s.run(
        &tests_dir().join("in.pyramid"),
        2,
        &dir,
        &[
            ("data", dir.join("pyramid.data").display().to_string()),
            (
                "orientations",
                dir.join("pyramid.quat").display().to_string(),
            ),
            ("dump", dump.display().to_string()),
            ("steps", result.steps.to_string()),
        ],
        "pyramid",
    );
    let frames = read_frames(&dump);
    let last = frames.last().unwrap();
    assert_eq!(last.step, result.steps);
    let mass = last.col("mass");
    let mg = mass[0] * 9.81;
    let net = last.vec3(["fx", "fy", "fz"]);
    let unsettled = net.iter().map(|f| f.length() / mg).fold(0.0, f64::max);
    let floor = last.col("f_floor");
    let mut worst = 0.0f64;
    for (k, b) in result.base.iter().enumerate() {
        let lammps = floor[k] / mg;
        let rel = (lammps - b.fz_over_mg).abs() / b.fz_over_mg;
        worst = worst.max(rel);
        assert!(
            rel <= 1e-6,
            "base sphere ({}, {}): LAMMPS {lammps} mg, dem-core {} mg: {rel:e} relative",
            b.ix,
            b.iy,
            b.fz_over_mg
        );
    }
    // Spheres off the floor get no reaction.
    assert!(floor[result.base.len()..].iter().all(|f| *f == 0.0));
    assert!(
        unsettled < 1e-6,
        "LAMMPS's pyramid has not settled: net force {unsettled:e} weights"
    );
    eprintln!(
        "pyramid (b), {} steps: {} base spheres, floor reactions {:.4}–{:.4} mg, worst relative \
         difference {worst:e}; LAMMPS's largest net force {unsettled:e} mg",
        result.steps,
        result.base.len(),
        result
            .base
            .iter()
            .map(|b| b.fz_over_mg)
            .fold(f64::INFINITY, f64::min),
        result.base.iter().map(|b| b.fz_over_mg).fold(0.0, f64::max),
    );
    std::fs::remove_dir_all(&dir).ok();
}

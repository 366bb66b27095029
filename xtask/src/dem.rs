//! DEM commands: `cargo xtask impact` (Chung & Ooi 2011 tests 1–2: two equal spheres head-on, or a
//! sphere on a rigid wall) and `cargo xtask bench-dem` (the DEM benchmark scene, settled
//! monodisperse spheres on a floor, periodic in x and y, from a LAMMPS data file). Both print JSON.

use std::time::Instant;

use aniso_elastic::Material;
use anyhow::{bail, Context, Result};
use contact_table::random::XorShift64;
use dem_core::{DemError, Params, Particles, SimBox, Sphere, Wall, World};
use glam::{DQuat, DVec3};
use serde_json::json;

use crate::contact::parse_vec3;

pub use scenarios::material_model;

#[derive(clap::Args)]
pub struct ImpactArgs {
    /// Built-in material name or material TOML file.
    #[arg(long)]
    material: String,
    /// Sphere radius (m).
    #[arg(long)]
    radius: f64,
    /// Speed of each sphere (m/s): they meet at ±V (Chung & Ooi 2011), or one sphere hits the wall at V.
    #[arg(long)]
    speed: f64,
    /// One sphere against a rigid wall instead of two spheres.
    #[arg(long)]
    wall: bool,
    /// Normal damping γ_n (N s/m).
    #[arg(long, default_value_t = 0.0)]
    gamma_n: f64,
    /// Contact normal in the crystal frame, "x,y,z" (both spheres share the orientation).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, default_value = "0,0,1")]
    normal: [f64; 3],
    /// Density (kg/m³) if the material file has none.
    #[arg(long)]
    density: Option<f64>,
    /// Print JSON (the only output format).
    #[arg(long)]
    json: bool,
}

pub fn impact(a: ImpactArgs) -> Result<std::process::ExitCode> {
    let m = Material::resolve(&a.material)?;
    let rho = a
        .density
        .or(m.density_kg_m3)
        .context("the material has no density: give --density")?;
    if !(a.radius > 0.0 && a.speed > 0.0 && a.gamma_n >= 0.0) {
        bail!("--radius and --speed must be positive and --gamma-n non-negative");
    }
    let model = material_model(&m)?;
    let n_crystal = aniso_elastic::green::unit(DVec3::from_array(a.normal))?;
    // The global contact normal is +x between the spheres (from sphere 0 to 1), −z towards the
    // wall; the orientation maps the crystal direction `normal` onto it.
    let global = if a.wall { -DVec3::Z } else { DVec3::X };
    let q = DQuat::from_rotation_arc(n_crystal, global);
    let r = a.radius;
    let gap = 1e-6 * r;
    let mut p = Particles::default();
    if a.wall {
        let mut s = Sphere::new(DVec3::new(0.0, 0.0, r + gap), 2.0 * r, rho);
        s.velocity = DVec3::new(0.0, 0.0, -a.speed);
        s.orientation = q;
        p.push(s);
    } else {
        for sign in [-1.0, 1.0] {
            let mut s = Sphere::new(DVec3::new(sign * (r + 0.5 * gap), 0.0, 0.0), 2.0 * r, rho);
            s.velocity = DVec3::new(-sign * a.speed, 0.0, 0.0);
            s.orientation = q;
            p.push(s);
        }
    }
    let mass = p.mass[0];
    // Step: 1/2000 of the Hertz duration estimate with the largest modulus.
    let e_body = model.max_modulus();
    let (m_eff, r_eff, e_eff, v) = if a.wall {
        (mass, r, e_body, a.speed)
    } else {
        (0.5 * mass, 0.5 * r, 0.5 * e_body, 2.0 * a.speed)
    };
    let tc = 2.8683 * (m_eff * m_eff / (r_eff * e_eff * e_eff * v)).powf(0.2);
    let dt = tc / 2000.0;
    let bx = SimBox {
        lo: DVec3::splat(-10.0 * r),
        hi: DVec3::splat(10.0 * r),
        periodic: [false; 3],
    };
    let params = Params {
        dt,
        gravity: DVec3::ZERO,
        gamma_n: a.gamma_n,
        skin: 0.1 * r,
        ..Params::default()
    };
    let walls = if a.wall {
        vec![Wall::floor(0.0)]
    } else {
        vec![]
    };
    // The step is also kept within the engine's stability estimate, which strong damping
    // lowers below the Hertz duration's 1/2000 (World::stable_time_step).
    let mut w = World::new(
        p,
        vec![model],
        walls,
        bx,
        Params {
            allow_unstable_dt: true,
            ..params.clone()
        },
    )?;
    let dt = dt.min(w.stable_time_step());
    w.set_params(Params { dt, ..params })?;
    let e0 = w.kinetic_energy();
    let (mut start, mut end) = (None, None);
    let (mut max_f, mut max_d, mut worst_e) = (0.0_f64, 0.0_f64, 0.0_f64);
    while w.step() < 1_000_000 {
        w.advance()?;
        let (d, _) = w.max_overlap();
        if d > 0.0 {
            start.get_or_insert(w.time());
            max_d = max_d.max(d);
            max_f = max_f.max(w.contact_force_sum()[0]);
            if a.gamma_n == 0.0 {
                worst_e = worst_e.max(((w.kinetic_energy() + w.elastic_energy() - e0) / e0).abs());
            }
        } else if start.is_some() {
            end = Some(w.time());
            break;
        }
    }
    let end = end.with_context(|| {
        let hint = if a.gamma_n > 0.0 {
            format!(
                " (with γ_n = {} N s/m the contact may be overdamped: the spheres then part ever \
                 more slowly and the restitution tends to 0)",
                a.gamma_n
            )
        } else {
            String::new()
        };
        format!("the spheres did not part within 10⁶ steps{hint}")
    })?;
    let v_after = if a.wall {
        w.particles().velocity[0].z
    } else {
        w.particles().velocity[1].x - w.particles().velocity[0].x
    };
    let restitution = v_after / v;
    let energy_error = if a.gamma_n == 0.0 {
        ((w.kinetic_energy() - e0) / e0).abs()
    } else {
        f64::NAN
    };
    let out = json!({
        "contact_duration_s": end - start.unwrap(),
        "hertz_duration_estimate_s": tc,
        "max_force_n": max_f,
        "max_overlap_m": max_d,
        "restitution": restitution,
        "energy_error_rel": if energy_error.is_nan() { serde_json::Value::Null } else { json!(energy_error) },
        "energy_error_during_contact_rel": if a.gamma_n == 0.0 { json!(worst_e) } else { serde_json::Value::Null },
        "steps": w.step(),
        "dt_s": dt,
    });
    println!("{out}");
    Ok(std::process::ExitCode::SUCCESS)
}

#[derive(clap::Args)]
pub struct BenchArgs {
    /// LAMMPS data file (atom_style sphere), optionally gzipped is NOT supported: gunzip first.
    #[arg(long)]
    data: std::path::PathBuf,
    /// Timed steps (after 200 warm-up steps, as in in.bench).
    #[arg(long)]
    steps: u64,
    /// Threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// isotropic (E = 200 GPa, ν = 0.3) or anisotropic (zirconia, random orientations).
    #[arg(long, default_value = "isotropic")]
    law: String,
    /// Keep the file's particle order instead of sorting particles spatially.
    #[arg(long = "no-spatial-sort", action = clap::ArgAction::SetFalse)]
    spatial_sort: bool,
    /// Reuse a pair's modulus to first order while its normal turns less than this (rad, at most
    /// 0.1; relative error ≤ 1.6e-7 for zirconia at the default, see `Params::modulus_refresh_angle`
    /// and docs/dem.md); 0 = look up every step (where many normals keep turning past the angle
    /// the world does that on its own for a while; see --no-reuse-fallback).
    #[arg(long, default_value_t = dem_core::DEFAULT_REFRESH_ANGLE)]
    refresh_angle: f64,
    /// Keep the modulus reuse on even where most normals turn past the refresh angle every step
    /// (`Params::modulus_reuse_fallback = false`; by default it steps aside there, docs/dem.md).
    #[arg(long = "no-reuse-fallback", action = clap::ArgAction::SetFalse)]
    reuse_fallback: bool,
    /// Verlet skin (m); in.bench's `neighbor 0.001` by default. The trajectory does not depend on
    /// it (test `trajectory_does_not_depend_on_the_list`); only the speed does.
    #[arg(long, default_value_t = 1e-3)]
    skin: f64,
    /// Time step (s); in.bench's `timestep 1e-6` by default. Refused above the engine's
    /// stability estimate (`World::stable_time_step`), which the message names.
    #[arg(long, default_value_t = 1e-6)]
    dt: f64,
    /// Coulomb friction μ with tangential damping 10 N s/m (as γ_n): Mindlin's stiffness for
    /// the isotropic law (ν = 0.3), the crystal's tangential tensor for the anisotropic one
    /// (docs/dem.md, Friction). Absent: frictionless.
    #[arg(long)]
    friction: Option<f64>,
    /// With --friction and the anisotropic law: the crystal's tangential tensor (anisotropic)
    /// or Mindlin's scalar with zirconia's Voigt–Reuss–Hill G and ν (mindlin).
    #[arg(long, value_enum, default_value = "anisotropic", requires = "friction")]
    tangential: TangentialArg,
    #[arg(long)]
    json: bool,
}

/// The tangential stiffness of `bench-dem --friction` with the anisotropic law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TangentialArg {
    Anisotropic,
    Mindlin,
}

fn peak_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

pub fn bench(a: BenchArgs) -> Result<std::process::ExitCode> {
    let text = std::fs::read_to_string(&a.data)
        .with_context(|| format!("reading {}", a.data.display()))?;
    let data = dem_core::lammps::parse(&text)?;
    let (material, orient) = match a.law.as_str() {
        "isotropic" => (
            material_model(&Material::builtin("steel").expect("built-in"))?,
            false,
        ),
        "anisotropic" => (
            material_model(&Material::builtin("zirconia").expect("built-in"))?,
            true,
        ),
        other => bail!("unknown --law {other:?} (isotropic or anisotropic)"),
    };
    // Spatial order (cells of one diameter, z slowest, x fastest) so that contact partners are
    // near in memory; the file order is kept for the orientations' random draws.
    let dmax = data.diameter.iter().cloned().fold(0.0, f64::max);
    let key = |i: usize| {
        let c = (data.position[i] - data.lo) / dmax;
        ((c.z.max(0.0) as u64) << 40) | ((c.y.max(0.0) as u64) << 20) | (c.x.max(0.0) as u64)
    };
    let mut order: Vec<usize> = (0..data.id.len()).collect();
    if a.spatial_sort {
        order.sort_by_key(|&i| key(i));
    }
    let mut p = Particles::default();
    let mut rng = XorShift64::new(0x9e37_79b9_7f4a_7c15);
    let orientations: Vec<DQuat> = (0..data.id.len()).map(|_| rng.cube_quaternion()).collect();
    for &i in &order {
        let mut s = Sphere::new(data.position[i], data.diameter[i], data.density[i]);
        s.velocity = data.velocity[i];
        if orient {
            s.orientation = orientations[i];
        }
        p.push(s);
    }
    let bx = SimBox {
        lo: data.lo,
        hi: data.hi,
        periodic: [true, true, false],
    };
    let friction = match a.friction {
        None => None,
        Some(mu) => {
            let tangential = if orient && a.tangential == TangentialArg::Mindlin {
                let zr = Material::builtin("zirconia").expect("built-in");
                let (bulk, shear) = aniso_elastic::tangential::hill_moduli(&zr.stiffness);
                let nu = aniso_elastic::tangential::poisson_from_bulk_shear(bulk, shear);
                dem_core::Tangential::Mindlin {
                    compliance: (2.0 - nu) / shear,
                }
            } else if orient {
                let zr = Material::builtin("zirconia").expect("built-in");
                let table = contact_table::stick::ComplianceTable::generate(
                    &zr,
                    contact_table::Law::Truncated.default_grid(),
                    aniso_elastic::Quadrature::DEFAULT,
                )?;
                dem_core::Tangential::Anisotropic(std::sync::Arc::new(table))
            } else {
                let (e, nu) = (200e9, 0.3);
                dem_core::Tangential::Mindlin {
                    compliance: (2.0 - nu) / (e / (2.0 * (1.0 + nu))),
                }
            };
            Some(dem_core::Friction {
                mu,
                gamma_t: 10.0,
                tangential: vec![tangential],
                rolling: None,
            })
        }
    };
    let params = Params {
        dt: a.dt,
        gamma_n: 10.0,
        skin: a.skin,
        modulus_refresh_angle: a.refresh_angle,
        modulus_reuse_fallback: a.reuse_fallback,
        friction,
        ..Params::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0))
        .build()?;
    let n = p.len();
    // The file's atom id of each particle, for messages (particles are in spatial order).
    let ids: Vec<u64> = order.iter().map(|&i| data.id[i]).collect();
    let named = |e: DemError| match e {
        DemError::Diverged {
            step,
            particle,
            what,
        } => anyhow::anyhow!(
            "run stopped at step {step}: atom id {} of {}: {what}",
            ids[particle],
            a.data.display()
        ),
        DemError::InitialOverlap {
            a: i,
            b,
            fraction,
            limit,
            count,
            ..
        } => {
            let other = match b {
                Some(j) => format!("atoms {} and {}", ids[i], ids[j]),
                None => format!("atom {} and the floor z = 0", ids[i]),
            };
            let others = if count > 1 {
                format!(" (the worst of {count} contacts beyond it)")
            } else {
                String::new()
            };
            anyhow::anyhow!(
                "{}: {other} overlap by {:.1}% of the smaller radius, more than the {}% a run \
                 accepts{others}: the packing is not one this contact law can start from",
                a.data.display(),
                100.0 * fraction,
                100.0 * limit
            )
        }
        DemError::UnstableTimeStep { dt, limit } => anyhow::anyhow!(
            "--dt {dt:e} s exceeds the stability estimate {limit:e} s of {} (its stiffest \
             contact, with γ_n = 10 N s/m): give --dt below it",
            a.data.display()
        ),
        e => e.into(),
    };
    let result = pool.install(|| -> Result<serde_json::Value> {
        let mut w =
            World::new(p, vec![material], vec![Wall::floor(0.0)], bx, params).map_err(named)?;
        w.run(200).map_err(named)?;
        let builds0 = w.list_builds();
        // Contact pairs are sampled every 50 steps, outside the timed region.
        let mut wall = 0.0;
        let (mut pairs, mut samples) = (0usize, 0usize);
        let mut done = 0;
        while done < a.steps {
            let chunk = (a.steps - done).min(50);
            let start = Instant::now();
            w.run(chunk).map_err(named)?;
            wall += start.elapsed().as_secs_f64();
            done += chunk;
            pairs += w.contact_pairs();
            samples += 1;
        }
        Ok(json!({
            "particles": n,
            "steps": a.steps,
            "threads": rayon::current_num_threads(),
            "law": a.law,
            "modulus_refresh_angle_rad": a.refresh_angle,
            "modulus_reuse_fallback": a.reuse_fallback,
            "friction": a.friction,
            "tangential": a.friction.map(|_| a.tangential),
            "spatial_sort": a.spatial_sort,
            "mean_contact_pairs": pairs as f64 / samples as f64,
            "particle_steps_per_s": n as f64 * a.steps as f64 / wall,
            "wall_s": wall,
            "list_builds": w.list_builds() - builds0,
            "peak_rss_bytes": peak_rss_bytes(),
        }))
    })?;
    println!("{result}");
    Ok(std::process::ExitCode::SUCCESS)
}

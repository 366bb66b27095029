//! DEM speed against accuracy: the zirconia pyramid of §6.2 (arrangement (b), every sphere in
//! orientation 2) settled with the truncated-law table at several resolutions and
//! interpolations. Observable: the floor reaction under each base sphere; its error is
//! measured against a run with a fine reference table (cube map, cubic, 256 cells, whose own
//! interpolation error against the direct truncated law is measured and reported). Cost:
//! particle-steps per second of the settling run (wall clock, rayon's default thread pool).
//!
//! dem-core reads moduli only from tables, so the direct truncated law cannot drive a run; the
//! reference table stands in for it.

use std::sync::Arc;
use std::time::Instant;

use aniso_elastic::modulus::fibonacci_sphere;
use aniso_elastic::{Body, Material, Quadrature};
use anyhow::{ensure, Result};
use contact_table::{Grid, Interp, Law, ModulusTable};
use glam::DVec3;
use scenarios::pyramid::{self, Arrangement, PyramidConfig};

/// One table configuration's run.
#[derive(Clone, Debug, serde::Serialize)]
pub struct DemRun {
    pub table: String,
    pub nodes: usize,
    /// Largest and mean relative error of the table against the direct truncated law over 2000
    /// directions.
    pub table_max_rel_error: f64,
    pub table_mean_rel_error: f64,
    pub steps: u64,
    pub particles: usize,
    pub seconds: f64,
    pub particle_steps_per_s: f64,
    /// Relative error of the floor reactions against the reference run: mean over the base
    /// spheres of |F − F_ref|/F_ref, and the largest.
    pub mean_rel_error: f64,
    pub max_rel_error: f64,
    pub settled: bool,
    #[serde(skip)]
    pub base: Vec<f64>,
}

pub fn grid_name(g: Grid) -> String {
    match g {
        Grid::LatLong { n_alpha, n_beta } => format!("lat-long bilinear {n_alpha}x{n_beta}"),
        Grid::CubeMap { cells, interp } => format!(
            "cube {} {cells}",
            match interp {
                Interp::Bilinear => "bilinear",
                Interp::Cubic => "cubic",
            }
        ),
    }
}

/// The grids compared (both laws' defaults, cube cubic 48 and 64, among them) and the reference
/// grid.
pub fn grids(quick: bool) -> (Vec<Grid>, Grid) {
    let cube = |cells, interp| Grid::CubeMap { cells, interp };
    if quick {
        return (
            vec![
                Grid::LatLong {
                    n_alpha: 40,
                    n_beta: 20,
                },
                cube(16, Interp::Cubic),
                cube(48, Interp::Cubic),
                cube(64, Interp::Cubic),
            ],
            cube(128, Interp::Cubic),
        );
    }
    (
        vec![
            Grid::LatLong {
                n_alpha: 40,
                n_beta: 20,
            },
            Grid::LatLong {
                n_alpha: 100,
                n_beta: 50,
            },
            cube(64, Interp::Bilinear),
            cube(16, Interp::Cubic),
            cube(32, Interp::Cubic),
            cube(48, Interp::Cubic),
            cube(64, Interp::Cubic),
        ],
        cube(256, Interp::Cubic),
    )
}

fn table_error(table: &ModulusTable, body: &Body) -> Result<(f64, f64)> {
    let dirs = fibonacci_sphere(2000, 0.37);
    let (mut max, mut sum) = (0.0_f64, 0.0);
    for n in &dirs {
        let direct = body.truncated_modulus(*n, Quadrature::DEFAULT)?;
        let e = (table.lookup(*n) / direct - 1.0).abs();
        max = max.max(e);
        sum += e;
    }
    Ok((max, sum / dirs.len() as f64))
}

fn settle(
    cfg: &PyramidConfig,
    table: Arc<ModulusTable>,
    pole: DVec3,
) -> Result<(Vec<f64>, u64, f64, bool, usize)> {
    let t = Instant::now();
    let (r, w) = pyramid::run(cfg, table, Arrangement::B, pole, &|_| {})?;
    let secs = t.elapsed().as_secs_f64();
    Ok((
        r.base.iter().map(|b| b.fz_over_mg).collect(),
        r.steps,
        secs,
        r.settled,
        w.particles().len(),
    ))
}

/// Runs every grid and the reference; `progress(done, total, name)` after each table and run.
pub fn run(quick: bool, progress: &dyn Fn(&str)) -> Result<(Vec<DemRun>, DemRun)> {
    let zr = Material::builtin("zirconia").expect("built-in");
    let body = Body::new(&zr.stiffness);
    let cfg = PyramidConfig {
        base: if quick { 6 } else { 10 },
        force_tolerance: if quick { 1e-6 } else { 1e-7 },
        ..PyramidConfig::default()
    };
    let (list, reference) = grids(quick);
    let make = |g: Grid| -> Result<Arc<ModulusTable>> {
        Ok(Arc::new(ModulusTable::generate(
            &zr,
            Law::Truncated,
            g,
            Quadrature::DEFAULT,
            &|_, _| {},
        )?))
    };
    progress(&format!("table {}", grid_name(reference)));
    let ref_table = make(reference)?;
    // Orientations from the reference map, shared by all runs.
    let pole = scenarios::orientation::band_pole(&ref_table);
    let pool = rayon::ThreadPoolBuilder::new().build()?;
    let one = |g: Grid, table: Arc<ModulusTable>| -> Result<DemRun> {
        let (max_t, mean_t) = table_error(&table, &body)?;
        progress(&format!("pyramid, {}", grid_name(g)));
        let nodes = table.data().values.len();
        let (base, steps, seconds, settled, particles) =
            pool.install(|| settle(&cfg, table, pole))?;
        Ok(DemRun {
            table: grid_name(g),
            nodes,
            table_max_rel_error: max_t,
            table_mean_rel_error: mean_t,
            steps,
            particles,
            seconds,
            particle_steps_per_s: particles as f64 * steps as f64 / seconds,
            mean_rel_error: 0.0,
            max_rel_error: 0.0,
            settled,
            base,
        })
    };
    let reference_run = one(reference, ref_table)?;
    ensure!(
        reference_run.settled,
        "the reference pyramid did not settle"
    );
    let mut runs = vec![];
    for g in list {
        progress(&format!("table {}", grid_name(g)));
        let table = make(g)?;
        let mut r = one(g, table)?;
        let errs: Vec<f64> = r
            .base
            .iter()
            .zip(&reference_run.base)
            .map(|(f, f0)| ((f - f0) / f0).abs())
            .collect();
        r.mean_rel_error = errs.iter().sum::<f64>() / errs.len() as f64;
        r.max_rel_error = errs.iter().cloned().fold(0.0, f64::max);
        runs.push(r);
    }
    Ok((runs, reference_run))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_grid_is_compared_and_the_reference_is_finer() {
        for quick in [false, true] {
            let (list, reference) = grids(quick);
            assert!(list.contains(&Law::AdHoc.default_grid()));
            assert!(list.contains(&Law::Truncated.default_grid()));
            let nodes = |g: Grid| g.len();
            assert!(list.iter().all(|g| nodes(*g) < nodes(reference)));
        }
        assert_eq!(grid_name(Law::AdHoc.default_grid()), "cube cubic 64");
        assert_eq!(grid_name(Law::Truncated.default_grid()), "cube cubic 48");
    }
}

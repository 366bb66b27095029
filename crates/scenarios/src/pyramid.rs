//! The static force distribution in a pyramid (§6.2, Figs 10–11): a square-based pyramid of
//! close-packed zirconia spheres, ten along each side of the base (385 spheres), on a rigid
//! floor, settling under gravity with damping γ_n = 200 N s/m (App. H).
//!
//! Geometry: layer k (k = 0 at the bottom) holds (10 − k)² spheres at
//! x = (i + ½ + k/2) d, y = (j + ½ + k/2) d, z = (½ + k/√2) d, each resting in a hollow of the
//! layer below (face-centred cubic packing, square layers); spheres start exactly touching.
//!
//! Holding the base sideways (the paper does not say how): four rigid frictionless side walls at
//! x = 0, x = 10 d, y = 0, y = 10 d touching the outer base spheres. A frictionless pyramid
//! spreads otherwise. Walls act only horizontally, so the floor reactions — the reported
//! quantity — still carry the whole weight; the walls change how it is shared, symmetrically for
//! a symmetric pyramid.
//!
//! Settled: every particle's net force (gravity included) below `force_tolerance` × its weight,
//! checked every 500 steps; then the floor reactions balance the weight to N × tolerance.
//!
//! Arrangements (Fig 11): (a) all orientation 1; (b) all orientation 2; (c) orientation 2 in the
//! base half y ≥ x (ix ≤ iy) and orientation 1 elsewhere; (d) orientation 2 on the base stripe
//! |iy − ix| ≤ 2 around the strong diagonal. Upper particles copy the orientation of the base
//! particle in the same y = x + c plane (c = (iy − ix) d, which is preserved up the pyramid).
//! The exact patterns of the paper's (c) and (d) are not stated in its text; these two are this
//! project's choices.

use std::sync::Arc;

use contact_table::ModulusTable;
use dem_core::{DemError, MaterialModel, Params, Particles, SimBox, Sphere, Wall, World};
use glam::{DQuat, DVec3};

use crate::orientation;

/// Scene parameters (SI), defaults from Appendix H.
#[derive(Clone, Debug, PartialEq)]
pub struct PyramidConfig {
    pub base: usize,
    pub diameter: f64,
    pub density: f64,
    pub dt: f64,
    pub gamma_n: f64,
    pub force_tolerance: f64,
    pub max_steps: u64,
    /// Record Σ_j |F_ij| / mg every this many steps.
    pub record_every: u64,
}

impl Default for PyramidConfig {
    fn default() -> Self {
        Self {
            base: 10,
            diameter: 0.01,
            density: 5680.0,
            dt: 1e-6,
            gamma_n: 200.0,
            force_tolerance: 1e-7,
            max_steps: 2_000_000,
            record_every: 20,
        }
    }
}

/// One of the four arrangements of Fig 11.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arrangement {
    A,
    B,
    C,
    D,
}

impl Arrangement {
    pub fn key(self) -> &'static str {
        match self {
            Arrangement::A => "a",
            Arrangement::B => "b",
            Arrangement::C => "c",
            Arrangement::D => "d",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "a" => Arrangement::A,
            "b" => Arrangement::B,
            "c" => Arrangement::C,
            "d" => Arrangement::D,
            _ => return None,
        })
    }

    /// Does the y = x + c plane (c = iy − ix of its base spheres, in diameters) take
    /// orientation 2?
    pub fn strong(self, c: i64) -> bool {
        match self {
            Arrangement::A => false,
            Arrangement::B => true,
            Arrangement::C => c >= 0,
            Arrangement::D => c.abs() <= 2,
        }
    }
}

/// A particle's place in the pyramid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Site {
    pub layer: usize,
    pub i: usize,
    pub j: usize,
    pub position: DVec3,
}

/// The sites of the pyramid, bottom layer first.
pub fn sites(cfg: &PyramidConfig) -> Vec<Site> {
    let d = cfg.diameter;
    let mut v = vec![];
    for k in 0..cfg.base {
        let n = cfg.base - k;
        for j in 0..n {
            for i in 0..n {
                let position = DVec3::new(
                    (i as f64 + 0.5 + 0.5 * k as f64) * d,
                    (j as f64 + 0.5 + 0.5 * k as f64) * d,
                    (0.5 + k as f64 / 2f64.sqrt()) * d,
                );
                v.push(Site {
                    layer: k,
                    i,
                    j,
                    position,
                });
            }
        }
    }
    v
}

/// The result of one settling run.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PyramidResult {
    pub weight_n: f64,
    pub floor_reaction_sum_n: f64,
    pub side_wall_reaction_n: [f64; 4],
    pub settled: bool,
    pub steps: u64,
    pub settle_time_s: f64,
    /// Floor reaction F_z/mg under each base sphere: (ix, iy, value).
    pub base: Vec<BaseReaction>,
    /// Σ_j |F_ij| / mg of every particle over time: rows (time, values…).
    #[serde(skip)]
    pub force_history: Vec<(f64, Vec<f64>)>,
}

#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct BaseReaction {
    pub ix: usize,
    pub iy: usize,
    pub fz_over_mg: f64,
}

/// The orientation of each site for an arrangement.
pub fn orientations(sites: &[Site], arrangement: Arrangement, pole: DVec3) -> Vec<DQuat> {
    let (q1, q2) = (
        orientation::orientation_1(pole),
        orientation::orientation_2(pole),
    );
    sites
        .iter()
        .map(|s| {
            // y − x = (j − i) d in every layer: the plane of the site's base column.
            if arrangement.strong(s.j as i64 - s.i as i64) {
                q2
            } else {
                q1
            }
        })
        .collect()
}

impl PyramidConfig {
    /// Checks the settings a run needs before it starts: at least one sphere per base side,
    /// positive finite diameter, density, Δt and settling tolerance, a finite non-negative γ_n
    /// (a negative one feeds energy in, so the pile never settles), at least one step.
    pub fn check(&self) -> Result<(), DemError> {
        let bad = |what: String| Err(DemError::Config(what));
        if self.base == 0 {
            return bad("the pyramid's base needs at least one sphere per side".into());
        }
        for (name, v, unit) in [
            ("diameter", self.diameter, " m"),
            ("density", self.density, " kg/m³"),
            ("time step", self.dt, " s"),
            (
                "settling tolerance (largest net force over weight)",
                self.force_tolerance,
                "",
            ),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(format!("{name} {v}{unit} must be positive and finite"));
            }
        }
        if !(self.gamma_n.is_finite() && self.gamma_n >= 0.0) {
            return bad(format!(
                "normal damping γ_n = {} N s/m must be finite and non-negative",
                self.gamma_n
            ));
        }
        if self.max_steps == 0 {
            return bad("at least one step is needed (max_steps = 0)".into());
        }
        Ok(())
    }
}

/// Builds the world of one arrangement.
pub fn build(
    cfg: &PyramidConfig,
    table: Arc<ModulusTable>,
    arrangement: Arrangement,
    pole: DVec3,
) -> Result<World, DemError> {
    cfg.check()?;
    let sites = sites(cfg);
    let qs = orientations(&sites, arrangement, pole);
    let mut p = Particles::default();
    for (s, q) in sites.iter().zip(qs) {
        let mut sp = Sphere::new(s.position, cfg.diameter, cfg.density);
        sp.orientation = q;
        p.push(sp);
    }
    let l = cfg.base as f64 * cfg.diameter;
    let walls = vec![
        Wall::floor(0.0),
        Wall::plane(DVec3::ZERO, DVec3::X),
        Wall::plane(DVec3::new(l, 0.0, 0.0), -DVec3::X),
        Wall::plane(DVec3::ZERO, DVec3::Y),
        Wall::plane(DVec3::new(0.0, l, 0.0), -DVec3::Y),
    ];
    let bx = SimBox {
        lo: DVec3::splat(-l),
        hi: DVec3::splat(2.0 * l),
        periodic: [false; 3],
    };
    let params = Params {
        dt: cfg.dt,
        gamma_n: cfg.gamma_n,
        skin: 0.02 * cfg.diameter,
        ..Params::default()
    };
    World::new(p, vec![MaterialModel::Table(table)], walls, bx, params)
}

/// Settles one arrangement; `progress(step)` is called every 500 steps.
pub fn run(
    cfg: &PyramidConfig,
    table: Arc<ModulusTable>,
    arrangement: Arrangement,
    pole: DVec3,
    progress: &dyn Fn(u64),
) -> Result<(PyramidResult, World), DemError> {
    let mut w = build(cfg, table, arrangement, pole)?;
    let g = w.params().gravity.length();
    let mg = w.particles().mass[0] * g;
    let weight: f64 = w.particles().mass.iter().sum::<f64>() * g;
    let mut history = vec![];
    let mut settled = false;
    while w.step() < cfg.max_steps {
        // 500 steps, recording every `record_every`-th; between records the world runs on its
        // own (`World::run`: the same trajectory as single steps).
        let every = cfg.record_every.max(1);
        let mut done = 0;
        while done < 500 {
            let k = (every - w.step() % every).min(500 - done);
            w.run(k)?;
            done += k;
            if w.step().is_multiple_of(every) {
                history.push((
                    w.time(),
                    w.contact_force_sum().iter().map(|f| f / mg).collect(),
                ));
            }
        }
        progress(w.step());
        let worst = (0..w.particles().len())
            .map(|i| w.force()[i].length() / (w.particles().mass[i] * g))
            .fold(0.0, f64::max);
        if worst < cfg.force_tolerance {
            settled = true;
            break;
        }
    }
    let floor = w.wall_contact_forces(0);
    let base_sites: Vec<Site> = sites(cfg).into_iter().filter(|s| s.layer == 0).collect();
    let base = base_sites
        .iter()
        .enumerate()
        .map(|(k, s)| BaseReaction {
            ix: s.i,
            iy: s.j,
            fz_over_mg: floor[k].z / mg,
        })
        .collect();
    let side = [1, 2, 3, 4].map(|wi| w.wall_force()[wi].length());
    Ok((
        PyramidResult {
            weight_n: weight,
            floor_reaction_sum_n: -w.wall_force()[0].z,
            side_wall_reaction_n: side,
            settled,
            steps: w.step(),
            settle_time_s: w.time(),
            base,
            force_history: history,
        },
        w,
    ))
}

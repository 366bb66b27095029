//! The state of a compressed packing at one load level ([`Snapshot`]): wall stresses, the
//! Love–Weber stress of the contact forces, coordination, and the statistics of the normal
//! forces (P(f) with f = F_n/⟨F_n⟩, the strong network f > 1 of Radjai et al. 1998).
//!
//! # The Love–Weber stress
//!
//! σ = (1/V) Σ_c F_c ⊗ l_c (compression positive), V the cell between the walls (A H):
//!
//! - pair contacts: F the force on the partner j from the owner i (normal and tangential), l the
//!   branch vector from i to j (minimum image along the periodic axes);
//! - wall contacts: F the wall's force on particle i, l = h n_w, h the distance from the centre
//!   to the plane and n_w the wall's normal into the cell (the contact point is on the plane).
//!
//! In static equilibrium σ_zz equals the wall stress exactly (a periodic cell in x and y, walls
//! in z: Σ over each particle of its contact forces is zero, and the internal contacts cancel
//! in Σ_c F_c z_c), so the two differ only by the packing's inertia, which is what the check
//! of the quasi-static state measures.
//!
//! The pair forces, normal and tangential, are those the engine used
//! (`dem_core::World::pair_contacts`); the wall forces include their tangential parts.

use anyhow::{bail, Result};
use dem_core::World;
use glam::{DMat3, DVec3};
use serde::Serialize;

/// The cell's geometry and the run's constants a snapshot needs (SI units).
#[derive(Clone, Copy, Debug)]
pub struct Cell {
    pub area: f64,
    pub height: f64,
    pub strain: f64,
    pub packing_fraction: f64,
    pub strain_rate: f64,
    pub diameter: f64,
    pub density: f64,
    /// The level the wall stress was loaded to (Pa).
    pub level: f64,
}

/// Bins of P(f): width [`BIN_WIDTH`] from 0 to [`F_MAX`].
pub const BIN_WIDTH: f64 = 0.2;
pub const F_MAX: f64 = 6.0;

/// The histogram of f = F_n/⟨F_n⟩ as a probability density.
#[derive(Clone, Debug, Serialize)]
pub struct Histogram {
    pub bin_width: f64,
    /// P(f) on each bin [k w, (k + 1) w): count/(N w).
    pub density: Vec<f64>,
    /// Fraction of the contacts with f ≥ F_MAX (not in the bins).
    pub overflow: f64,
}

/// The state at one level (module documentation). Stresses in Pa, compression positive.
#[derive(Clone, Debug, Serialize)]
pub struct Snapshot {
    pub level_pa: f64,
    pub stress_top_pa: f64,
    pub stress_bottom_pa: f64,
    /// Love–Weber σ_xx, σ_yy, σ_zz.
    pub love_weber_pa: [f64; 3],
    /// Its σ_zz from the normal forces alone (what ignoring friction in the sum would give).
    pub love_weber_normal_zz_pa: f64,
    /// σ_xx + σ_yy over 2σ_zz (Love–Weber): the lateral stress ratio K₀ of the oedometer.
    pub lateral_ratio: f64,
    pub strain: f64,
    pub packing_fraction: f64,
    /// Pair contacts (F_n > 0) and wall contacts.
    pub contacts: usize,
    pub wall_contacts: usize,
    /// Contacts (pairs and walls) per particle among the particles with at least two
    /// (rattlers, with fewer, are excluded), and the fraction of rattlers.
    pub coordination: f64,
    pub rattler_fraction: f64,
    /// 2 × pair contacts / all particles.
    pub coordination_all: f64,
    /// ⟨F_n⟩ over the pair contacts (N) and the coefficient of variation std(F_n)/⟨F_n⟩.
    pub mean_force_n: f64,
    pub force_cv: f64,
    /// Fraction of the pair contacts with f > 1, and their share of Σ F_n.
    pub strong_fraction: f64,
    pub strong_force_share: f64,
    /// Fraction of the pair contacts at Coulomb's cap (|F_t| ≥ 0.999 μ F_n).
    pub sliding_fraction: f64,
    pub histogram: Histogram,
    /// Kinetic over elastic energy at the record.
    pub kinetic_over_elastic: f64,
    /// I = γ̇ d √(ρ/p), p = tr σ/3 (Love–Weber), with the loading's strain rate γ̇.
    pub inertial_number: f64,
}

impl Snapshot {
    /// The largest relative difference between the Love–Weber σ_zz, the top and the bottom
    /// wall stresses at a record.
    pub fn stress_mismatch(&self) -> f64 {
        let s = [
            self.love_weber_pa[2],
            self.stress_top_pa,
            self.stress_bottom_pa,
        ];
        let (lo, hi) = s
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                (l.min(v), h.max(v))
            });
        (hi - lo) / hi.abs()
    }
}

/// Outer product u vᵀ.
fn outer(u: DVec3, v: DVec3) -> DMat3 {
    DMat3::from_cols(u * v.x, u * v.y, u * v.z)
}

/// The state of `world` at a record (module documentation).
pub fn snapshot(world: &World, cell: &Cell) -> Result<Snapshot> {
    let Some((friction, _)) = super::friction_law(world) else {
        bail!("the compression scene needs friction");
    };
    let p = world.particles();
    let n = p.len();
    let width = cell.area.sqrt();
    let mut sigma = DMat3::ZERO;
    let mut normal_zz = 0.0;
    let mut count = vec![0usize; n];
    let mut forces = vec![];
    let mut sliding = 0usize;
    for c in world.pair_contacts() {
        let (i, j, f_n) = (c.i, c.j, c.normal_force);
        if f_n <= 0.0 {
            continue;
        }
        // The branch vector from i to j (minimum image along x and y).
        let mut d = p.position[j] - p.position[i];
        for a in 0..2 {
            d[a] -= width * (d[a] / width).round();
        }
        let cap = friction.mu * f_n;
        if c.tangential.length() >= 0.999 * cap {
            sliding += 1;
        }
        let force = c.normal * f_n + c.tangential;
        sigma += outer(force, d);
        normal_zz += f_n * c.normal.z * d.z;
        count[i] += 1;
        count[j] += 1;
        forces.push(f_n);
    }
    let mut wall_contacts = 0;
    for (wi, wall) in world.walls().iter().enumerate() {
        let point = wall.point_at(world.time());
        for (i, f) in world.wall_contact_forces(wi).iter().enumerate() {
            if *f == DVec3::ZERO {
                continue;
            }
            let h = (p.position[i] - point).dot(wall.normal);
            sigma += outer(*f, wall.normal * h);
            normal_zz += f.z * wall.normal.z * h;
            count[i] += 1;
            wall_contacts += 1;
        }
    }
    let volume = cell.area * cell.height;
    let sigma = sigma * (1.0 / volume);
    let love_weber = [sigma.x_axis.x, sigma.y_axis.y, sigma.z_axis.z];
    let (bottom, top) = super::wall_stresses(world, cell.area);
    let rattlers = count.iter().filter(|&&c| c < 2).count();
    let kept: usize = count.iter().filter(|&&c| c >= 2).sum();
    let m = forces.len();
    if m == 0 {
        bail!("no contacts at the level {} Pa", cell.level);
    }
    let mean = forces.iter().sum::<f64>() / m as f64;
    let var = forces.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / m as f64;
    let strong: Vec<f64> = forces.iter().copied().filter(|&f| f > mean).collect();
    let bins = (F_MAX / BIN_WIDTH).round() as usize;
    let mut hist = vec![0usize; bins];
    let mut overflow = 0usize;
    for f in &forces {
        let k = (f / mean / BIN_WIDTH).floor() as usize;
        if k < bins {
            hist[k] += 1;
        } else {
            overflow += 1;
        }
    }
    let pressure = (love_weber[0] + love_weber[1] + love_weber[2]) / 3.0;
    Ok(Snapshot {
        level_pa: cell.level,
        stress_top_pa: top,
        stress_bottom_pa: bottom,
        love_weber_pa: love_weber,
        love_weber_normal_zz_pa: normal_zz / volume,
        lateral_ratio: 0.5 * (love_weber[0] + love_weber[1]) / love_weber[2],
        strain: cell.strain,
        packing_fraction: cell.packing_fraction,
        contacts: m,
        wall_contacts,
        coordination: kept as f64 / (n - rattlers).max(1) as f64,
        rattler_fraction: rattlers as f64 / n as f64,
        coordination_all: 2.0 * m as f64 / n as f64,
        mean_force_n: mean,
        force_cv: var.sqrt() / mean,
        strong_fraction: strong.len() as f64 / m as f64,
        strong_force_share: strong.iter().sum::<f64>() / (mean * m as f64),
        sliding_fraction: sliding as f64 / m as f64,
        histogram: Histogram {
            bin_width: BIN_WIDTH,
            density: hist
                .iter()
                .map(|&c| c as f64 / (m as f64 * BIN_WIDTH))
                .collect(),
            overflow: overflow as f64 / m as f64,
        },
        kinetic_over_elastic: world.kinetic_energy() / world.elastic_energy(),
        inertial_number: cell.strain_rate * cell.diameter * (cell.density / pressure).sqrt(),
    })
}

//! The tunable granular chain (§6.3, Figs 12–14, Appendix I): zirconia spheres in four-particle
//! unit cells (edge, middle, middle, edge) compressed by a static force F0, the middle pair's stiff
//! band turned by ψ from the plane orthogonal to the chain axis, the edge particles' band
//! orthogonal to the axis.
//!
//! - Linearised stiffnesses (eqs 64–67, with the exponent 3/2 of docs/errata.md):
//!   F = K (δ⁰ + δ)^{3/2},
//!   K = (2/3) Ẽ*_c d^{1/2}, κ = (3/2) K^{2/3} F0^{1/3}; κ1 middle–middle, κ2 edge–middle,
//!   κ3 edge–edge.
//! - Dispersion (eqs 68–71): mω² are the eigenvalues of the 4 × 4 Hermitian Bloch matrix D(k) of
//!   eq 68 with the Bloch form of eq 69. Its characteristic polynomial is eq 70 with c6, c4, c2 of
//!   eqs 71a–c and — derived here, since eq 71d as printed is not zero at k = 0 — the constant
//!   term c0 = det D(k) = 2 κ1 κ2² κ3 (1 − cos ka): det D is affine in cos ka (only the cycle
//!   through the κ3 e^{±ika} bond depends on k) and vanishes at k = 0 (rigid translation).
//! - The DEM experiment: 102 spheres between two fixed wall spheres, a small velocity on the first
//!   sphere, the force on the last recorded every step and its power spectrum taken with a Hann
//!   window (realfft).

use std::sync::Arc;

use contact_table::ModulusTable;
use dem_core::{MaterialModel, Params, Particles, SimBox, Sphere, World};
use glam::{DQuat, DVec3};

use crate::orientation;

/// Scene parameters (SI). F0 is not given in the paper: 10 N is this project's choice.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainConfig {
    pub spheres: usize,
    pub diameter: f64,
    pub density: f64,
    pub f0: f64,
    pub psi: f64,
    /// Initial speed of the first sphere (m/s), small against the static overlap rate.
    pub v0: f64,
    pub dt: f64,
    pub steps: u64,
}

impl Default for ChainConfig {
    fn default() -> Self {
        Self {
            spheres: 102,
            diameter: 0.01,
            density: 5680.0,
            f0: 10.0,
            psi: 0.45 * std::f64::consts::PI,
            v0: 1e-4,
            dt: 1e-6,
            steps: 40_000,
        }
    }
}

/// Fewest steps [`run`] accepts: a spectrum with a resolution of 1/(steps Δt) = 1 kHz at the
/// default Δt, already too coarse for the narrowest gaps; the default is 40 000.
pub const MIN_STEPS: u64 = 1000;

/// Most steps [`run`] accepts: 2^28 recorded samples, 2 GiB of `f64` (and the spectrum needs a
/// few times that again). More is refused by [`ChainConfig::check`] with the bytes it would need,
/// rather than aborting on a failed allocation.
pub const MAX_STEPS: u64 = 1 << 28;

/// Largest static overlap δ⁰ accepted, as a fraction of the sphere radius: Hertz's law (eq 64) is
/// a small-strain law, valid while the contact radius a = √(R* δ⁰) (R* = R/2 for equal spheres)
/// is small against R. At δ⁰ = 5% of R, a ≈ 0.16 R; beyond it the linearised stiffnesses and the
/// dispersion relation of eqs 66–71 lose their meaning, and at δ⁰ > 2R the spheres pass through
/// each other. The default F0 = 10 N gives δ⁰ ≈ 0.04% of R.
pub const MAX_OVERLAP_OF_RADIUS: f64 = 0.05;

impl ChainConfig {
    /// Checks that a chain can be built and its spectrum taken: at least three spheres, positive
    /// finite diameter, density, F0 and Δt, finite ψ and v0, between [`MIN_STEPS`] and [`MAX_STEPS`] steps. The static overlap, which
    /// needs the contact stiffnesses, is checked by [`check_overlaps`] (called by [`build`]).
    pub fn check(&self) -> Result<(), dem_core::DemError> {
        let bad = |what: String| Err(dem_core::DemError::Config(what));
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if self.spheres < 3 {
            return bad(format!(
                "a chain needs at least 3 spheres, got {}",
                self.spheres
            ));
        }
        for (name, v, unit) in [
            ("diameter", self.diameter, "m"),
            ("density", self.density, "kg/m³"),
            ("precompression F0", self.f0, "N"),
            ("time step", self.dt, "s"),
        ] {
            if !positive(v) {
                return bad(format!("{name} {v} {unit} must be positive and finite"));
            }
        }
        if !self.psi.is_finite() {
            return bad(format!("orientation ψ = {} rad must be finite", self.psi));
        }
        if !self.v0.is_finite() {
            return bad(format!("initial speed {} m/s must be finite", self.v0));
        }
        if self.steps < MIN_STEPS {
            return bad(format!(
                "{} steps give no usable spectrum: at least {MIN_STEPS} are needed (resolution \
                 1/(steps Δt))",
                self.steps
            ));
        }
        if self.steps > MAX_STEPS {
            return bad(format!(
                "{} steps would record {} bytes of force samples: at most {MAX_STEPS} steps \
                 ({} bytes) are accepted",
                self.steps,
                u128::from(self.steps) * std::mem::size_of::<f64>() as u128,
                MAX_STEPS * std::mem::size_of::<f64>() as u64
            ));
        }
        Ok(())
    }

    pub fn mass(&self) -> f64 {
        self.density * std::f64::consts::PI * self.diameter.powi(3) / 6.0
    }
}

/// Orientations: edge particles put the band's pole along the chain axis x; middle particles turn
/// it by ψ about z.
pub fn orientations(pole: DVec3, psi: f64) -> (DQuat, DQuat) {
    let edge = DQuat::from_rotation_arc(pole, DVec3::X);
    (edge, DQuat::from_rotation_z(psi) * edge)
}

/// Is sphere i (0-based) a middle particle of its unit cell?
pub fn is_middle(i: usize) -> bool {
    matches!(i % 4, 1 | 2)
}

/// Composite modulus of two spheres along x (the chain axis).
fn pair_modulus(table: &ModulusTable, qa: DQuat, qb: DQuat) -> f64 {
    let ea = table.lookup(qa.inverse() * DVec3::X);
    let eb = table.lookup(qb.inverse() * DVec3::X);
    ea * eb / (ea + eb)
}

/// Nonlinear stiffness K = (2/3) Ẽ*_c d^{1/2} (eq 65) of the three contact types
/// (middle–middle, edge–middle, edge–edge).
pub fn nonlinear_stiffness(table: &ModulusTable, pole: DVec3, cfg: &ChainConfig) -> [f64; 3] {
    let (e, m) = orientations(pole, cfg.psi);
    let k = |qa, qb| 2.0 / 3.0 * pair_modulus(table, qa, qb) * cfg.diameter.sqrt();
    [k(m, m), k(e, m), k(e, e)]
}

/// κ = (3/2) K^{2/3} F0^{1/3} (eq 67).
pub fn kappas(k: [f64; 3], f0: f64) -> [f64; 3] {
    k.map(|k| 1.5 * k.powf(2.0 / 3.0) * f0.cbrt())
}

/// Coefficients (c6, c4, c2, c0) of eq 70 in λ = mω² at phase ka: eqs 71a–c and the derived c0.
pub fn quartic(kappa: [f64; 3], ka: f64) -> [f64; 4] {
    let [k1, k2, k3] = kappa;
    let c6 = -2.0 * (k1 + 2.0 * k2 + k3);
    let c4 = -k1 * k1 - 2.0 * k2 * k2 - k3 * k3
        + (k1 + k2).powi(2)
        + (k2 + k3).powi(2)
        + 4.0 * (k1 + k2) * (k2 + k3);
    let c2 = 2.0 * (k1 + k2) * (k2 * k2 + k3 * k3) + 2.0 * (k2 + k3) * (k1 * k1 + k2 * k2)
        - 2.0 * (k1 + k2) * (k2 + k3).powi(2)
        - 2.0 * (k2 + k3) * (k1 + k2).powi(2);
    let c0 = 2.0 * k1 * k2 * k2 * k3 * (1.0 - ka.cos());
    [c6, c4, c2, c0]
}

/// The four roots λ ≥ 0 of λ⁴ + c6 λ³ + c4 λ² + c2 λ + c0 (all real: D is Hermitian), increasing,
/// by bisection between the sign changes on a fine grid up to a Gershgorin bound.
pub fn quartic_roots(c: [f64; 4]) -> [f64; 4] {
    let p = |l: f64| (((l + c[0]) * l + c[1]) * l + c[2]) * l + c[3];
    // The trace −c6 bounds every eigenvalue of the positive semi-definite D.
    let hi = -c[0] * 1.01;
    let n = 4000;
    let mut roots = vec![];
    let mut prev = (0.0_f64, p(0.0));
    if prev.1 == 0.0 {
        roots.push(0.0);
    }
    for s in 1..=n {
        let l = hi * s as f64 / n as f64;
        let v = p(l);
        if v == 0.0 {
            roots.push(l);
        } else if prev.1 != 0.0 && (v < 0.0) != (prev.1 < 0.0) {
            let (mut a, mut b) = (prev.0, l);
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if (p(m) < 0.0) == (p(a) < 0.0) {
                    a = m;
                } else {
                    b = m;
                }
            }
            roots.push(0.5 * (a + b));
        }
        prev = (l, v);
    }
    // A double root (bands touching, e.g. ψ = 0) has no sign change: NaN marks it as not found.
    roots.sort_by(f64::total_cmp);
    roots.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * hi);
    roots.resize(4, f64::NAN);
    [roots[0], roots[1], roots[2], roots[3]]
}

/// mω² of the 4 × 4 Bloch matrix D(k) of eqs 68–69 by a direct eigen-solve (the Hermitian matrix
/// as a real symmetric 8 × 8 one, [`aniso_elastic::stiffness::symmetric_eigenvalues`]; each
/// eigenvalue appears twice).
pub fn bloch_eigenvalues(kappa: [f64; 3], ka: f64) -> [f64; 4] {
    let [k1, k2, k3] = kappa;
    let (s, c) = ka.sin_cos();
    // D = Re + i Im; D[0][3] = −κ3 e^{−ika}, D[3][0] = −κ3 e^{ika}.
    let re = [
        [k2 + k3, -k2, 0.0, -k3 * c],
        [-k2, k1 + k2, -k1, 0.0],
        [0.0, -k1, k1 + k2, -k2],
        [-k3 * c, 0.0, -k2, k2 + k3],
    ];
    let mut im = [[0.0; 4]; 4];
    im[0][3] = k3 * s;
    im[3][0] = -k3 * s;
    let mut a = [[0.0_f64; 8]; 8];
    for i in 0..4 {
        for j in 0..4 {
            a[i][j] = re[i][j];
            a[i + 4][j + 4] = re[i][j];
            a[i][j + 4] = -im[i][j];
            a[i + 4][j] = im[i][j];
        }
    }
    let mut ev = aniso_elastic::stiffness::symmetric_eigenvalues(a);
    ev.sort_by(f64::total_cmp);
    [ev[0], ev[2], ev[4], ev[6]]
}

/// Pass bands [f_low, f_high] (Hz) of the four branches over k ∈ [0, π/a], from the eigenvalues
/// of D(k) (which satisfy the quartic of eq 70; tests check both agree).
pub fn pass_bands(kappa: [f64; 3], mass: f64) -> [[f64; 2]; 4] {
    let mut bands = [[f64::INFINITY, 0.0]; 4];
    let nk = 400;
    for s in 0..=nk {
        let ka = std::f64::consts::PI * s as f64 / nk as f64;
        let roots = bloch_eigenvalues(kappa, ka);
        for (b, l) in roots.iter().enumerate() {
            let f = (l.max(0.0) / mass).sqrt() / std::f64::consts::TAU;
            bands[b][0] = bands[b][0].min(f);
            bands[b][1] = bands[b][1].max(f);
        }
    }
    bands
}

/// Static overlaps δ⁰ = (F0/K)^{2/3} (m) of the three contact types (middle–middle, edge–middle,
/// edge–edge).
pub fn static_overlaps(k: [f64; 3], f0: f64) -> [f64; 3] {
    k.map(|k| (f0 / k).powf(2.0 / 3.0))
}

/// Refuses a precompression whose largest static overlap exceeds [`MAX_OVERLAP_OF_RADIUS`] of the
/// radius (or is not finite), naming F0, the overlap and the limit.
pub fn check_overlaps(
    table: &ModulusTable,
    pole: DVec3,
    cfg: &ChainConfig,
) -> Result<(), dem_core::DemError> {
    let radius = 0.5 * cfg.diameter;
    let limit = MAX_OVERLAP_OF_RADIUS * radius;
    let worst = static_overlaps(nonlinear_stiffness(table, pole, cfg), cfg.f0)
        .into_iter()
        .fold(0.0, |a: f64, b| if b.is_nan() { b } else { a.max(b) });
    if worst.is_finite() && worst <= limit {
        return Ok(());
    }
    Err(dem_core::DemError::Config(format!(
        "precompression F0 {} N gives a static overlap δ⁰ = {worst:e} m, more than {}% of the \
         radius {radius} m ({limit:e} m): Hertz contact is a small-strain law",
        cfg.f0,
        100.0 * MAX_OVERLAP_OF_RADIUS
    )))
}

/// The chain world: `spheres` mobile spheres between two fixed wall spheres, precompressed so that
/// every contact carries F0 (static overlap δ⁰ = (F0/K)^{2/3} of its own type), at rest except the
/// first sphere, which moves at v0 towards the chain.
pub fn build(
    cfg: &ChainConfig,
    table: Arc<ModulusTable>,
    pole: DVec3,
) -> Result<World, dem_core::DemError> {
    cfg.check()?;
    check_overlaps(&table, pole, cfg)?;
    let (qe, qm) = orientations(pole, cfg.psi);
    let k = nonlinear_stiffness(&table, pole, cfg);
    let n = cfg.spheres + 2;
    // Particle p (0 and n−1 are the walls, edge-oriented); mobile sphere i = p − 1 follows the
    // cell pattern.
    let middle = |p: usize| p != 0 && p != n - 1 && is_middle(p - 1);
    let orient = |p: usize| if middle(p) { qm } else { qe };
    let overlap = |a: usize, b: usize| {
        let kk = match (middle(a), middle(b)) {
            (true, true) => k[0],
            (false, false) => k[2],
            _ => k[1],
        };
        (cfg.f0 / kk).powf(2.0 / 3.0)
    };
    let mut p = Particles::default();
    let mut x = 0.0;
    for i in 0..n {
        if i > 0 {
            x += cfg.diameter - overlap(i - 1, i);
        }
        let mut s = Sphere::new(DVec3::new(x, 0.0, 0.0), cfg.diameter, cfg.density);
        s.orientation = orient(i);
        s.fixed = i == 0 || i == n - 1;
        if i == 1 {
            s.velocity = DVec3::new(cfg.v0, 0.0, 0.0);
        }
        p.push(s);
    }
    let l = x + cfg.diameter;
    let bx = SimBox {
        lo: DVec3::new(-l, -l, -l),
        hi: DVec3::new(2.0 * l, l, l),
        periodic: [false; 3],
    };
    let params = Params {
        dt: cfg.dt,
        gravity: DVec3::ZERO,
        gamma_n: 0.0,
        skin: 0.01 * cfg.diameter,
        ..Params::default()
    };
    World::new(p, vec![MaterialModel::Table(table)], vec![], bx, params)
}

/// Runs the experiment; returns the dynamic force on the last mobile sphere from the end wall
/// (N, F − F0) at every step.
pub fn run(
    cfg: &ChainConfig,
    table: Arc<ModulusTable>,
    pole: DVec3,
) -> Result<Vec<f64>, dem_core::DemError> {
    let mut w = build(cfg, table, pole)?;
    let last = w.particles().len() - 1;
    let mut signal = Vec::new();
    let bytes = u128::from(cfg.steps) * std::mem::size_of::<f64>() as u128;
    usize::try_from(cfg.steps)
        .ok()
        .and_then(|n| signal.try_reserve_exact(n).ok())
        .ok_or_else(|| {
            dem_core::DemError::Config(format!(
                "{} steps: cannot allocate the {bytes} bytes of their force samples",
                cfg.steps
            ))
        })?;
    for _ in 0..cfg.steps {
        w.advance()?;
        signal.push(w.contact_force_sum()[last] - cfg.f0);
    }
    Ok(signal)
}

/// Refuses a spectrum that says nothing: a PSD with a non-finite value or none positive (a chain
/// that did not move, or whose spheres passed through each other), or a measured band edge that
/// is not finite (no energy in that band).
pub fn check_spectrum(p: &[f64], measured: &[[f64; 2]; 4]) -> Result<(), dem_core::DemError> {
    let bad = |what: String| Err(dem_core::DemError::Config(what));
    if let Some(i) = p.iter().position(|v| !v.is_finite()) {
        return bad(format!("the PSD is not finite at bin {i}: {}", p[i]));
    }
    if !p.iter().any(|v| *v > 0.0) {
        return bad(format!(
            "the PSD is zero in all its {} bins: the force on the last sphere never changed",
            p.len()
        ));
    }
    for (b, e) in measured.iter().enumerate() {
        if !e.iter().all(|x| x.is_finite()) {
            return bad(format!(
                "measured pass band {} has no edges ({:?}): no energy above 1% of its peak",
                b + 1,
                e
            ));
        }
    }
    Ok(())
}

/// One-sided power spectral density of `signal` sampled at `dt` with a Hann window: (f in Hz,
/// PSD in N²/Hz).
pub fn psd(signal: &[f64], dt: f64) -> (Vec<f64>, Vec<f64>) {
    let n = signal.len();
    let mean = signal.iter().sum::<f64>() / n as f64;
    let mut planner = realfft::RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(n);
    let mut input: Vec<f64> = signal
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let w = 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / (n - 1) as f64).cos();
            (v - mean) * w
        })
        .collect();
    let mut out = fft.make_output_vec();
    fft.process(&mut input, &mut out).expect("sizes match");
    let norm = dt / (n as f64 * 0.375);
    let f: Vec<f64> = (0..out.len()).map(|k| k as f64 / (n as f64 * dt)).collect();
    let p: Vec<f64> = out.iter().map(|c| 2.0 * c.norm_sqr() * norm).collect();
    (f, p)
}

/// Fraction of the spectral energy below 1.2 × the top band edge that lies inside the analytic
/// gaps (between bands, excluding a margin of 2 frequency bins at each edge).
pub fn gap_energy_fraction(f: &[f64], p: &[f64], bands: &[[f64; 2]; 4]) -> f64 {
    let df = f[1] - f[0];
    let top = 1.2 * bands[3][1];
    let in_gap =
        |x: f64| (0..3).any(|b| x > bands[b][1] + 2.0 * df && x < bands[b + 1][0] - 2.0 * df);
    let (mut gap, mut total) = (0.0, 0.0);
    for (x, v) in f.iter().zip(p) {
        if *x > top {
            break;
        }
        total += v;
        if in_gap(*x) {
            gap += v;
        }
    }
    gap / total
}

/// The frequency window in which [`measured_bands`] looks for band `b`'s edges: the analytic
/// band widened to the middles of its neighbouring gaps (from 0 Hz for the acoustic band, to
/// 1.2 times the top edge for the highest).
pub fn band_window(bands: &[[f64; 2]; 4], b: usize) -> [f64; 2] {
    let lo = if b == 0 {
        0.0
    } else {
        0.5 * (bands[b - 1][1] + bands[b][0])
    };
    let hi = if b == 3 {
        1.2 * bands[3][1]
    } else {
        0.5 * (bands[b][1] + bands[b + 1][0])
    };
    [lo, hi]
}

/// Measured pass bands: within each analytic band widened by half the neighbouring gaps, the
/// lowest and highest frequency where the PSD exceeds 1% of that band's peak.
pub fn measured_bands(f: &[f64], p: &[f64], bands: &[[f64; 2]; 4]) -> [[f64; 2]; 4] {
    let mut out = [[f64::NAN; 2]; 4];
    for b in 0..4 {
        let [lo, hi] = band_window(bands, b);
        let sel: Vec<(f64, f64)> = f
            .iter()
            .zip(p)
            .filter(|(x, _)| **x >= lo && **x <= hi)
            .map(|(x, v)| (*x, *v))
            .collect();
        let peak = sel.iter().map(|s| s.1).fold(0.0, f64::max);
        let above: Vec<f64> = sel
            .iter()
            .filter(|s| s.1 > 0.01 * peak)
            .map(|s| s.0)
            .collect();
        if let (Some(a), Some(z)) = (above.first(), above.last()) {
            out[b] = [*a, *z];
        }
    }
    out
}

/// The orientation pole of zirconia's stiff band (see [`orientation::band_pole`]).
pub fn pole(table: &ModulusTable) -> DVec3 {
    orientation::band_pole(table)
}

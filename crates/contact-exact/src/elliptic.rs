//! The elliptic Hertz law for bodies whose Green's function is isotropic in form — isotropic
//! bodies (eqs 12–20) and the truncated and ad hoc laws (eqs 38–41): e from eq 17/38 by Newton's
//! method started from footnote 4's guess, F from eq 18/39, a1 from eq 16b, a2 = a1 √(1 − e²),
//! p0 from eq 9; the spherical case M = N (eq 20/41) without iteration.

use crate::error::ContactError;
use crate::integrals::{Integrals, E_MAX};

/// The gap g0 = M x² + N y² of eq 2, with 0 < M ≤ N (1/m).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Gap {
    pub m: f64,
    pub n: f64,
}

impl Gap {
    /// A validated gap (0 < M ≤ N, finite).
    pub fn new(m: f64, n: f64) -> Result<Self, ContactError> {
        if !(m.is_finite() && n.is_finite() && m > 0.0 && n >= m) {
            return Err(ContactError::Gap { m, n });
        }
        Ok(Self { m, n })
    }

    /// Two spheres (or a sphere and a flat) of composite radius R: M = N = 1/(2R).
    pub fn sphere(r: f64) -> Result<Self, ContactError> {
        Self::new(0.5 / r, 0.5 / r)
    }

    /// The gap eccentricity e_g = √(1 − M/N) of eq 49.
    pub fn eccentricity(&self) -> f64 {
        (1.0 - self.m / self.n).max(0.0).sqrt()
    }

    /// True when M = N to round-off (circular gap).
    pub fn is_circular(&self) -> bool {
        (self.n - self.m) <= 1e-14 * self.n
    }
}

/// The solution of an elliptic contact: shape, size, pressure and force.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct EllipticContact {
    /// Eccentricity of the contact ellipse, e = √(1 − (a2/a1)²).
    pub e: f64,
    /// Angle of the major axis x1 from the gap's x axis towards y (rad), in [−π/2, π/2).
    pub phi: f64,
    /// Semi-major axis (m).
    pub a1: f64,
    /// Semi-minor axis (m).
    pub a2: f64,
    /// Peak pressure (Pa), eq 9: F = (2/3) π p0 a1 a2.
    pub p0: f64,
    /// Normal force (N).
    pub force: f64,
    /// Contact stiffness dF/dδ = 3F/(2δ) (N/m).
    pub stiffness: f64,
}

/// Relative tolerance of the eccentricity equation: a solution is accepted when
/// |ln(I2/I1) − ln(N/M)| ≤ this × (|ln I2| + |ln I1| + |ln(N/M)|, at least 1), i.e. I2/I1
/// equals N/M to about 1e-12 (2e-11 at N/M = 1e4). The scale is that of the terms: each carries a
/// round-off of a few ulps of its own size plus the integrals' relative error (about 1e-14, more
/// as e → 1), so an absolute 1e-14 sits below what can be reached from N/M ≈ 120 on.
pub const ECCENTRICITY_TOLERANCE: f64 = 1e-12;

/// Newton stops at once below this |ln(I2/I1) − ln(N/M)| (round-off for moderate N/M); above it,
/// it goes on while a step still reduces the residual, so that e is as accurate as the integrals
/// allow, and accepts the best point if it is within [`ECCENTRICITY_TOLERANCE`].
const ROUND_OFF: f64 = 1e-14;

/// Solves I2(e)/I1(e) = N/M (eq 17/38) for e ∈ [0, 1).
///
/// Newton's method on g(w) = ln(I2/I1) − ln(N/M) in the variable w = −ln(1 − e²), which maps
/// [0, 1) onto [0, ∞) and makes g nearly linear for e → 1; started from footnote 4's
/// e = 2e_g/√3 (capped at 0.99) and safeguarded by bisection; dI/dw is analytic (computed with the
/// integrals in one pass).
pub fn eccentricity(gap: Gap) -> Result<f64, ContactError> {
    let ratio = gap.n / gap.m;
    if gap.is_circular() {
        return Ok(0.0);
    }
    let target = ratio.ln();
    let w_max = -(1.0 - E_MAX * E_MAX).ln();
    let e_of = |w: f64| (-(-w).exp_m1()).sqrt();
    // g, dg/dw (with dI/dw = (1 − q) dI/dq) and the tolerance on g at w.
    let g = |w: f64| -> Result<(f64, f64, f64), ContactError> {
        let q = -(-w).exp_m1();
        let (i, d) = Integrals::from_q_with_derivative(q, 0)?;
        let val = (i.i2[0] / i.i1[0]).ln() - target;
        let der = (d.i2[0] / i.i2[0] - d.i1[0] / i.i1[0]) * (1.0 - q);
        let scale = i.i2[0].ln().abs() + i.i1[0].ln().abs() + target.abs();
        Ok((val, der, ECCENTRICITY_TOLERANCE * scale.max(1.0)))
    };
    let e0 = (2.0 * gap.eccentricity() / 3f64.sqrt()).min(0.99);
    let mut w = -(1.0 - e0 * e0).ln();
    let (mut lo, mut hi) = (0.0_f64, w_max);
    // The point of smallest |g| so far: (g, w, tolerance there).
    let mut best = (f64::NAN, w, f64::NAN);
    let accepted = |best: (f64, f64, f64)| best.0.abs() <= best.2;
    for it in 0..100 {
        let (gw, dg, tol) = g(w)?;
        if gw.abs() < ROUND_OFF {
            return Ok(e_of(w));
        }
        if accepted(best) && gw.abs() >= best.0.abs() {
            // A step that no longer helps: |g| is at its round-off floor.
            return Ok(e_of(best.1));
        }
        if best.0.is_nan() || gw.abs() < best.0.abs() {
            best = (gw, w, tol);
        }
        if gw > 0.0 {
            hi = hi.min(w);
        } else {
            lo = lo.max(w);
        }
        let mut next = w - gw / dg;
        if !(next.is_finite() && next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - w).abs() < 1e-15 * (1.0 + w) && it > 3 {
            break;
        }
        w = next;
    }
    if accepted(best) {
        return Ok(e_of(best.1));
    }
    Err(ContactError::EccentricityNotConverged {
        ratio,
        residual: best.0,
        tolerance: best.2,
        iterations: 100,
    })
}

/// The elliptic Hertz law (eqs 16–18 / 38–39) for composite modulus `e_star` (Pa), gap `gap` and
/// overlap `delta` (m). For M = N this is eq 20/41 with e = 0.
pub fn elliptic_hertz(e_star: f64, gap: Gap, delta: f64) -> Result<EllipticContact, ContactError> {
    if !(e_star.is_finite() && e_star > 0.0) {
        return Err(ContactError::Modulus(e_star));
    }
    if !(delta.is_finite() && delta >= 0.0) {
        return Err(ContactError::Overlap(delta));
    }
    let pi = std::f64::consts::PI;
    if gap.is_circular() {
        let r = 0.5 / gap.m;
        let force = 4.0 / 3.0 * e_star * r.sqrt() * delta.powf(1.5);
        let a = (r * delta).sqrt();
        return Ok(finish(0.0, a, a, force, delta));
    }
    let e = eccentricity(gap)?;
    let i = Integrals::new(e, 0)?;
    let (i0, i1) = (i.i0[0], i.i1[0]);
    let force = 4.0 * pi / 3.0 * e_star * i1.sqrt() / i0.powf(1.5) / gap.m.sqrt() * delta.powf(1.5);
    let a1 = (3.0 * force * i1 / (4.0 * pi * e_star * gap.m)).cbrt();
    Ok(finish(
        e,
        a1,
        a1 * ((1.0 - e) * (1.0 + e)).sqrt(),
        force,
        delta,
    ))
}

fn finish(e: f64, a1: f64, a2: f64, force: f64, delta: f64) -> EllipticContact {
    let p0 = if force > 0.0 {
        3.0 * force / (2.0 * std::f64::consts::PI * a1 * a2)
    } else {
        0.0
    };
    let stiffness = if delta > 0.0 {
        1.5 * force / delta
    } else {
        0.0
    };
    EllipticContact {
        e,
        phi: 0.0,
        a1,
        a2,
        p0,
        force,
        stiffness,
    }
}

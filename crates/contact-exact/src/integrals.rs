//! The eccentricity integrals of eq 29 (and eq 15, their m = 0 members):
//!
//! I_{0,m}(e) = ∫₀^π cos 2mθ / Δ dθ,   I_{1,m}(e) = ∫₀^π sin²θ cos 2mθ / Δ³ dθ,
//! I_{2,m}(e) = ∫₀^π cos²θ cos 2mθ / Δ³ dθ,   I_{3,m}(e) = ∫₀^π sin 2θ sin 2mθ / Δ³ dθ,
//!
//! with Δ = (1 − e² cos²θ)^{1/2}.
//!
//! # Method and accuracy
//!
//! The integrands are analytic and π-periodic, with poles at θ = ±i·acosh(1/e). The trapezoid rule
//! with N points per period then converges like exp(−2N·acosh(1/e)); the cos 2mθ factor aliases
//! with the integrand's Fourier coefficient of order N − m, so N is chosen per e and per order for
//! a relative accuracy of about 1e-14: N = 16 + order near e = 0, N ≈ 130 at e = 0.99, N ≈ 380 at
//! e = 0.999. All integrands are symmetric under θ → π − θ, so only [0, π/2] is sampled (which
//! also keeps the nodes near the peak at θ = π exact). This is well conditioned at e → 0 (where
//! Barber's elliptic-integral form cancels) and stays accurate as e → 1, where I_0 grows like
//! 2 ln(4/√(1−e²)) (I_0 = 2K(e)), I_2 like 1/(1−e²) and I_1, I_3 logarithmically.
//! Above [`E_MAX`] the rule would need more than [`N_MAX`] points and the integrals return an
//! error instead. Tests: `tests/integrals.rs` (complete elliptic integrals by the AGM, a second
//! quadrature, and the e → 0 series).

use crate::error::ContactError;

/// Highest Fourier order the integrals are computed for.
pub const MAX_ORDER: usize = 16;
/// Largest number of trapezoid points used.
pub const N_MAX: usize = 1 << 15;
/// Largest eccentricity accepted: 1 − e = 1e-6, where the rule needs about 18 000 points.
pub const E_MAX: f64 = 1.0 - 1e-6;

/// I_{k,m}(e) for k = 0 … 3 and m = 0 … order (I_{3,0} = 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Integrals {
    /// e (0 when q < 0).
    pub e: f64,
    /// q = e² (may be negative, see [`Integrals::from_q`]).
    pub q: f64,
    pub order: usize,
    pub i0: [f64; MAX_ORDER + 1],
    pub i1: [f64; MAX_ORDER + 1],
    pub i2: [f64; MAX_ORDER + 1],
    pub i3: [f64; MAX_ORDER + 1],
}

/// Number of trapezoid points per period for a relative accuracy of about 1e-14 at eccentricity e.
pub fn points_for(e: f64) -> usize {
    points_for_q(e * e, 0)
}

/// The same for q = e², which may be negative (a2 > a1, used inside the exact solve), and Fourier
/// orders up to `order`.
pub fn points_for_q(q: f64, order: usize) -> usize {
    if q.abs() < 2.5e-3 {
        return (16 + order).next_multiple_of(8);
    }
    // Distance of the nearest pole of 1/(1 − q cos²θ) from the real θ axis.
    let d = if q > 0.0 {
        (1.0 / q.sqrt()).acosh()
    } else {
        (1.0 / (-q).sqrt()).asinh()
    };
    // exp(−2N·d) ≤ 1e-16 relative to the integrand's peak/mean ratio (≤ 1/(1 − q)).
    let target = 37.0 + (1.0 / (1.0 - q)).abs().ln().max(0.0);
    let n = (target / (2.0 * d)).ceil() as usize + 8 + order;
    n.next_multiple_of(8).clamp(16, N_MAX)
}

impl Integrals {
    /// All four families up to `order` at eccentricity e ∈ [0, E_MAX].
    pub fn new(e: f64, order: usize) -> Result<Self, ContactError> {
        if !(0.0..=E_MAX).contains(&e) {
            return Err(ContactError::Eccentricity(e));
        }
        Ok(Self::compute::<false>(e * e, (1.0 - e) * (1.0 + e), order)?.0)
    }

    /// The same as a function of q = e² ∈ [−10, E_MAX²]; q < 0 continues the integrals to
    /// ellipses whose x1 semi-axis is the shorter one (q = 1 − (a2/a1)²), used by the exact solve.
    pub fn from_q(q: f64, order: usize) -> Result<Self, ContactError> {
        Ok(Self::compute::<false>(q, 1.0 - q, order)?.0)
    }

    /// The integrals and their derivatives d/dq (q = e²) in one pass, for Newton's method:
    /// d(1 − q cos²θ)^{−p}/dq = p cos²θ (1 − q cos²θ)^{−p−1}.
    pub fn from_q_with_derivative(q: f64, order: usize) -> Result<(Self, Self), ContactError> {
        Self::compute::<true>(q, 1.0 - q, order)
    }

    /// `k2` = 1 − q, passed separately so that e → 1 loses no digits.
    fn compute<const DERIV: bool>(
        q: f64,
        k2: f64,
        order: usize,
    ) -> Result<(Self, Self), ContactError> {
        if !(-10.0..=E_MAX * E_MAX).contains(&q) {
            return Err(ContactError::Eccentricity(q.signum() * q.abs().sqrt()));
        }
        if order > MAX_ORDER {
            return Err(ContactError::Order(order));
        }
        let n = points_for_q(q, order);
        let e = q.max(0.0).sqrt();
        let zero = Integrals {
            e,
            q,
            order,
            i0: [0.0; MAX_ORDER + 1],
            i1: [0.0; MAX_ORDER + 1],
            i2: [0.0; MAX_ORDER + 1],
            i3: [0.0; MAX_ORDER + 1],
        };
        let (mut out, mut der) = (zero, zero);
        // 1 − q cos²θ = k'² + q sin²θ, without cancellation as e → 1. The integrands are even
        // about θ = π/2, so the N-point rule is the half-range sum with end weights ½.
        let dt = std::f64::consts::PI / n as f64;
        let half = n / 2;
        let (sd, cd) = dt.sin_cos();
        let (mut c, mut s) = (1.0_f64, 0.0_f64);
        // Rotation steps accumulate about j·1e-16 of error; for long rules take sin_cos directly.
        let direct = n > 128;
        for j in 0..=half {
            if direct {
                (s, c) = (j as f64 * dt).sin_cos();
            }
            let wj = if j == 0 || j == half { 1.0 } else { 2.0 };
            let cc = c * c;
            let ss = s * s;
            let inv = 1.0 / (k2 + q * ss);
            let w1 = wj * inv.sqrt();
            let w3 = w1 * inv;
            // cos 2θ, sin 2θ, then cos 2mθ, sin 2mθ by the angle-addition recurrence.
            let (c2, s2) = (cc - ss, 2.0 * s * c);
            let (mut cm, mut sm) = (1.0_f64, 0.0_f64);
            let (a1, a2, a3) = (ss * w3, cc * w3, s2 * w3);
            // Derivative weights: ½ cos²θ Δ⁻³ and 3/2 cos²θ Δ⁻⁵ times the numerators.
            let (d0, d5) = (0.5 * cc * w3, 1.5 * cc * w3 * inv);
            let (b1, b2, b3) = (ss * d5, cc * d5, s2 * d5);
            for m in 0..=order {
                out.i0[m] += cm * w1;
                out.i1[m] += cm * a1;
                out.i2[m] += cm * a2;
                out.i3[m] += sm * a3;
                if DERIV {
                    der.i0[m] += cm * d0;
                    der.i1[m] += cm * b1;
                    der.i2[m] += cm * b2;
                    der.i3[m] += sm * b3;
                }
                (cm, sm) = (cm * c2 - sm * s2, sm * c2 + cm * s2);
            }
            (c, s) = (c * cd - s * sd, s * cd + c * sd);
        }
        for v in [&mut out, &mut der] {
            for m in 0..=order {
                v.i0[m] *= dt;
                v.i1[m] *= dt;
                v.i2[m] *= dt;
                v.i3[m] *= dt;
            }
        }
        Ok((out, der))
    }
}

//! The exact contact law of two anisotropic bodies (§3.2.2, eqs 28–34, Appendix C): from the summed
//! Fourier coefficients a_m = a_m^{B1} + a_m^{B2}, b_m = b_m^{B1} + b_m^{B2} of the Green's functions
//! (eq 28), solve eqs 33a–b for the eccentricity e and the angle φ of the contact ellipse, then the
//! force from eq 34, a1 from eq 32a and p0 from eq 9.
//!
//! # Solve
//!
//! The unknowns are (w, φ) with w = −ln(1 − e²): w ∈ ℝ maps onto e² ∈ (−∞, 1), so the solve never
//! meets the boundaries e = 0 or e = 1, and e² < 0 (the x1 semi-axis being the shorter one) is the
//! same ellipse as e'² = −e²/(1 − e²) at φ + π/2, to which it is converted at the end. φ is left
//! unconstrained and wrapped into [−π/2, π/2) afterwards (Appendix C).
//!
//! 1. A coarse global search of f̂1² + f̂2² (the residuals of eq 33 scaled by N·a₀·(I₁ + I₂)) on
//!    9 values of e in [0, 0.99] × 16 values of φ in [−π/2, π/2). The grid extends well beyond
//!    Appendix C's e ≤ 0.8, which misses the roots near e ≈ 0.95 of e_g = 0.9 (docs/errata.md).
//! 2. Newton's method with a backtracking line search from the three best grid points (Jacobian:
//!    analytic in w from dI/dq, a forward difference in φ), to |f̂| < [`RESIDUAL_TOLERANCE`].
//! 3. If all three fail, argmin's Nelder–Mead on ln(f̂1² + f̂2²) (Appendix C's objective) from the
//!    best grid point, then Newton again. If that fails too the result is an error carrying the
//!    residuals — never a plausible number.
//!
//! Where φ is undetermined (a circular gap and Green's functions with no angular dependence, all
//! |a_m|, |b_m| for m ≥ 1 below 1e-10 a₀) the result says so and uses φ = 0, e = 0.

use aniso_elastic::fourier::FourierCoefficients;
use aniso_elastic::{ContactBasis, HalfSpace, Quadrature};

use crate::elliptic::{EllipticContact, Gap};
use crate::error::ContactError;
use crate::integrals::{Integrals, E_MAX, MAX_ORDER};

/// Largest scaled residual |f̂1|, |f̂2| of eq 33 accepted as converged.
pub const RESIDUAL_TOLERANCE: f64 = 1e-12;
/// Relative angular content Σ_{m≥1}(|a_m| + |b_m|)/a₀ below which φ is undetermined for M = N.
pub const ISOTROPY_THRESHOLD: f64 = 1e-10;

/// Settings of the Green's function expansion used by [`exact_law`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactSettings {
    /// Highest Fourier order m kept in eq 28.
    pub order: usize,
    /// Quadrature of h(θ); `n_theta` must exceed 2 · order.
    pub quadrature: Quadrature,
}

impl Default for ExactSettings {
    /// Order 8 from 32 θ samples: the force changes by less than 1e-9 relative beyond it for the
    /// built-in crystals (see `tests/exact.rs`, `fourier_truncation_converges`).
    fn default() -> Self {
        Self {
            order: 8,
            quadrature: Quadrature {
                n_theta: 32,
                n_gamma: 24,
            },
        }
    }
}

/// The exact solution.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ExactContact {
    pub contact: EllipticContact,
    /// Largest relative residual of eqs 32a–d at the returned solution.
    pub residual: f64,
    /// False when φ is undetermined (then φ = 0 is reported).
    pub phi_determined: bool,
    /// Newton iterations of the successful start.
    pub iterations: usize,
}

/// The sums of eq 28 at one (e, φ).
#[derive(Clone, Copy, Debug)]
struct Sums {
    sa0: f64,
    sa1: f64,
    sa2: f64,
    sb3: f64,
}

struct Problem<'a> {
    c: &'a FourierCoefficients,
    m: f64,
    n: f64,
}

fn q_of_w(w: f64) -> f64 {
    -(-w).exp_m1()
}

const W_MIN: f64 = -2.0;

fn w_max() -> f64 {
    -(1.0 - E_MAX * E_MAX).ln()
}

impl Problem<'_> {
    fn sums(&self, ints: &Integrals, phi: f64) -> Sums {
        let c = self.c;
        let mut s = Sums {
            sa0: c.a[0] * ints.i0[0],
            sa1: c.a[0] * ints.i1[0],
            sa2: c.a[0] * ints.i2[0],
            sb3: 0.0,
        };
        // cos 2mφ, sin 2mφ by the angle-addition recurrence from one sin_cos.
        let (s2, c2) = (2.0 * phi).sin_cos();
        let (mut cs, mut sn) = (1.0_f64, 0.0_f64);
        for m in 1..=c.order() {
            (cs, sn) = (cs * c2 - sn * s2, sn * c2 + cs * s2);
            let am = c.a[m] * cs + c.b[m] * sn;
            let bm = -c.a[m] * sn + c.b[m] * cs;
            s.sa0 += am * ints.i0[m];
            s.sa1 += am * ints.i1[m];
            s.sa2 += am * ints.i2[m];
            s.sb3 += bm * ints.i3[m];
        }
        s
    }

    /// Curvatures of eq 31: (M cos²φ + N sin²φ, M sin²φ + N cos²φ, (M − N) sin 2φ).
    fn curvatures(&self, phi: f64) -> (f64, f64, f64) {
        let (s, c) = phi.sin_cos();
        (
            self.m * c * c + self.n * s * s,
            self.m * s * s + self.n * c * c,
            (self.m - self.n) * 2.0 * s * c,
        )
    }

    /// Scaled residuals (f̂1, f̂2) of eqs 33a–b.
    fn residual(&self, ints: &Integrals, phi: f64) -> [f64; 2] {
        let (u, scale) = self.unscaled(ints, phi);
        [u[0] / scale, u[1] / scale]
    }

    /// Residuals of eqs 33a–b before scaling, and the scale N·a₀·(I₁ + I₂).
    fn unscaled(&self, ints: &Integrals, phi: f64) -> ([f64; 2], f64) {
        let s = self.sums(ints, phi);
        let (p, q, d) = self.curvatures(phi);
        let scale = self.n * self.c.a[0] * (ints.i1[0] + ints.i2[0]);
        ([d * s.sa2 - q * s.sb3, p * s.sa2 - q * s.sa1], scale)
    }

    fn residual_at(&self, w: f64, phi: f64) -> Result<[f64; 2], ContactError> {
        Ok(self.residual(&Integrals::from_q(q_of_w(w), self.c.order())?, phi))
    }

    /// Scaled residuals and their derivative d/dw (analytic, from dI/dq).
    fn residual_and_dw(
        &self,
        w: f64,
        phi: f64,
    ) -> Result<([f64; 2], [f64; 2], Integrals), ContactError> {
        let q = q_of_w(w);
        let (ints, der) = Integrals::from_q_with_derivative(q, self.c.order())?;
        let (u, scale) = self.unscaled(&ints, phi);
        // The residuals are linear in the integrals, so du/dq uses the derivative integrals.
        let (du, dscale) = self.unscaled(&der, phi);
        let dqdw = 1.0 - q;
        let r = [u[0] / scale, u[1] / scale];
        let dr = [
            (du[0] - r[0] * dscale) / scale * dqdw,
            (du[1] - r[1] * dscale) / scale * dqdw,
        ];
        Ok((r, dr, ints))
    }

    /// Newton's method with backtracking from (w, φ). Returns (w, φ, |f̂|∞, iterations).
    fn newton(&self, mut w: f64, mut phi: f64) -> Result<(f64, f64, f64, usize), ContactError> {
        let norm = |r: [f64; 2]| r[0].abs().max(r[1].abs());
        let (mut r, mut rw, mut ints) = self.residual_and_dw(w, phi)?;
        for it in 0..60 {
            if norm(r) < RESIDUAL_TOLERANCE {
                return Ok((w, phi, norm(r), it));
            }
            // The φ-derivative by a forward difference reuses the integrals (they depend on e
            // only); the w-derivative is analytic.
            let hp = 1e-7;
            let rp = self.residual(&ints, phi + hp);
            let j = [[rw[0], (rp[0] - r[0]) / hp], [rw[1], (rp[1] - r[1]) / hp]];
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if !det.is_finite() || det == 0.0 {
                break;
            }
            let mut dw = -(j[1][1] * r[0] - j[0][1] * r[1]) / det;
            let mut dp = -(-j[1][0] * r[0] + j[0][0] * r[1]) / det;
            // Trust region: at most 1 in w and 0.4 rad in φ per step.
            let shrink = (1.0_f64)
                .min(1.0 / dw.abs().max(1e-300))
                .min(0.4 / dp.abs().max(1e-300));
            dw *= shrink;
            dp *= shrink;
            let mut t = 1.0;
            let mut accepted = false;
            for _ in 0..30 {
                let wn = (w + t * dw).clamp(W_MIN, w_max());
                let pn = phi + t * dp;
                let (rn, rwn, ints_n) = self.residual_and_dw(wn, pn)?;
                if norm(rn) < (1.0 - 1e-4 * t) * norm(r) {
                    w = wn;
                    phi = pn;
                    r = rn;
                    rw = rwn;
                    ints = ints_n;
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        Ok((w, phi, norm(r), 60))
    }
}

/// Nelder–Mead on ln(f̂1² + f̂2²) (Appendix C's objective), for argmin.
struct LogObjective<'a, 'b>(&'a Problem<'b>);

impl argmin::core::CostFunction for LogObjective<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Self::Param) -> Result<f64, argmin::core::Error> {
        let w = p[0].clamp(W_MIN, w_max());
        let r = self
            .0
            .residual_at(w, p[1])
            .map_err(|e| argmin::core::Error::msg(e.to_string()))?;
        Ok((r[0] * r[0] + r[1] * r[1] + 1e-300).ln())
    }
}

fn nelder_mead(problem: &Problem, w: f64, phi: f64) -> Option<(f64, f64)> {
    use argmin::core::{Executor, State};
    use argmin::solver::neldermead::NelderMead;
    let simplex = vec![vec![w, phi], vec![w + 0.3, phi], vec![w, phi + 0.2]];
    let solver = NelderMead::new(simplex).with_sd_tolerance(1e-10).ok()?;
    let res = Executor::new(LogObjective(problem), solver)
        .configure(|s| s.max_iters(400))
        .run()
        .ok()?;
    let best = res.state().get_best_param()?.clone();
    Some((best[0], best[1]))
}

/// Wraps an angle into [−π/2, π/2).
pub fn wrap_half_pi(phi: f64) -> f64 {
    let pi = std::f64::consts::PI;
    phi - pi * ((phi + 0.5 * pi) / pi).floor()
}

/// Solves the exact law for the summed coefficients `c` (a_m(0), b_m(0) in the contact frame whose
/// x axis is the gap's, 1/Pa), gap `gap` and overlap `delta` (m).
pub fn solve_exact(
    c: &FourierCoefficients,
    gap: Gap,
    delta: f64,
) -> Result<ExactContact, ContactError> {
    if !(delta.is_finite() && delta >= 0.0) {
        return Err(ContactError::Overlap(delta));
    }
    if c.order() > MAX_ORDER {
        return Err(ContactError::Order(c.order()));
    }
    if !(c.a[0].is_finite() && c.a[0] > 0.0) || c.a.iter().chain(&c.b).any(|v| !v.is_finite()) {
        return Err(ContactError::Fourier(format!(
            "need finite coefficients with a0 > 0, got a0 = {}",
            c.a[0]
        )));
    }
    let problem = Problem {
        c,
        m: gap.m,
        n: gap.n,
    };
    let angular: f64 = (1..=c.order())
        .map(|m| c.a[m].abs() + c.b[m].abs())
        .sum::<f64>()
        / c.a[0];

    let (w, phi, iterations, determined) = if gap.is_circular() && angular < ISOTROPY_THRESHOLD {
        (0.0, 0.0, 0, false)
    } else {
        let (w, phi, it) = global_then_newton(&problem)?;
        (w, phi, it, true)
    };
    // Convert e² < 0 to the major-axis convention.
    let q = q_of_w(w);
    let (q, phi) = if q < 0.0 {
        (-q / (1.0 - q), phi + 0.5 * std::f64::consts::PI)
    } else {
        (q, phi)
    };
    let phi = wrap_half_pi(phi);
    finish(&problem, q, phi, delta, iterations, determined)
}

fn global_then_newton(problem: &Problem) -> Result<(f64, f64, usize), ContactError> {
    let pi = std::f64::consts::PI;
    let e_grid = [0.0, 0.3, 0.5, 0.65, 0.78, 0.87, 0.93, 0.97, 0.99];
    let n_phi = 16;
    let mut cand: Vec<(f64, f64, f64)> = Vec::with_capacity(e_grid.len() * n_phi);
    for &e in &e_grid {
        let ints = Integrals::new(e, problem.c.order())?;
        let w = -(1.0 - e * e).ln();
        for k in 0..n_phi {
            let phi = -0.5 * pi + pi * k as f64 / n_phi as f64;
            let r = problem.residual(&ints, phi);
            cand.push((r[0] * r[0] + r[1] * r[1], w, phi));
        }
    }
    cand.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best: Option<(f64, f64, f64)> = None;
    for &(_, w0, phi0) in cand.iter().take(3) {
        let (w, phi, res, it) = problem.newton(w0, phi0)?;
        if res < RESIDUAL_TOLERANCE {
            return Ok((w, phi, it));
        }
        if best.is_none_or(|b| res < b.2) {
            best = Some((w, phi, res));
        }
    }
    let (_, w0, phi0) = cand[0];
    if let Some((w1, p1)) = nelder_mead(problem, w0, phi0) {
        let (w, phi, res, it) = problem.newton(w1.clamp(W_MIN, w_max()), p1)?;
        if res < RESIDUAL_TOLERANCE {
            return Ok((w, phi, it));
        }
        if best.is_none_or(|b| res < b.2) {
            best = Some((w, phi, res));
        }
    }
    let (w, phi, _) = best.expect("at least one start was tried");
    let r = problem.residual_at(w, phi)?;
    Err(ContactError::ExactNotConverged {
        f1: r[0],
        f2: r[1],
        e: q_of_w(w).max(0.0).sqrt(),
        phi: wrap_half_pi(phi),
        detail: "Newton from the 3 best grid points and Nelder–Mead all failed".into(),
    })
}

/// Force (eq 34), a1 (eq 32a), a2, p0 (eq 9) and the residuals of eqs 32a–d at (q = e², φ).
fn finish(
    problem: &Problem,
    q: f64,
    phi: f64,
    delta: f64,
    iterations: usize,
    phi_determined: bool,
) -> Result<ExactContact, ContactError> {
    let e = q.max(0.0).sqrt();
    let ints = Integrals::new(e, problem.c.order())?;
    let s = problem.sums(&ints, phi);
    let (p, qq, d) = problem.curvatures(phi);
    // The shape is independent of δ; residuals are evaluated at δ = 1 m when δ = 0.
    let force_at =
        |delta: f64| 4.0 / 3.0 * s.sa1.sqrt() / s.sa0.powf(1.5) / p.sqrt() * delta.powf(1.5);
    let dref = if delta > 0.0 { delta } else { 1.0 };
    let fref = force_at(dref);
    let a1ref = 3.0 * fref * s.sa0 / (4.0 * dref);
    let k = 3.0 * fref / (4.0 * a1ref.powi(3));
    let residual = [
        ((3.0 * fref * s.sa0 / (4.0 * a1ref) - dref) / dref).abs(),
        ((k * s.sa1 - p) / problem.n).abs(),
        ((k * s.sa2 - qq) / problem.n).abs(),
        ((k * s.sb3 - d) / problem.n).abs(),
    ]
    .into_iter()
    .fold(0.0_f64, f64::max);
    let force = force_at(delta);
    let a1 = if delta > 0.0 {
        a1ref * (delta / dref).sqrt()
    } else {
        0.0
    };
    let a2 = a1 * (1.0 - q).sqrt();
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
    if !(force.is_finite() && residual.is_finite()) {
        return Err(ContactError::ExactNotConverged {
            f1: f64::NAN,
            f2: f64::NAN,
            e,
            phi,
            detail: "non-finite force".into(),
        });
    }
    Ok(ExactContact {
        contact: EllipticContact {
            e,
            phi,
            a1,
            a2,
            p0,
            force,
            stiffness,
        },
        residual,
        phi_determined,
        iterations,
    })
}

/// One body of an exact contact: its half-space and the contact frame in its crystal components
/// (x the gap's first axis, n from body 1 to body 2 — the same physical directions for both bodies).
pub struct ContactBody<'a> {
    pub half_space: &'a HalfSpace,
    pub basis: ContactBasis,
}

/// Summed Fourier coefficients (eq 28) of one or two bodies (a rigid body contributes nothing).
pub fn summed_coefficients(
    bodies: &[ContactBody],
    settings: ExactSettings,
) -> Result<FourierCoefficients, ContactError> {
    let mut sum: Option<FourierCoefficients> = None;
    for b in bodies {
        let c = b
            .half_space
            .fourier(&b.basis, settings.order, settings.quadrature)?;
        sum = Some(match sum {
            None => c,
            Some(s) => s.add(&c),
        });
    }
    sum.ok_or_else(|| ContactError::Fourier("at least one elastic body is needed".into()))
}

/// The exact law end to end: Fourier coefficients of the bodies, then [`solve_exact`].
pub fn exact_law(
    bodies: &[ContactBody],
    gap: Gap,
    delta: f64,
    settings: ExactSettings,
) -> Result<ExactContact, ContactError> {
    solve_exact(&summed_coefficients(bodies, settings)?, gap, delta)
}

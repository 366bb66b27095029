//! Errors of the contact laws. A failed solve reports the residuals it reached, never a plausible
//! number.

/// What can go wrong evaluating a contact law.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContactError {
    #[error("eccentricity {0} is outside [0, 1 - 1e-6]")]
    Eccentricity(f64),
    #[error("Fourier order {0} exceeds the supported {max}", max = crate::integrals::MAX_ORDER)]
    Order(usize),
    #[error("gap coefficients must be finite with 0 < M <= N (1/m), got M = {m}, N = {n}")]
    Gap { m: f64, n: f64 },
    #[error("overlap must be finite and non-negative (m), got {0}")]
    Overlap(f64),
    #[error("modulus must be finite and positive (Pa), got {0}")]
    Modulus(f64),
    #[error(
        "the eccentricity equation did not converge for N/M = {ratio}: residual {residual:e} \
         (tolerance {tolerance:e}) after {iterations} iterations"
    )]
    EccentricityNotConverged {
        ratio: f64,
        residual: f64,
        tolerance: f64,
        iterations: usize,
    },
    #[error(
        "the exact (e, phi) solve did not converge: residuals of eq 33 f1 = {f1:e}, f2 = {f2:e} \
         (relative) at e = {e}, phi = {phi} rad; {detail}"
    )]
    ExactNotConverged {
        f1: f64,
        f2: f64,
        e: f64,
        phi: f64,
        detail: String,
    },
    #[error("Fourier coefficients are invalid: {0}")]
    Fourier(String),
    #[error(transparent)]
    Elastic(#[from] aniso_elastic::ElasticError),
}

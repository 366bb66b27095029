//! Fourier coefficients of the polar Green's function (eqs 26–27):
//! h(θ; φ) = Σ_m a_m(φ) cos 2mθ + Σ_m b_m(φ) sin 2mθ, with a_m(φ), b_m(φ) obtained from
//! a_m(0), b_m(0) by the rotation of eq 27 because h(θ; φ) = h(θ + φ; 0).

use crate::error::ElasticError;
use crate::green::{ContactBasis, HalfSpace, Quadrature};

/// a_m, b_m for m = 0 … order (b_0 = 0), units 1/Pa.
#[derive(Clone, Debug, PartialEq)]
pub struct FourierCoefficients {
    pub a: Vec<f64>,
    pub b: Vec<f64>,
}

impl FourierCoefficients {
    /// The highest order m kept.
    pub fn order(&self) -> usize {
        self.a.len() - 1
    }

    /// Coefficients from samples h(θ_j), θ_j = jπ/N, by the discrete Fourier transform (the
    /// trapezoid rule on one period). `order` must be below N/2 so that no coefficient aliases.
    pub fn from_samples(h: &[f64], order: usize) -> Result<Self, ElasticError> {
        let n = h.len();
        if 2 * order >= n {
            return Err(ElasticError::InvalidQuadrature(format!(
                "Fourier order {order} needs more than {} θ samples, got {n}",
                2 * order
            )));
        }
        let dt = std::f64::consts::PI / n as f64;
        let mut a = vec![0.0; order + 1];
        let mut b = vec![0.0; order + 1];
        for (j, &hj) in h.iter().enumerate() {
            let t = j as f64 * dt;
            a[0] += hj;
            for m in 1..=order {
                let (s, c) = (2.0 * m as f64 * t).sin_cos();
                a[m] += hj * c;
                b[m] += hj * s;
            }
        }
        a[0] /= n as f64;
        for m in 1..=order {
            a[m] *= 2.0 / n as f64;
            b[m] *= 2.0 / n as f64;
        }
        Ok(Self { a, b })
    }

    /// The coefficients a_m(φ), b_m(φ) of eq 27 for axes rotated by φ (rad).
    pub fn rotated(&self, phi: f64) -> Self {
        let mut a = self.a.clone();
        let mut b = self.b.clone();
        for m in 1..=self.order() {
            let (s, c) = (2.0 * m as f64 * phi).sin_cos();
            a[m] = self.a[m] * c + self.b[m] * s;
            b[m] = -self.a[m] * s + self.b[m] * c;
        }
        Self { a, b }
    }

    /// The truncated series at θ (rad).
    pub fn eval(&self, theta: f64) -> f64 {
        let mut v = self.a[0];
        for m in 1..=self.order() {
            let (s, c) = (2.0 * m as f64 * theta).sin_cos();
            v += self.a[m] * c + self.b[m] * s;
        }
        v
    }

    /// Term-by-term sum (eq 28: a_m = a_m^{B1} + a_m^{B2}); both must have the same order.
    pub fn add(&self, other: &Self) -> Self {
        assert_eq!(self.order(), other.order(), "Fourier orders differ");
        Self {
            a: self.a.iter().zip(&other.a).map(|(x, y)| x + y).collect(),
            b: self.b.iter().zip(&other.b).map(|(x, y)| x + y).collect(),
        }
    }
}

impl HalfSpace {
    /// a_m(0), b_m(0) for m = 0 … order, in the contact basis `basis` (θ from its x axis).
    pub fn fourier(
        &self,
        basis: &ContactBasis,
        order: usize,
        quad: Quadrature,
    ) -> Result<FourierCoefficients, ElasticError> {
        FourierCoefficients::from_samples(&self.h_samples(basis, quad), order)
    }
}

//! # contact-exact
//!
//! The normal contact law of two elastically anisotropic bodies with an elliptic gap, after
//! Mowlavi & Kamrin (2021), §3 and Appendix C:
//!
//! - [`integrals`]: the eccentricity integrals I_{k,m}(e) of eqs 15 and 29;
//! - [`elliptic`]: the elliptic Hertz law (eqs 16–20), which is also the truncated and ad hoc laws
//!   (eqs 38–41) given their moduli;
//! - [`exact`]: the exact law, eqs 28–34 — the (e, φ) solve, then F, a1, a2, p0;
//! - [`study`]: the mean relative error of eq 50 over the hemisphere;
//! - [`sampling`]: the stereographic projection and the square raster of the polar maps (§5.2.1).
//!
//! SI units throughout: N, m, Pa; gap coefficients M, N in 1/m.

pub mod elliptic;
pub mod error;
pub mod exact;
pub mod integrals;
pub mod sampling;
pub mod study;

pub use elliptic::{elliptic_hertz, EllipticContact, Gap};
pub use error::ContactError;
pub use exact::{exact_law, solve_exact, ContactBody, ExactContact, ExactSettings};
pub use integrals::Integrals;

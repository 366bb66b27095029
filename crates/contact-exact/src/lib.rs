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
//!
//! A steel sphere of radius 5 mm pressed 100 nm into a rigid flat: the exact law of an isotropic
//! body is Hertz's F = (4/3) E* √R δ^{3/2} with E* = E/(1 − ν²) (eq 20).
//!
//! ```
//! use aniso_elastic::{ContactBasis, HalfSpace, Material};
//! use contact_exact::{exact_law, ContactBody, ExactSettings, Gap};
//! use glam::DVec3;
//!
//! let steel = Material::builtin("steel").unwrap();
//! let half_space = HalfSpace::new(&steel.stiffness);
//! let body = ContactBody { half_space: &half_space, basis: ContactBasis::from_normal(DVec3::Z).unwrap() };
//! let (r, delta) = (5e-3, 100e-9);
//! let gap = Gap::new(0.5 / r, 0.5 / r).unwrap(); // a sphere: M = N = 1/(2R)
//! let exact = exact_law(&[body], gap, delta, ExactSettings::default()).unwrap();
//!
//! let e_star = 200e9 / (1.0 - 0.3f64 * 0.3);
//! let hertz = 4.0 / 3.0 * e_star * r.sqrt() * delta.powf(1.5);
//! assert!((exact.contact.force / hertz - 1.0).abs() < 1e-9);
//! ```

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

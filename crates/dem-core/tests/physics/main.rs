//! Physics checks of the engine against closed forms (Hertz impact, Johnson 1985 §11.4; Chung &
//! Ooi 2011 tests 1–2), conservation laws, the brute-force neighbour search, settling, determinism
//! and the diagnostics, one module per theme.

mod determinism;
mod diagnostics;
mod impacts;
mod modulus_reuse;
mod neighbours;
mod packings;
mod support;

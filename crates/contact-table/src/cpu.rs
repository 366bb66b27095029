//! The workspace's one CPU-dispatch point: whether the SIMD (AVX2 + FMA) kernels run.
//!
//! Every kernel with an AVX2 + FMA compilation (the table lookups of [`crate::grid`], the
//! rotations of [`crate::batch`], and dem-core's contact detection and integrator) asks
//! [`simd`] before taking it, so one switch selects the portable path everywhere:
//!
//! - set the environment variable `ANISO_DEM_PORTABLE=1` before the first lookup, or
//! - call [`force_portable`]`(true)` from the program.
//!
//! Why: the f64 SIMD lookups evaluate the same polynomials with fused multiply-adds, so they
//! differ from the portable ones in the last bits (within 1e-15 relative; the single-precision
//! batch within 3e-7). A run on a CPU without AVX2 takes the portable path; forcing it on a
//! CPU with AVX2 reproduces that run to the bit. dem-core's own AVX2 compilations give the same
//! bits as their portable twins, so for dem-core the switch changes speed only.

use std::sync::atomic::{AtomicU8, Ordering};

/// Not yet decided.
const UNKNOWN: u8 = 0;
/// AVX2 and FMA detected and not switched off.
const SIMD: u8 = 1;
/// The portable kernels: no AVX2 + FMA, or forced.
const PORTABLE: u8 = 2;

static STATE: AtomicU8 = AtomicU8::new(UNKNOWN);

/// The environment variable that forces the portable kernels when set to `1`, `true` or `yes`.
pub const PORTABLE_ENV: &str = "ANISO_DEM_PORTABLE";

/// Whether the AVX2 + FMA kernels run: the CPU has both and neither [`PORTABLE_ENV`] nor
/// [`force_portable`] switched them off. One relaxed atomic load after the first call.
#[inline(always)]
pub fn simd() -> bool {
    match STATE.load(Ordering::Relaxed) {
        SIMD => true,
        PORTABLE => false,
        _ => decide(),
    }
}

#[cold]
fn decide() -> bool {
    let forced = std::env::var(PORTABLE_ENV)
        .map(|v| matches!(v.trim().to_ascii_lowercase().as_str(), "1" | "true" | "yes"))
        .unwrap_or(false);
    let on = !forced && detected();
    STATE.store(if on { SIMD } else { PORTABLE }, Ordering::Relaxed);
    on
}

/// Whether this CPU has AVX2 and FMA, whatever the switch says.
pub fn detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Force the portable kernels (`true`) or return to detection (`false`, which still honours
/// [`PORTABLE_ENV`]). Takes effect for every lookup that starts after the call, on every thread;
/// switch it before a run, not during one, or a run mixes the two paths' last bits.
pub fn force_portable(on: bool) {
    STATE.store(if on { PORTABLE } else { UNKNOWN }, Ordering::Relaxed);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The switch and detection agree; forcing and releasing it work. (One test: the state is
    /// process-wide.)
    #[test]
    fn forcing_the_portable_path_and_releasing_it() {
        force_portable(true);
        assert!(!simd());
        force_portable(false);
        let env_forced = std::env::var(PORTABLE_ENV).is_ok_and(|v| v == "1");
        assert_eq!(simd(), detected() && !env_forced);
    }
}

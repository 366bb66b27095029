//! # scenarios
//!
//! The paper's DEM applications (§6.2–6.3): [`pyramid`], the static force distribution in a
//! square-based pyramid of zirconia spheres, [`chain`], the tunable granular chain,
//! [`compression`], the uniaxial compression of a randomly oriented frictional quartz assembly
//! with anisotropic and with isotropic (Voigt–Reuss–Hill) contact laws (the paper's second
//! avenue, §7), and [`orientation`], how the crystal orientations
//! of the scenes are found from the contact-modulus map. Outputs: SVG figures (drawn with
//! `svg-plot` by the binaries), CSV and JSON.
//!
//! The chain's pass bands (eqs 68–70) reduce, for equal contact stiffnesses κ, to those of a
//! uniform chain folded four times: mω² = 2κ(1 − cos q), so the spectrum reaches
//! f_max = √(κ/m)/π with no gap between the four bands.
//!
//! ```
//! use scenarios::chain::pass_bands;
//!
//! let (kappa, m) = (2.0e7, 1.5e-3); // N/m, kg
//! let bands = pass_bands([kappa; 3], m); // [f_low, f_high] in Hz, four branches
//! let f_max = (kappa / m).sqrt() / std::f64::consts::PI;
//! assert!((bands[3][1] / f_max - 1.0).abs() < 1e-9);
//! for b in 0..3 {
//!     assert!((bands[b][1] - bands[b + 1][0]).abs() < 1e-9 * f_max); // no gap
//! }
//! ```

pub mod chain;
pub mod compression;
pub mod orientation;
pub mod pyramid;
pub mod record;
pub mod scene;

pub use record::RunRecord;

use std::sync::Arc;

use aniso_elastic::Material;
use contact_table::{Law, ModulusTable, TableStore};

/// A scene binary's exit: its error printed as a message (`error: …` with its causes), never as
/// the `Debug` form, which turns into a backtrace when `RUST_BACKTRACE` is set in the user's
/// environment. Expected failures are messages; a panic still prints its backtrace.
pub fn exit_with(result: anyhow::Result<()>) -> std::process::ExitCode {
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// Creates the output directory `dir` if needed and checks that files can be written into it
/// (by creating and removing a probe file), so that a run fails before computing, naming the
/// directory, instead of after its first results with an OS message that names no path.
pub fn writable_dir(dir: &std::path::Path) -> anyhow::Result<()> {
    use anyhow::Context;
    std::fs::create_dir_all(dir)
        .with_context(|| format!("output directory {}: cannot create it", dir.display()))?;
    let probe = dir.join(format!(".aniso-dem-write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .with_context(|| format!("output directory {}: cannot write into it", dir.display()))?;
    std::fs::remove_file(&probe).with_context(|| {
        format!(
            "output directory {}: cannot remove {}",
            dir.display(),
            probe.display()
        )
    })
}

/// Writes `bytes` to `path` so that a reader never sees a partial file and an interrupted run
/// never destroys the previous one: into a temporary file beside it (same directory, so the
/// rename cannot cross file systems), flushed to disk, then renamed over `path`. Errors name the
/// path.
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> anyhow::Result<()> {
    use anyhow::Context;
    use std::io::Write;
    let name = path
        .file_name()
        .with_context(|| format!("{}: not a file path", path.display()))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e).with_context(|| format!("writing {}", path.display()));
    }
    Ok(())
}

/// The contact model of a material for dem-core: the isotropic closed form (the truncated law's
/// modulus, the same along every direction), or its truncated-law table from
/// [`TableStore::new`] as [`truncated_table`] finds it.
pub fn material_model(m: &Material) -> anyhow::Result<dem_core::MaterialModel> {
    use aniso_elastic::symmetry::Symmetry;
    if m.symmetry == Symmetry::Isotropic {
        let e = aniso_elastic::Body::new(&m.stiffness)
            .truncated_modulus(glam::DVec3::Z, aniso_elastic::Quadrature::DEFAULT)?;
        return Ok(dem_core::MaterialModel::Isotropic { e_star: e });
    }
    Ok(dem_core::MaterialModel::Table(truncated_table(m)?))
}

/// The truncated-law table of a material from [`TableStore::new`] (`$ANISO_DEM_TABLES`, then the
/// committed `tables/`), checked against the material; generated, with a message on stderr, only
/// if no file is found. A damaged or mismatched file is an error.
pub fn truncated_table(m: &Material) -> anyhow::Result<Arc<ModulusTable>> {
    Ok(Arc::new(TableStore::new().load(m, Law::Truncated)?))
}

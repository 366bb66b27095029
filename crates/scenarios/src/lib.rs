//! # scenarios
//!
//! The paper's DEM applications (§6.2–6.3): [`pyramid`], the static force distribution in a
//! square-based pyramid of zirconia spheres, [`chain`], the tunable granular chain, and
//! [`orientation`], how the crystal orientations
//! of the scenes are found from the contact-modulus map. Outputs: SVG figures (drawn with
//! `svg-plot` by the binaries), CSV and JSON.

pub mod chain;
pub mod orientation;
pub mod pyramid;

use std::sync::Arc;

use aniso_elastic::{Material, Quadrature};
use contact_table::{format, Law, ModulusTable};

/// The truncated-law table of a material: the committed one if it matches, else generated.
pub fn truncated_table(m: &Material) -> anyhow::Result<Arc<ModulusTable>> {
    let committed = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tables")
        .join(format::file_name(&m.name, Law::Truncated));
    if let Ok(t) = format::read(&committed) {
        if t.check(m, Law::Truncated).is_ok() {
            return Ok(Arc::new(t));
        }
    }
    Ok(Arc::new(ModulusTable::generate(
        m,
        Law::Truncated,
        Law::Truncated.default_grid(),
        Quadrature::DEFAULT,
        &|_, _| {},
    )?))
}

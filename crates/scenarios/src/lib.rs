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

use aniso_elastic::Material;
use contact_table::{Law, ModulusTable, TableStore};

/// The truncated-law table of a material from [`TableStore::new`] (`$ANISO_DEM_TABLES`, then the
/// committed `tables/`), checked against the material; generated, with a message on stderr, only
/// if no file is found. A damaged or mismatched file is an error.
pub fn truncated_table(m: &Material) -> anyhow::Result<Arc<ModulusTable>> {
    Ok(Arc::new(TableStore::new().load(m, Law::Truncated)?))
}

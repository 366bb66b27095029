//! Errors of table generation and loading: every failure names what is wrong with the file.

/// What a missing table needs, after the paths searched.
#[cfg(feature = "generate")]
const NOT_FOUND_HINT: &str = " (`cargo xtask gen-tables` writes the built-in materials' tables)";
#[cfg(not(feature = "generate"))]
const NOT_FOUND_HINT: &str = ". This build of contact-table has no `generate` feature, so it \
     cannot compute the table: write it with `cargo xtask gen-tables` into one of these \
     directories, or name its directory in ANISO_DEM_TABLES";

fn list(paths: &[std::path::PathBuf]) -> String {
    if paths.is_empty() {
        return "no directory (none given, ANISO_DEM_TABLES unset, no committed tables/)".into();
    }
    let shown: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
    shown.join(", ")
}

/// What can go wrong with a table.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("not a contact-modulus table (bad magic bytes {found:?})")]
    NotATable { found: Vec<u8> },
    #[error("table format version {found}, but this build reads version {expected}: regenerate it with `cargo xtask gen-tables`")]
    Version { found: u32, expected: u32 },
    #[error("table file is truncated: the header announces {expected} bytes of data, the file holds {found}")]
    Truncated { expected: u64, found: u64 },
    #[error(
        "table file is corrupted: checksum {found:016x} does not match the stored {expected:016x}"
    )]
    Checksum { expected: u64, found: u64 },
    #[error("table file cannot be decoded: {0}")]
    Decode(String),
    #[error("table is inconsistent: {0}")]
    Inconsistent(String),
    #[error(
        "table was made for material {table_material:?} with other elastic constants than \
         {material:?} (largest difference {max_diff_pa:e} Pa in C{entry})"
    )]
    MaterialMismatch {
        table_material: String,
        material: String,
        max_diff_pa: f64,
        entry: String,
    },
    #[error("table holds the {found} law, but the {expected} law was asked for")]
    LawMismatch {
        expected: &'static str,
        found: &'static str,
    },
    #[error(
        "orientation quaternion (w, x, y, z) = {q:?} has length {length}, not 1: a quaternion \
         that is not of unit length (to 1e-9) is not a rotation; normalise it first"
    )]
    NotUnitQuaternion { q: [f64; 4], length: f64 },
    #[error("no table file {file}: searched {}{NOT_FOUND_HINT}", list(searched))]
    NotFound {
        /// The conventional file name ([`crate::format::file_name`]).
        file: String,
        /// Every path looked at, in order ([`crate::TableStore::candidates`]).
        searched: Vec<std::path::PathBuf>,
    },
    #[error("{path}: {source}")]
    InFile {
        path: String,
        source: Box<TableError>,
    },
    #[error(transparent)]
    Elastic(#[from] aniso_elastic::ElasticError),
    #[cfg(feature = "generate")]
    #[error(transparent)]
    Contact(#[from] contact_exact::ContactError),
}

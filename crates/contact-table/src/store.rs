//! Finding a material's table on disk: [`TableStore`], the one place that knows where tables
//! live.
//!
//! A table file is named by convention (`<material>-<law>.bin`, [`format::file_name`]) and looked
//! for in these directories, in this order:
//!
//! 1. the directories given to [`TableStore::dir`], in the order given;
//! 2. the directories named by the environment variable [`TABLES_ENV`] (`ANISO_DEM_TABLES`, a
//!    path list as the platform writes one: `:`-separated on Unix, `;` on Windows);
//! 3. the workspace's committed `tables/`, located from this crate's sources at compile time
//!    ([`TableStore::committed_dir`]), if it exists (it does in a checkout of the workspace, not
//!    when the crate comes from a registry).
//!
//! The first file found is the table: it is read, checked against the material and law
//! ([`ModulusTable::check`]), and any failure — a damaged file, another format version, a table
//! of other elastic constants — is an error naming the file. It is never silently replaced by a
//! generated table, since a wrong table gives wrong forces rather than a crash. Only a missing
//! file is generated, and only with the `generate` feature ([`TableStore::load`]).

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use aniso_elastic::Material;

use crate::error::TableError;
use crate::format;
use crate::table::{Law, ModulusTable};

/// The environment variable naming directories of tables, searched after those given to
/// [`TableStore::dir`] and before the committed ones.
pub const TABLES_ENV: &str = "ANISO_DEM_TABLES";

/// The workspace's committed tables, as a path from this crate's manifest directory.
const COMMITTED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tables");

/// Where the table a [`TableStore`] returned came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    /// Read from this file (and checked against the material and law).
    File(PathBuf),
    /// No file was found, so the table was generated on its law's default grid
    /// ([`Law::default_grid`]). `path` is where the store saves it: the first directory searched
    /// (`None` when there is none); `saved` says whether it did ([`TableStore::save_generated`]).
    Generated { path: Option<PathBuf>, saved: bool },
}

/// Finds, checks and (with the `generate` feature) generates the tables of materials. See the
/// [module documentation](self) for the search order.
///
/// ```no_run
/// use contact_table::{Law, TableStore};
///
/// let iron = aniso_elastic::Material::builtin("iron").unwrap();
/// // Search ./my-tables first, then $ANISO_DEM_TABLES, then the committed tables/.
/// let table = TableStore::new().dir("my-tables").load(&iron, Law::Truncated)?;
/// # Ok::<(), contact_table::TableError>(())
/// ```
#[derive(Clone, Debug)]
pub struct TableStore {
    explicit: Vec<PathBuf>,
    env: Vec<PathBuf>,
    committed: Option<PathBuf>,
    save_generated: bool,
}

impl Default for TableStore {
    fn default() -> Self {
        Self::new()
    }
}

impl TableStore {
    /// The store of this process: no explicit directory, the directories of [`TABLES_ENV`] as
    /// the environment has them now, and the committed tables if they exist.
    pub fn new() -> Self {
        Self::with_env(std::env::var_os(TABLES_ENV))
    }

    /// [`TableStore::new`] with `env_value` standing for the value of [`TABLES_ENV`] (`None`:
    /// unset), so that a program or a test can choose it without changing the process
    /// environment. Empty entries of the list are ignored.
    pub fn with_env(env_value: Option<OsString>) -> Self {
        let env = env_value
            .map(|v| {
                std::env::split_paths(&v)
                    .filter(|p| !p.as_os_str().is_empty())
                    .collect()
            })
            .unwrap_or_default();
        Self {
            explicit: Vec::new(),
            env,
            committed: Self::committed_dir(),
            save_generated: false,
        }
    }

    /// Searches `dir` before the environment's and the committed directories (and after the
    /// directories given before it).
    pub fn dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.explicit.push(dir.into());
        self
    }

    /// Does not search the committed tables: only the explicit and the environment's directories.
    pub fn without_committed(mut self) -> Self {
        self.committed = None;
        self
    }

    /// Whether a generated table is written to the first directory searched (default: no; a
    /// program that wants its tables kept says so). Writing goes through a temporary file, so an
    /// interrupted write leaves no damaged table behind.
    pub fn save_generated(mut self, on: bool) -> Self {
        self.save_generated = on;
        self
    }

    /// The workspace's committed `tables/`, if it exists.
    pub fn committed_dir() -> Option<PathBuf> {
        let dir = Path::new(COMMITTED);
        dir.is_dir().then(|| dir.to_path_buf())
    }

    /// The directories searched, in order.
    pub fn search_path(&self) -> Vec<PathBuf> {
        self.explicit
            .iter()
            .chain(&self.env)
            .chain(&self.committed)
            .cloned()
            .collect()
    }

    /// The files a table of `material` for `law` is looked for as, in order.
    pub fn candidates(&self, material: &str, law: Law) -> Vec<PathBuf> {
        let name = format::file_name(material, law);
        self.search_path()
            .into_iter()
            .map(|d| d.join(&name))
            .collect()
    }

    /// The first file found of [`TableStore::candidates`], read and checked against `material`
    /// and `law`, with its path; never generates. No file is [`TableError::NotFound`], naming
    /// every path searched; a file that does not load or does not match is
    /// [`TableError::InFile`].
    pub fn load_existing(
        &self,
        material: &Material,
        law: Law,
    ) -> Result<(ModulusTable, PathBuf), TableError> {
        let candidates = self.candidates(&material.name, law);
        let Some(path) = candidates.iter().find(|p| p.exists()) else {
            return Err(TableError::NotFound {
                file: format::file_name(&material.name, law),
                searched: candidates,
            });
        };
        let in_file = |e: TableError| match e {
            TableError::Io { .. } => e,
            e => TableError::InFile {
                path: path.display().to_string(),
                source: Box::new(e),
            },
        };
        let table = format::read(path).map_err(in_file)?;
        table.check(material, law).map_err(in_file)?;
        Ok((table, path.clone()))
    }

    /// The table of `material` for `law` ([`TableStore::load_existing`]) and where it came from.
    /// With the `generate` feature a missing file is generated on [`Law::default_grid`] (and
    /// saved if [`TableStore::save_generated`]); nothing is printed. Without the feature a missing
    /// file is [`TableError::NotFound`].
    pub fn load_with_origin(
        &self,
        material: &Material,
        law: Law,
    ) -> Result<(ModulusTable, Origin), TableError> {
        match self.load_existing(material, law) {
            Ok((table, path)) => Ok((table, Origin::File(path))),
            #[cfg(feature = "generate")]
            Err(TableError::NotFound { .. }) => self.generate(material, law),
            Err(e) => Err(e),
        }
    }

    /// [`TableStore::load_with_origin`] without the origin, except that generating a table
    /// prints to stderr that it did, which file was missing, and where the table was or would be
    /// saved.
    pub fn load(&self, material: &Material, law: Law) -> Result<ModulusTable, TableError> {
        let (table, origin) = self.load_with_origin(material, law)?;
        if let Origin::Generated { path, saved } = &origin {
            let file = format::file_name(&material.name, law);
            let searched = match self.search_path() {
                dirs if dirs.is_empty() => "no directory to search".to_string(),
                dirs => {
                    let dirs: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
                    format!("not in {}", dirs.join(", "))
                }
            };
            let kept = match (path, saved) {
                (Some(p), true) => format!("saved as {}", p.display()),
                (Some(p), false) => format!(
                    "kept in memory only; TableStore::save_generated(true) would save it as {}",
                    p.display()
                ),
                (None, _) => format!("kept in memory only; set {TABLES_ENV} to keep tables"),
            };
            eprintln!(
                "contact-table: generated the {} table of {} ({file} {searched}); {kept}",
                law.name(),
                material.name
            );
        }
        Ok(table)
    }

    #[cfg(feature = "generate")]
    fn generate(
        &self,
        material: &Material,
        law: Law,
    ) -> Result<(ModulusTable, Origin), TableError> {
        let table = ModulusTable::generate(
            material,
            law,
            law.default_grid(),
            aniso_elastic::Quadrature::DEFAULT,
            &|_, _| {},
        )?;
        let path = self.candidates(&material.name, law).into_iter().next();
        let saved = match (&path, self.save_generated) {
            (Some(p), true) => {
                write_atomically(&table, p)?;
                true
            }
            _ => false,
        };
        Ok((table, Origin::Generated { path, saved }))
    }
}

/// Writes `table` to `path` through a temporary file beside it, renamed into place.
#[cfg(feature = "generate")]
fn write_atomically(table: &ModulusTable, path: &Path) -> Result<(), TableError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|source| TableError::Io {
            path: dir.display().to_string(),
            source,
        })?;
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".{}.tmp", std::process::id()));
    let tmp = PathBuf::from(tmp);
    format::write(table, &tmp)?;
    std::fs::rename(&tmp, path).map_err(|source| TableError::Io {
        path: path.display().to_string(),
        source,
    })
}

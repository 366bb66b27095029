//! TableStore: the search order (explicit directories, then ANISO_DEM_TABLES, then the committed
//! tables), the environment variable, damaged and mismatched files as errors, and the error
//! that names every path searched. Runs with and without the `generate` feature; the
//! environment is injected ([`TableStore::with_env`]) or set in a child process only.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use aniso_elastic::Material;
use contact_table::{format, Law, Origin, TableError, TableStore, TABLES_ENV};

/// A fresh directory under the system's temporary directory, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("contact-table-store-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn committed() -> PathBuf {
    TableStore::committed_dir().expect("the workspace's committed tables/")
}

/// Copies the committed table `file` into `dir`.
fn copy_committed(file: &str, dir: &Path) -> PathBuf {
    let to = dir.join(file);
    std::fs::copy(committed().join(file), &to).unwrap();
    to
}

fn quartz() -> Material {
    Material::builtin("quartz").unwrap()
}

#[test]
fn explicit_directories_then_the_environment_then_the_committed_tables() {
    let (a, b, c) = (
        TempDir::new("order-a"),
        TempDir::new("order-b"),
        TempDir::new("order-c"),
    );
    let env = std::env::join_paths([&b.0, &c.0]).unwrap();
    let store = TableStore::with_env(Some(env)).dir(&a.0);
    assert_eq!(
        store.search_path(),
        vec![a.0.clone(), b.0.clone(), c.0.clone(), committed()]
    );
    let file = format::file_name("quartz", Law::Truncated);
    let in_a = copy_committed(&file, &a.0);
    let in_c = copy_committed(&file, &c.0);
    let found = |s: &TableStore| s.load_with_origin(&quartz(), Law::Truncated).unwrap().1;
    assert_eq!(found(&store), Origin::File(in_a.clone()));
    std::fs::remove_file(&in_a).unwrap();
    assert_eq!(found(&store), Origin::File(in_c.clone()));
    std::fs::remove_file(&in_c).unwrap();
    assert_eq!(found(&store), Origin::File(committed().join(&file)));
    // The table read is the committed one, checked.
    let (t, _) = store.load_existing(&quartz(), Law::Truncated).unwrap();
    assert_eq!(
        t,
        format::read(&committed().join(&file)).unwrap(),
        "the same table"
    );
    // Explicit directories in the order given.
    let store = TableStore::with_env(None).dir(&b.0).dir(&a.0);
    assert_eq!(store.search_path()[..2], [b.0.clone(), a.0.clone()]);
}

#[test]
fn the_environment_value_is_a_path_list_and_empty_entries_are_ignored() {
    let dirs = [PathBuf::from("/x/one"), PathBuf::from("/x/two")];
    let value = std::env::join_paths(&dirs).unwrap();
    let store = TableStore::with_env(Some(value)).without_committed();
    assert_eq!(store.search_path(), dirs);
    assert!(TableStore::with_env(Some(OsString::new()))
        .without_committed()
        .search_path()
        .is_empty());
    assert!(TableStore::with_env(None)
        .without_committed()
        .search_path()
        .is_empty());
}

/// `TableStore::new` reads ANISO_DEM_TABLES: checked in a child process (this test binary
/// running this test alone), so no test changes its own process's environment.
#[test]
fn new_reads_the_environment_variable() {
    const CHILD: &str = "CONTACT_TABLE_STORE_TEST_CHILD";
    if let Some(want) = std::env::var_os(CHILD) {
        assert_eq!(TableStore::new().search_path()[0], PathBuf::from(want));
        return;
    }
    let dir = TempDir::new("env-child");
    let child = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "new_reads_the_environment_variable",
            "--test-threads=1",
        ])
        .env(TABLES_ENV, &dir.0)
        .env(CHILD, &dir.0)
        .output()
        .unwrap();
    assert!(
        child.status.success(),
        "the child process failed:\n{}{}",
        String::from_utf8_lossy(&child.stdout),
        String::from_utf8_lossy(&child.stderr)
    );
}

#[test]
fn a_damaged_or_mismatched_file_is_an_error_naming_it_and_is_kept() {
    let dir = TempDir::new("damaged");
    let store = TableStore::with_env(None).dir(&dir.0).save_generated(true);
    let path = copy_committed(&format::file_name("quartz", Law::Truncated), &dir.0);
    let mut bytes = std::fs::read(&path).unwrap();
    bytes[200] ^= 0x10;
    std::fs::write(&path, &bytes).unwrap();
    let e = store.load(&quartz(), Law::Truncated).unwrap_err();
    assert!(
        matches!(&e, TableError::InFile { source, .. } if matches!(**source, TableError::Checksum { .. })),
        "{e}"
    );
    assert!(e.to_string().contains(&path.display().to_string()), "{e}");
    // Not regenerated: the committed table further down the path is not used either, and the
    // damaged file is left as it was.
    assert_eq!(std::fs::read(&path).unwrap(), bytes);
    // Another material's table under this material's name.
    std::fs::copy(committed().join("iron-truncated.bin"), &path).unwrap();
    let e = store.load(&quartz(), Law::Truncated).unwrap_err();
    assert!(
        matches!(&e, TableError::InFile { source, .. } if matches!(**source, TableError::MaterialMismatch { .. })),
        "{e}"
    );
    // A file that is not there but unreadable as a file (a directory) is an error, not skipped.
    std::fs::remove_file(&path).unwrap();
    std::fs::create_dir(&path).unwrap();
    assert!(store.load(&quartz(), Law::Truncated).is_err());
}

/// A material without a table: `load_existing` names every path it searched, in order.
#[test]
fn a_missing_table_names_every_path_searched() {
    let (a, b) = (TempDir::new("missing-a"), TempDir::new("missing-b"));
    let mut m = quartz();
    m.name = "nonesuch".into();
    let store = TableStore::with_env(Some(b.0.clone().into_os_string())).dir(&a.0);
    let e = store.load_existing(&m, Law::AdHoc).unwrap_err();
    let TableError::NotFound { file, searched } = &e else {
        panic!("{e}")
    };
    assert_eq!(file, "nonesuch-adhoc.bin");
    assert_eq!(searched, &store.candidates("nonesuch", Law::AdHoc));
    assert_eq!(searched.len(), 3);
    let text = e.to_string();
    for p in searched {
        assert!(text.contains(&p.display().to_string()), "{text}");
    }
    let none = TableStore::with_env(None).without_committed();
    let e = none.load_existing(&m, Law::AdHoc).unwrap_err();
    assert!(e.to_string().contains("no directory"), "{e}");
}

/// Without `generate`, `load` of a missing table is the same error, and says why it cannot
/// compute the table.
#[cfg(not(feature = "generate"))]
#[test]
fn without_generate_a_missing_table_is_an_error() {
    let a = TempDir::new("nogen");
    let mut m = quartz();
    m.name = "nonesuch".into();
    let store = TableStore::with_env(None).dir(&a.0);
    let e = store.load(&m, Law::Truncated).unwrap_err();
    assert!(matches!(e, TableError::NotFound { .. }), "{e}");
    let text = e.to_string();
    assert!(text.contains("`generate` feature"), "{text}");
    assert!(text.contains(&a.0.join("nonesuch-truncated.bin").display().to_string()));
    assert!(text.contains(
        &committed()
            .join("nonesuch-truncated.bin")
            .display()
            .to_string()
    ));
}

/// With `generate`, a missing table is generated on the law's default grid; saved, it is found
/// as a file the next time.
#[cfg(feature = "generate")]
#[test]
fn with_generate_a_missing_table_is_generated_and_saved_on_request() {
    let a = TempDir::new("gen");
    let mut m = quartz();
    m.name = "nonesuch".into();
    let path = a.0.join("nonesuch-truncated.bin");
    let store = TableStore::with_env(None).dir(&a.0).without_committed();
    let (t, origin) = store.load_with_origin(&m, Law::Truncated).unwrap();
    assert_eq!(
        origin,
        Origin::Generated {
            path: Some(path.clone()),
            saved: false
        }
    );
    assert_eq!(t.grid(), Law::Truncated.default_grid());
    assert!(!path.exists());
    let (t2, origin) = store
        .clone()
        .save_generated(true)
        .load_with_origin(&m, Law::Truncated)
        .unwrap();
    assert_eq!(
        origin,
        Origin::Generated {
            path: Some(path.clone()),
            saved: true
        }
    );
    assert_eq!(t2, t);
    let (t3, origin) = store.load_with_origin(&m, Law::Truncated).unwrap();
    assert_eq!((t3, origin), (t, Origin::File(path)));
}

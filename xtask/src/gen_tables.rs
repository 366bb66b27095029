//! `cargo xtask gen-tables [--out DIR] [--cells N | --resolution N] [--law truncated|adhoc|both]
//! [--no-builtins] [--overwrite-committed] [MATERIAL.toml …]`: writes `<material>-<law>.bin` for the built-in materials (and any material
//! files given) into `tables/` by default, at each law's default grid (`Law::default_grid`: cube
//! map, cubic, 48 cells per face side for the truncated law and 64 for the ad hoc law).
//!
//! Outputs are named safely before anything is generated: a material name that is empty, holds a
//! path separator or `..` is refused (naming the file and the name), as are two inputs of one run
//! that would write the same file (naming both), and an existing committed built-in table (a file
//! of `TableStore::committed_dir()` named after a built-in material) is not overwritten without
//! `--overwrite-committed` — the way the committed tables are regenerated:
//! `cargo xtask gen-tables --overwrite-committed`. Each table is written to a temporary file in the
//! output directory and renamed into place, so an interrupted run leaves no damaged table.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use aniso_elastic::{Material, Quadrature};
use anyhow::{bail, Context, Result};
use contact_table::{format, Grid, Interp, Law, ModulusTable};

#[derive(clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(long, default_value = "tables")]
    out: PathBuf,
    /// Cells per cube-map face side, for both laws (default: the law's default grid, 48 cells for
    /// the truncated law and 64 for the ad hoc law).
    #[arg(long, visible_alias = "resolution")]
    cells: Option<usize>,
    /// truncated, adhoc or both.
    #[arg(long, default_value = "both")]
    law: String,
    /// Material TOML files to tabulate in addition to the built-in materials (then only these
    /// if --no-builtins).
    materials: Vec<PathBuf>,
    /// Skip the built-in materials.
    #[arg(long)]
    no_builtins: bool,
    /// Allow overwriting the workspace's committed built-in tables (tables/ at the repository
    /// root, files named after a built-in material). Without it a run that would replace one is
    /// refused before generating anything; regenerating the committed tables is
    /// `cargo xtask gen-tables --overwrite-committed`.
    #[arg(long)]
    overwrite_committed: bool,
}

/// One table to write: the material, its law and the output file.
struct Job {
    material: Material,
    law: Law,
    path: PathBuf,
}

/// Refuses a material name that is not a plain file-name stem: empty, with a path separator, or
/// with `..` (it would write outside the output directory), naming the input and the name.
fn check_name(source: &str, name: &str) -> Result<()> {
    let why = if name.trim().is_empty() {
        Some("it is empty")
    } else if name.contains(['/', '\\']) {
        Some("it holds a path separator")
    } else if name.contains("..") {
        Some("it holds `..`")
    } else if name.contains('\0') || name == "." {
        Some("it is not a file name")
    } else {
        None
    };
    match why {
        Some(why) => bail!(
            "{source}: material name {name:?} cannot name a table file: {why} (the table is \
             written as <name>-<law>.bin in --out)"
        ),
        None => Ok(()),
    }
}

/// The output files of `materials` (each with its source) in `out` for `laws`, checked: safe
/// names, no two inputs writing the same file, and no committed built-in table of `committed`
/// overwritten unless `overwrite_committed`.
fn plan(
    materials: Vec<(String, Material)>,
    laws: &[Law],
    out: &Path,
    committed: Option<&Path>,
    overwrite_committed: bool,
) -> Result<Vec<Job>> {
    let same_dir = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    let into_committed = committed.is_some_and(|c| same_dir(out, c));
    let builtin_files: Vec<String> = Material::builtin_names()
        .into_iter()
        .flat_map(|n| laws_all().map(move |l| format::file_name(n, l).to_lowercase()))
        .collect();
    let mut seen: HashMap<String, String> = HashMap::new();
    let mut jobs = vec![];
    for (source, m) in materials {
        check_name(&source, &m.name)?;
        for &law in laws {
            let file = format::file_name(&m.name, law);
            // Lower case: built-in names are case-insensitive, and so are some file systems.
            let key = file.to_lowercase();
            if let Some(first) = seen.get(&key) {
                bail!(
                    "{first} and {source} would both write {}: give one of them another name",
                    out.join(&file).display()
                );
            }
            let path = out.join(&file);
            if into_committed
                && !overwrite_committed
                && builtin_files.contains(&key)
                && path.exists()
            {
                bail!(
                    "{source} would overwrite the committed table {}: pass --overwrite-committed \
                     to regenerate the committed tables, or write elsewhere with --out",
                    path.display()
                );
            }
            seen.insert(key, source.clone());
            jobs.push(Job {
                material: m.clone(),
                law,
                path,
            });
        }
    }
    Ok(jobs)
}

fn laws_all() -> impl Iterator<Item = Law> {
    [Law::Truncated, Law::AdHoc].into_iter()
}

/// Writes `bytes` to `path` through a temporary file in the same directory, renamed into place.
fn write_atomically(bytes: &[u8], path: &Path) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .with_context(|| format!("{} has no file name", path.display()))?;
    let tmp = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        anyhow::Error::new(e).context(format!("renaming {} to {}", tmp.display(), path.display()))
    })
}

pub fn run(args: Args) -> Result<std::process::ExitCode> {
    // The law's default grid unless --cells is given.
    let grid_of = |law: Law| match args.cells {
        None => law.default_grid(),
        Some(cells) => Grid::CubeMap {
            cells,
            interp: Interp::Cubic,
        },
    };
    grid_of(Law::Truncated)
        .validate()
        .map_err(anyhow::Error::msg)?;
    let laws = match args.law.as_str() {
        "truncated" => vec![Law::Truncated],
        "adhoc" => vec![Law::AdHoc],
        "both" => vec![Law::Truncated, Law::AdHoc],
        other => bail!("unknown law {other:?} (expected truncated, adhoc or both)"),
    };
    let mut materials = vec![];
    if !args.no_builtins {
        for name in Material::builtin_names() {
            let m = Material::builtin(name).expect("built-in");
            materials.push((format!("built-in material {name}"), m));
        }
    }
    for p in &args.materials {
        materials.push((p.display().to_string(), Material::from_file(p)?));
    }
    let committed = contact_table::TableStore::committed_dir();
    let jobs = plan(
        materials,
        &laws,
        &args.out,
        committed.as_deref(),
        args.overwrite_committed,
    )?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    for job in &jobs {
        let (m, law, path) = (&job.material, job.law, &job.path);
        let start = Instant::now();
        let grid = grid_of(law);
        let bar = indicatif::ProgressBar::new(grid.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg:24} [{bar:40}] {pos}/{len} nodes, eta {eta}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar.set_message(format!("{} {}", m.name, law.name()));
        let table = ModulusTable::generate(m, law, grid, Quadrature::DEFAULT, &|d, _| {
            bar.set_position(d as u64)
        })?;
        bar.finish_and_clear();
        write_atomically(&format::to_bytes(&table), path)?;
        eprintln!(
            "{}: {} nodes, {} KiB, {:.2} s",
            path.display(),
            table.data().values.len(),
            table.memory_bytes() / 1024,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(std::process::ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("xtask-gen-tables-{}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn named(name: &str) -> Material {
        let mut m = Material::builtin("iron").unwrap();
        m.name = name.into();
        m
    }

    fn builtin(name: &str) -> (String, Material) {
        (
            format!("built-in material {name}"),
            Material::builtin(name).unwrap(),
        )
    }

    #[test]
    fn unsafe_material_names_are_refused_naming_the_file() {
        for name in ["", " ", "../../evil", "a/b", "a\\b", "..", ".", "x..y"] {
            let msg = check_name("my.toml", name).unwrap_err().to_string();
            assert!(
                msg.contains("my.toml") && msg.contains(&format!("{name:?}")),
                "{msg}"
            );
            let out = temp_dir("unsafe");
            let e = plan(
                vec![("my.toml".into(), named(name))],
                &[Law::Truncated],
                &out,
                None,
                false,
            );
            assert!(e.is_err(), "{name:?}");
        }
        for name in ["glass", "zirconia-2", "a.b"] {
            check_name("my.toml", name).unwrap();
        }
    }

    #[test]
    fn two_inputs_writing_one_file_are_refused_naming_both() {
        let out = temp_dir("dup");
        for clash in ["zirconia", "Zirconia"] {
            let msg = plan(
                vec![builtin("zirconia"), ("user.toml".into(), named(clash))],
                &[Law::Truncated, Law::AdHoc],
                &out,
                None,
                false,
            )
            .err()
            .expect("refused")
            .to_string();
            assert!(
                msg.contains("built-in material zirconia") && msg.contains("user.toml"),
                "{msg}"
            );
        }
        // Distinct names are fine, one file per material and law.
        let jobs = plan(
            vec![builtin("zirconia"), ("user.toml".into(), named("glass"))],
            &[Law::Truncated, Law::AdHoc],
            &out,
            None,
            false,
        )
        .unwrap();
        assert_eq!(jobs.len(), 4);
    }

    #[test]
    fn committed_builtin_tables_need_the_flag() {
        let committed = temp_dir("committed");
        std::fs::write(committed.join("zirconia-truncated.bin"), b"committed").unwrap();
        std::fs::write(committed.join("glass-truncated.bin"), b"user").unwrap();
        for input in [builtin("zirconia"), ("user.toml".into(), named("zirconia"))] {
            let source = input.0.clone();
            let msg = plan(
                vec![input.clone()],
                &[Law::Truncated],
                &committed,
                Some(&committed),
                false,
            )
            .err()
            .expect("refused")
            .to_string();
            assert!(
                msg.contains(&source)
                    && msg.contains("zirconia-truncated.bin")
                    && msg.contains("--overwrite-committed"),
                "{msg}"
            );
            // The same directory by another spelling is still the committed one.
            let other = committed.join(".");
            assert!(plan(
                vec![input.clone()],
                &[Law::Truncated],
                &other,
                Some(&committed),
                false
            )
            .is_err());
            // Asked explicitly, or elsewhere, it is written.
            plan(
                vec![input.clone()],
                &[Law::Truncated],
                &committed,
                Some(&committed),
                true,
            )
            .unwrap();
            let elsewhere = temp_dir("elsewhere");
            plan(
                vec![input],
                &[Law::Truncated],
                &elsewhere,
                Some(&committed),
                false,
            )
            .unwrap();
        }
        // A built-in table not yet committed, and a non-built-in name, are not protected.
        plan(
            vec![builtin("zirconia")],
            &[Law::AdHoc],
            &committed,
            Some(&committed),
            false,
        )
        .unwrap();
        plan(
            vec![("user.toml".into(), named("glass"))],
            &[Law::Truncated],
            &committed,
            Some(&committed),
            false,
        )
        .unwrap();
        assert_eq!(
            std::fs::read(committed.join("zirconia-truncated.bin")).unwrap(),
            b"committed"
        );
    }

    #[test]
    fn writes_go_through_a_renamed_temporary_file() {
        let dir = temp_dir("atomic");
        let path = dir.join("t.bin");
        std::fs::write(&path, b"old").unwrap();
        write_atomically(b"new", &path).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(left.len(), 1, "no temporary file left behind");
    }
}

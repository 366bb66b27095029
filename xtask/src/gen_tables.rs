//! `cargo xtask gen-tables [--out DIR] [--cells N | --resolution N] [--law truncated|adhoc|both]
//! [MATERIAL.toml …]`: writes `<material>-<law>.bin` for the built-in materials (and any material
//! files given) into `tables/` by default, at each law's default grid (`Law::default_grid`: cube
//! map, cubic, 48 cells per face side for the truncated law and 64 for the ad hoc law).

use std::path::PathBuf;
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
            materials.push(Material::builtin(name).expect("built-in"));
        }
    }
    for p in &args.materials {
        materials.push(Material::from_file(p)?);
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    for m in &materials {
        for &law in &laws {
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
            let path = args.out.join(format::file_name(&m.name, law));
            format::write(&table, &path)?;
            eprintln!(
                "{}: {} nodes, {} KiB, {:.2} s",
                path.display(),
                table.data().values.len(),
                table.memory_bytes() / 1024,
                start.elapsed().as_secs_f64()
            );
        }
    }
    Ok(std::process::ExitCode::SUCCESS)
}

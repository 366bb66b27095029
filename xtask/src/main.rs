//! Build and study tasks of aniso-dem, run as `cargo xtask <task>` (alias in .cargo/config.toml).
//!
//! - `contact`: the contact calculator (one query from flags, or JSON Lines on stdin with
//!   `--batch`);
//! - `gen-tables`: the binary modulus tables of `tables/`;
//! - `impact`, `bench-dem`: DEM verification and benchmark runs;
//! - `compare-lammps`: the benchmark side by side with LAMMPS, interleaved;
//! - `lammps-plugin`: the LAMMPS plugin of pair style `aniso/hertz` (venv, library, `.so`);
//! - `lammps-speed`: `aniso/hertz` against LAMMPS's granular Hertz per step, alternated;
//! - `validate`: the accuracy study and speed against accuracy.

use clap::{Parser, Subcommand};

mod compare;
mod contact;
mod dem;
mod gen_tables;
mod lammps_plugin;
mod lammps_speed;
mod scenes;
mod stats;
mod validate;

#[derive(Parser)]
#[command(name = "cargo xtask", about = "aniso-dem tasks")]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Contact moduli (and later forces) for one query or a JSON Lines batch.
    Contact(contact::Args),
    /// Generate the binary contact-modulus tables (tables/ by default).
    GenTables(gen_tables::Args),
    /// Head-on impact of two spheres, or of a sphere on a wall (JSON).
    Impact(dem::ImpactArgs),
    /// The DEM benchmark scene from a LAMMPS data file (JSON).
    BenchDem(dem::BenchArgs),
    /// The benchmark side by side with LAMMPS (`lmp`, `mpirun`), repetitions interleaved.
    CompareLammps(compare::Args),
    /// Build the LAMMPS plugin of pair style aniso/hertz (prints its paths as JSON).
    LammpsPlugin(lammps_plugin::Args),
    /// Cost per step of pair style aniso/hertz against LAMMPS's granular Hertz (alternated runs).
    LammpsSpeed(lammps_speed::Args),
    /// The accuracy study and speed against accuracy (docs/validation/).
    Validate(validate::Args),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.task {
        Task::Contact(args) => contact::run(args),
        Task::GenTables(args) => gen_tables::run(args),
        Task::Impact(args) => dem::impact(args),
        Task::BenchDem(args) => dem::bench(args),
        Task::CompareLammps(args) => compare::run(args),
        Task::LammpsPlugin(args) => lammps_plugin::run(args),
        Task::LammpsSpeed(args) => lammps_speed::run(args),
        Task::Validate(args) => validate::run(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

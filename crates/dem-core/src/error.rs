//! Errors of the engine: each names the particle, step or numbers involved.

#[derive(Debug, thiserror::Error)]
pub enum DemError {
    #[error("invalid scene: {0}")]
    Config(String),
    #[error(
        "time step {dt:e} s exceeds the stability estimate {limit:e} s (stiffest contact and \
         its normal damping γ_n); use a step below it, or allow_unstable_dt to run anyway"
    )]
    UnstableTimeStep { dt: f64, limit: f64 },
    #[error("run stopped at step {step}: particle {particle}: {what}")]
    Diverged {
        step: u64,
        particle: usize,
        what: String,
    },
    #[error("{source}; the last good state (step {step}) was written to {path}")]
    Recovered {
        source: Box<DemError>,
        path: String,
        step: u64,
    },
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    #[error("LAMMPS data file line {line}: {message}")]
    DataFile { line: usize, message: String },
}

//! Errors of the engine: each names the particle, step or numbers involved.

#[derive(Debug, thiserror::Error)]
pub enum DemError {
    #[error("invalid scene: {0}")]
    Config(String),
    #[error(
        "time step {dt:e} s exceeds the stability estimate {limit:e} s (stiffest contact and \
         its normal damping γ_n); use a step below it, or set Params::allow_unstable_dt to run \
         anyway"
    )]
    UnstableTimeStep { dt: f64, limit: f64 },
    /// The initial state has a contact deeper than `Params::max_overlap_fraction` of the smaller
    /// radius: particles `a` and `b` (or `a` and wall `wall`), the worst of `count` such
    /// contacts. (Particles are indices into the world's arrays; front ends map them to their
    /// own ids.)
    #[error(
        "{} overlap by {:.1}% of the {} (more than max_overlap_fraction = {}%){}: the \
         initial state is not a packing the contact law can start from; separate the \
         particles or shrink them",
        match (.b, .wall) { (Some(b), _) => format!("particles {a} and {b}"), (None, w) => format!("particle {a} and wall {}", w.unwrap_or(0)) },
        100.0 * .fraction,
        if .b.is_some() { "smaller radius" } else { "radius" },
        100.0 * .limit,
        if *.count > 1 { format!(", the worst of {count} such contacts") } else { String::new() }
    )]
    InitialOverlap {
        a: usize,
        b: Option<usize>,
        wall: Option<usize>,
        fraction: f64,
        limit: f64,
        count: usize,
    },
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

//! The `dem` scene runner end to end, in one test binary: runs of the example scenes, restarts,
//! signals, failures and the files they write ([`runs`]), bad input refused before any step
//! ([`bad_input`]), and the pyramid of §6.2 as a scene ([`pyramid`]).

mod bad_input;
mod pyramid;
mod runs;

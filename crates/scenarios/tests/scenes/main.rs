//! The `dem` scene runner end to end, in one test binary: runs of the example scenes, restarts,
//! signals, failures and the files they write ([`runs`]), moving walls and periodic axes against
//! kinematics ([`motion`]), bad input refused before any step ([`bad_input`]), and the pyramid of
//! §6.2 as a scene ([`pyramid`]).

mod bad_input;
mod motion;
mod pyramid;
mod runs;

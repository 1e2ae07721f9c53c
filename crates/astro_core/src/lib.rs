//! ASTRO flight-control core, after W. M. Power, *Closed-Loop Depth and Attitude Control of an
//! Underwater Telerobotic Vehicle*, MIT 1990 ("the thesis"); conventions in SPEC.md §2.
//!
//! - [`controller`]: the flight software's arithmetic (thesis §3, Appendix A listings).
//! - [`plant`]: the 6-DOF simulated vehicle, pool, sensors and divers (SPEC §5).
//!
//! The pure-Rust library has no Python dependency; the `python` feature adds the pyo3
//! binding layer in `python/`, which maturin builds as `astro_core._native`.

pub mod controller;
pub mod plant;

#[cfg(feature = "python")]
mod python;

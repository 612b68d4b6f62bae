//! braidworm: a simulator of peristaltic worm robots whose body is one
//! continuous braided mesh, after Boxerbaum, Chiel & Quinn, "A New Theory and
//! Methods for Creating Peristaltic Motion in a Robotic Platform".
//!
//! - [`analytic`]: the paper's four-bar strain and kinematics, eqs. (1)–(12).
//! - [`cam`]: actuator waveforms (law-of-cosines cam, sine, table) and phases.
//! - [`scenario`]: TOML scenarios; [`builder`] turns one into a [`model::Model`].
//! - [`layout`]: the GPU-ready types and constants shared by the model, the
//!   CPU reference and the kernels (their WGSL is generated from them).
//! - [`model`], [`state`], [`control`]: immutable model, mutable state,
//!   per-step actuator targets (as MuJoCo's mjModel/mjData, Warp's Model/State/Control).
//! - [`stages`]: the solver's stage table, which the CPU substep, the GPU
//!   frame kernel, the parity tests and the docs all follow.
//! - [`cpu`]: the CPU reference solver, one file per stage.
//! - [`gpu`]: the same solver as WGSL compute kernels (wgpu), every robot of a
//!   batch in one dispatch per frame.
//! - [`metrics`]: per-frame samples and per-variant figures.
//! - [`sim`]: runs a batch for a duration and collects samples.
//! - [`sweep`]: sweep files, variants in batches, `results.csv`/`results.json`,
//!   resume, shards and merge.
//! - [`plot`]: line charts (PNG, SVG) for the figures.
//! - [`progress`]: progress of long simulations, for the CLI's bars.
//! - [`render`]: headless wgpu rendering of the mesh: PNG frames and video.
//! - [`output`]: atomic file writing, stale temporaries, folder locks.
//! - [`reproduce`]: the paper's figures and claims, each a batch simulation
//!   decided by an explicit criterion (`braidworm reproduce`).
//!
//! All quantities are SI (m, s, kg, N, rad).

// The solver stages are written as index loops on purpose: they mirror the
// WGSL kernels line by line (vello's cpu/ convention).
#![allow(clippy::needless_range_loop)]
// Every public item says what it is, with units for physical quantities.
#![warn(missing_docs)]

pub mod analytic;
pub mod builder;
pub mod cam;
pub mod control;
pub mod controller;
pub mod cpu;
pub mod error;
pub mod gpu;
pub mod layout;
pub mod metrics;
pub mod model;
pub mod output;
pub mod plot;
pub mod progress;
pub mod render;
pub mod reproduce;
pub mod route;
pub mod scenario;
pub mod sensors;
pub mod sim;
pub mod stages;
pub mod state;
pub mod substep;
pub mod sweep;
pub mod toml_keys;

pub use error::{Error, Result};

/// The version of braidworm (`Cargo.toml`).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The git commit braidworm was built from (`-dirty` when tracked files
/// differed from it), or `unknown` when it was not built in a git checkout
/// (`build.rs`; the build's `BRAIDWORM_GIT_REVISION` overrides it).
pub const GIT_REVISION: &str = env!("BRAIDWORM_GIT_REVISION");

/// `VERSION (git GIT_REVISION)`, as `braidworm --version` prints it.
pub const LONG_VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (git ",
    env!("BRAIDWORM_GIT_REVISION"),
    ")"
);

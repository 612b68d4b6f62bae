//! Helpers shared by the integration tests: every `tests/*.rs` that needs
//! them says `mod support;`.
//!
//! - [`cli`]: the `braidworm` binary with a clean environment, its exit
//!   code, stdout and stderr, and the "refused with exit code 2 and one
//!   line" check;
//! - [`files`]: fresh output folders, reading back what a run wrote (text,
//!   JSON, CSV, PNG sizes), listing folders;
//! - [`gpu`]: one device (and compiled kernels) per test binary, or a skip
//!   unless `BRAIDWORM_REQUIRE_GPU=1`;
//! - [`parity`]: a CPU and a GPU simulation of one batch compared (centre
//!   of mass per frame; commands, sensors and sensor logs bit for bit);
//! - [`scenarios`]: embedded scenarios with `--set`-style overrides and
//!   their models;
//! - [`state`]: deterministic noise, perturbed states, vector norms;
//! - [`wgsl`]: parsing and validating WGSL with naga, struct layouts and
//!   constants of a module.
//!
//! Each test binary compiles this module on its own and uses only part of
//! it, hence `allow(dead_code)`.
#![allow(dead_code)]

pub mod cli;
pub mod files;
pub mod gpu;
pub mod parity;
pub mod scenarios;
pub mod state;
pub mod wgsl;

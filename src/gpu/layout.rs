//! The types and constants the kernels share with the host: defined once
//! in [`crate::layout`] (which generates their WGSL declarations) and
//! re-exported here for the GPU path.

pub use crate::layout::*;

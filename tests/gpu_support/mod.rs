//! Shared helpers of the GPU tests (tests/gpu_*.rs): one device per test
//! binary, the skip-or-fail rule, scenario models and perturbed states.
#![allow(dead_code)]

use braidworm::builder::build_batch;
use braidworm::gpu::{GpuContext, GpuKernels};
use braidworm::model::Model;
use braidworm::scenario::{Scenario, CONTINUOUS_TOML, PROTOTYPE_TOML};
use braidworm::state::State;
use std::sync::{Arc, OnceLock};

/// An open device and the kernels compiled on it.
pub type GpuPair = (Arc<GpuContext>, Arc<GpuKernels>);

/// The device and compiled kernels of this test binary, or `None` (after
/// printing "skipped: no GPU adapter") when there is no adapter, unless
/// `BRAIDWORM_REQUIRE_GPU=1`, which turns a missing adapter into a failure.
pub fn gpu() -> Option<GpuPair> {
    static GPU: OnceLock<Result<GpuPair, String>> = OnceLock::new();
    let found = GPU.get_or_init(|| {
        // (every test of a binary waits here, so nothing reads the
        // environment while this sets NODEVICE_SELECT)
        braidworm::gpu::context::quiet_headless_vulkan();
        let ctx = GpuContext::new().map_err(|e| e.to_string())?;
        let kernels = GpuKernels::new(&ctx).map_err(|e| e.to_string())?;
        eprintln!("GPU tests on {}", ctx.describe());
        Ok((Arc::new(ctx), Arc::new(kernels)))
    });
    match found {
        Ok((ctx, kernels)) => Some((ctx.clone(), kernels.clone())),
        Err(reason) => {
            if std::env::var("BRAIDWORM_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("BRAIDWORM_REQUIRE_GPU=1 but no usable GPU adapter: {reason}");
            }
            println!("skipped: no GPU adapter ({reason})");
            None
        }
    }
}

/// A scenario from embedded TOML with `--set`-style overrides.
pub fn scenario(text: &str, overrides: &[(&str, &str)]) -> Scenario {
    let overrides: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    match Scenario::from_toml_with_overrides(text, "test scenario", &overrides) {
        Ok(s) => s,
        Err(e) => panic!("test scenario: {e}"),
    }
}

/// The prototype with overrides.
pub fn prototype(overrides: &[(&str, &str)]) -> Scenario {
    scenario(PROTOTYPE_TOML, overrides)
}

/// The continuous mesh with overrides.
pub fn continuous(overrides: &[(&str, &str)]) -> Scenario {
    scenario(CONTINUOUS_TOML, overrides)
}

/// A one-robot model of a scenario.
pub fn model_of(s: &Scenario) -> Model {
    match s.robot_spec() {
        Ok(spec) => build_batch(&[spec]),
        Err(e) => panic!("robot spec: {e}"),
    }
}

/// A small deterministic hash in [-1, 1).
pub fn noise(i: usize, salt: u64) -> f32 {
    let mut x = (i as u64)
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(salt.wrapping_mul(0xD1B5_4A32_D192_ED03));
    x ^= x >> 31;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 29;
    ((x >> 40) as f32 / (1u64 << 23) as f32) - 1.0
}

/// A non-rest state: positions jittered by up to `amplitude` m (every node
/// of the bottom row dips below the contact radius now and then), velocities
/// of ~`speed` m/s, displacements of a substep's motion at about that speed
/// and small rounding residuals.
pub fn perturbed_state(model: &Model, amplitude: f32, speed: f32, h: f32) -> State {
    let mut state = State::at_rest(model);
    for i in 0..model.node_count() {
        for k in 0..3 {
            let j = 3 * i + k;
            let v = speed * noise(j, 2);
            state.position[i][k] += amplitude * noise(j, 1);
            state.displacement[i][k] = v * h * (1.0 + 0.5 * noise(j, 3));
            state.position_residual[i][k] = 1e-9 * noise(j, 4);
            state.velocity[i][k] = v;
        }
    }
    state
}

/// `|a - b|` of two 3-vectors.
pub fn dist(a: [f32; 3], b: [f32; 3]) -> f32 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// `|a|`.
pub fn norm(a: [f32; 3]) -> f32 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

//! Deterministic noise, perturbed states and small vector helpers.

use braidworm::model::Model;
use braidworm::state::State;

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
/// (`h`, s) and small rounding residuals.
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

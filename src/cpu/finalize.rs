//! Finalize: velocities from the substep's displacement,
//! `v = dx / h`, times the damping factor `max(0, 1 - damping h)`
//! (`damping` in 1/s; 0 in the shipped scenarios). Then the position
//! advances by `dx` with compensated (Kahan) summation: `y = dx + r`,
//! `p' = p + y`, `r' = y - (p' - p)`, so what rounding drops from `p` is
//! carried in the residual `r` and never lost.

use super::RobotView;
use crate::model::RobotInfo;

/// Updates every node's velocity and position of one robot.
pub fn finalize(robot: &RobotInfo, view: &mut RobotView, h: f32) {
    let scale = (1.0 - robot.params.damping * h).max(0.0) / h;
    let n = view.position.len();
    // every component on its own, in flat arrays of equal length: the
    // loop runs in vectors (each lane the same arithmetic)
    let d = view.displacement[..n].as_flattened();
    let p = view.position[..n].as_flattened_mut();
    let r = view.position_residual[..n].as_flattened_mut();
    let v = view.velocity[..n].as_flattened_mut();
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2
        unsafe { advance_avx2(d, p, r, v, scale) };
        return;
    }
    advance(d, p, r, v, scale);
}

/// `v = d scale`, and `p += d` with the residual carried (Kahan), component
/// by component.
#[inline(always)]
fn advance(d: &[f32], p: &mut [f32], r: &mut [f32], v: &mut [f32], scale: f32) {
    for (((&d, p), r), v) in d
        .iter()
        .zip(p.iter_mut())
        .zip(r.iter_mut())
        .zip(v.iter_mut())
    {
        *v = d * scale;
        let y = d + *r;
        let next = *p + y;
        *r = y - (next - *p);
        *p = next;
    }
}

/// [`advance`] compiled for AVX2: the same loop in 8-wide vectors (the
/// same operations per lane; Rust never fuses a multiply and an add).
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn advance_avx2(d: &[f32], p: &mut [f32], r: &mut [f32], v: &mut [f32], scale: f32) {
    advance(d, p, r, v, scale);
}

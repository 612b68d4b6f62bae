//! Predict: `v += h g; dx = h v` for every free node (the
//! positions stay at the substep's start; the stages correct `dx`).

use super::RobotView;
use crate::model::RobotInfo;

/// Explicit prediction of one substep of length `h` (s).
pub fn predict(robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) {
    let g = robot.params.gravity;
    let dv = [h * g[0], h * g[1], h * g[2]];
    let n = view.position.len();
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2
        done = unsafe {
            avx2::predict(
                &mut view.velocity[..n],
                &mut view.displacement[..n],
                &inv_mass[..n],
                dv,
                h,
            )
        };
    }
    // iterators over equal lengths: no bounds checks in the loop
    for ((v, d), &w) in view.velocity[done..n]
        .iter_mut()
        .zip(view.displacement[done..n].iter_mut())
        .zip(&inv_mass[done..n])
    {
        // branch-free: a fixed node (w = 0) gets v = dx = 0
        let free = w != 0.0;
        for k in 0..3 {
            let next = v[k] + dv[k];
            v[k] = if free { next } else { 0.0 };
            d[k] = if free { h * next } else { 0.0 };
        }
    }
}

/// [`predict`] 8 nodes at a time: the nodes' 24 velocity components as
/// three 8-wide vectors, each node's "free" mask spread over its three
/// components; `select(free, x, 0)` is `x & mask` (+0 where fixed, as the
/// scalar loop writes), so the bits are the scalar loop's.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::*;

    /// Predicts the first `8 * (n / 8)` nodes; returns how many it did.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2")]
    pub unsafe fn predict(
        velocity: &mut [[f32; 3]],
        displacement: &mut [[f32; 3]],
        inv_mass: &[f32],
        dv: [f32; 3],
        h: f32,
    ) -> usize {
        let n = velocity.len();
        assert!(displacement.len() == n && inv_mass.len() == n);
        let whole = n / 8 * 8;
        let v = velocity.as_mut_ptr() as *mut f32;
        let d = displacement.as_mut_ptr() as *mut f32;
        let w = inv_mass.as_ptr();
        // the components x y z x y z x y | z x y z x y z x | y z x y z x y z
        let step = [
            _mm256_setr_ps(dv[0], dv[1], dv[2], dv[0], dv[1], dv[2], dv[0], dv[1]),
            _mm256_setr_ps(dv[2], dv[0], dv[1], dv[2], dv[0], dv[1], dv[2], dv[0]),
            _mm256_setr_ps(dv[1], dv[2], dv[0], dv[1], dv[2], dv[0], dv[1], dv[2]),
        ];
        // the node of each component
        let spread = [
            _mm256_setr_epi32(0, 0, 0, 1, 1, 1, 2, 2),
            _mm256_setr_epi32(2, 3, 3, 3, 4, 4, 4, 5),
            _mm256_setr_epi32(5, 5, 6, 6, 6, 7, 7, 7),
        ];
        let hv = _mm256_set1_ps(h);
        let zero = _mm256_setzero_ps();
        let mut i = 0;
        while i < whole {
            // w != 0 (true for NaN, as the scalar `w != 0.0`)
            let free = _mm256_cmp_ps::<_CMP_NEQ_UQ>(_mm256_loadu_ps(w.add(i)), zero);
            for q in 0..3 {
                let mask = _mm256_permutevar8x32_ps(free, spread[q]);
                let at = 3 * i + 8 * q;
                let next = _mm256_add_ps(_mm256_loadu_ps(v.add(at)), step[q]);
                _mm256_storeu_ps(v.add(at), _mm256_and_ps(next, mask));
                _mm256_storeu_ps(d.add(at), _mm256_and_ps(_mm256_mul_ps(hv, next), mask));
            }
            i += 8;
        }
        whole
    }
}

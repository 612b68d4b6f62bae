//! The AVX2 helpers of the CPU stages' vector paths (docs/performance.md):
//! 8 nodes of a robot's `[x, y, z]` array moved into and out of three
//! 8-wide vectors (x, y, z; lane `l` one node), each node as an 8-byte and
//! a 4-byte load or store, so nothing outside the array is touched.
//!
//! The helpers are `#[inline(always)]` without a target feature of their
//! own: they are only called from `#[target_feature(enable = "avx2")]`
//! kernels, into which they inline and whose feature their intrinsics then
//! have (a helper that is not inlined, or a closure, would lose it and pass
//! every vector through memory). Node positions are float offsets `3 i`.

/// The helpers (x86-64 only).
#[cfg(target_arch = "x86_64")]
pub mod avx2 {
    use std::arch::x86_64::*;

    /// Nodes moved at once.
    pub const L: usize = 8;

    /// The node at float offset `i` (`3 node`) as `[x, y, z, 0]` (an 8-byte and a 4-byte load,
    /// inside the array).
    ///
    /// # Safety
    /// `base.add(i + 2)` must lie in the array.
    #[inline(always)]
    pub unsafe fn load_node(base: *const f32, i: usize) -> __m128 {
        let xy = _mm_castpd_ps(_mm_load_sd(base.add(i) as *const f64));
        _mm_movelh_ps(xy, _mm_load_ss(base.add(i + 2)))
    }

    /// The vectors of the nodes at offsets `i[0..8]` as three 8-wide vectors x, y, z (lane
    /// `l` node `i[l]`).
    ///
    /// # Safety
    /// Every offset `i[l] + 2` must lie in the array.
    #[inline(always)]
    pub unsafe fn gather(base: *const f32, i: &[usize; L]) -> [__m256; 3] {
        let mut v = [_mm_setzero_ps(); L];
        for l in 0..L {
            v[l] = load_node(base, i[l]);
        }
        let r0 = _mm256_set_m128(v[4], v[0]);
        let r1 = _mm256_set_m128(v[5], v[1]);
        let r2 = _mm256_set_m128(v[6], v[2]);
        let r3 = _mm256_set_m128(v[7], v[3]);
        let t0 = _mm256_unpacklo_ps(r0, r1); // x0 x1 y0 y1 | x4 x5 y4 y5
        let t1 = _mm256_unpackhi_ps(r0, r1); // z0 z1 .  .  | z4 z5 .  .
        let t2 = _mm256_unpacklo_ps(r2, r3); // x2 x3 y2 y3 | x6 x7 y6 y7
        let t3 = _mm256_unpackhi_ps(r2, r3); // z2 z3 .  .  | z6 z7 .  .
        [
            _mm256_shuffle_ps::<0x44>(t0, t2),
            _mm256_shuffle_ps::<0xEE>(t0, t2),
            _mm256_shuffle_ps::<0x44>(t1, t3),
        ]
    }

    /// Writes lane `l` of `[x, y, z]` to the node at offset `i[l]` (an 8-byte and a
    /// 4-byte store each).
    ///
    /// # Safety
    /// Every offset `i[l] + 2` must lie in the array; no two lanes may
    /// name one node.
    #[inline(always)]
    pub unsafe fn scatter(base: *mut f32, i: &[usize; L], [x, y, z]: [__m256; 3]) {
        let lo = _mm256_unpacklo_ps(x, y); // x0 y0 x1 y1 | x4 y4 x5 y5
        let hi = _mm256_unpackhi_ps(x, y); // x2 y2 x3 y3 | x6 y6 x7 y7
        let xy = [
            _mm256_castps256_ps128(lo),
            _mm256_castps256_ps128(hi),
            _mm256_extractf128_ps::<1>(lo),
            _mm256_extractf128_ps::<1>(hi),
        ];
        let z = [_mm256_castps256_ps128(z), _mm256_extractf128_ps::<1>(z)];
        let at = |l: usize| base.add(i[l]);
        for q in 0..4 {
            _mm_storel_pd(at(2 * q) as *mut f64, _mm_castps_pd(xy[q]));
            _mm_storeh_pd(at(2 * q + 1) as *mut f64, _mm_castps_pd(xy[q]));
        }
        for half in 0..2 {
            let zh = z[half];
            *(at(4 * half).add(2) as *mut i32) = _mm_extract_ps::<0>(zh);
            *(at(4 * half + 1).add(2) as *mut i32) = _mm_extract_ps::<1>(zh);
            *(at(4 * half + 2).add(2) as *mut i32) = _mm_extract_ps::<2>(zh);
            *(at(4 * half + 3).add(2) as *mut i32) = _mm_extract_ps::<3>(zh);
        }
    }

    /// `values[i[l]]` for the 8 lanes (scalar loads inserted lane by lane).
    ///
    /// # Safety
    /// Every `i[l]` must be below `values.len()`.
    #[inline(always)]
    pub unsafe fn lanes_of(values: &[f32], i: &[usize; L]) -> __m256 {
        _mm256_setr_ps(
            *values.get_unchecked(i[0]),
            *values.get_unchecked(i[1]),
            *values.get_unchecked(i[2]),
            *values.get_unchecked(i[3]),
            *values.get_unchecked(i[4]),
            *values.get_unchecked(i[5]),
            *values.get_unchecked(i[6]),
            *values.get_unchecked(i[7]),
        )
    }
}

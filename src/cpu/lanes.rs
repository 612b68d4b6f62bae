//! The vector helpers of the CPU stages' vector paths (docs/performance.md):
//! 8 (AVX2) or 16 (AVX-512) nodes moved into and out of three vectors
//! (x, y, z; lane `l` one node). A node of a plain `[x, y, z]` array is
//! read as an 8-byte and a 4-byte load, so nothing outside the array is
//! touched.
//!
//! The bend, stretch and springs kernels work on a padded copy of the substep's
//! displacements, `[x, y, z, 0]` per node ([`pad`], [`unpad`]), so a node
//! moves in and out of a vector as one 16-byte load or store
//! ([`avx2::gather4`], [`avx2::scatter4`]).
//!
//! The helpers are `#[inline(always)]` without a target feature of their
//! own: they are only called from `#[target_feature(enable = "avx2")]`
//! (or `avx512f`) kernels, into which they inline and whose feature their intrinsics then
//! have (a helper that is not inlined, or a closure, would lose it and pass
//! every vector through memory). Node positions are float offsets `3 i`.

/// The vectors a CPU stage's kernels run in (docs/performance.md): every
/// width computes the scalar code's bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Width {
    /// One constraint at a time.
    Scalar,
    /// 8 lanes (AVX2).
    Avx2,
    /// 16 lanes (AVX-512F), the remainder of a colour in 8.
    Avx512,
}

impl Width {
    /// The widest vectors this CPU has.
    pub fn widest() -> Width {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx512f") {
                return Width::Avx512;
            }
            if std::is_x86_feature_detected!("avx2") {
                return Width::Avx2;
            }
        }
        Width::Scalar
    }

    /// `self`, or the widest this CPU has where that is narrower.
    pub fn at_most_widest(self) -> Width {
        self.min(Width::widest())
    }
}

/// Fills `padded` with `nodes` as `[x, y, z, 0]` (the bits of x, y, z kept).
pub fn pad(nodes: &[[f32; 3]], padded: &mut Vec<[f32; 4]>) {
    padded.clear();
    padded.resize(nodes.len(), [0.0; 4]);
    #[cfg(target_arch = "x86_64")]
    if let Some((last, most)) = nodes.split_last() {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of x86-64; node `i + 1` exists for every
        // `i` of `most`, so the 16-byte load at node i stays in the array
        unsafe {
            let keep = _mm_castsi128_ps(_mm_setr_epi32(-1, -1, -1, 0));
            let src = nodes.as_ptr() as *const f32;
            let dst = padded.as_mut_ptr() as *mut f32;
            for i in 0..most.len() {
                let v = _mm_and_ps(_mm_loadu_ps(src.add(3 * i)), keep);
                _mm_storeu_ps(dst.add(4 * i), v);
            }
            padded[most.len()] = [last[0], last[1], last[2], 0.0];
        }
        return;
    }
    for (p, n) in padded.iter_mut().zip(nodes) {
        *p = [n[0], n[1], n[2], 0.0];
    }
}

/// Writes the x, y, z of `padded` back to `nodes` (of the same length).
pub fn unpad(padded: &[[f32; 4]], nodes: &mut [[f32; 3]]) {
    assert_eq!(padded.len(), nodes.len());
    #[cfg(target_arch = "x86_64")]
    if let Some((last, most)) = padded.split_last() {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of x86-64; in ascending order the 16-byte
        // store at node i writes node i + 1's x, which the next store
        // overwrites (the last node is written on its own)
        unsafe {
            let src = padded.as_ptr() as *const f32;
            let dst = nodes.as_mut_ptr() as *mut f32;
            for i in 0..most.len() {
                _mm_storeu_ps(dst.add(3 * i), _mm_loadu_ps(src.add(4 * i)));
            }
            let n = nodes.len();
            nodes[n - 1] = [last[0], last[1], last[2]];
        }
        return;
    }
    for (n, p) in nodes.iter_mut().zip(padded) {
        *n = [p[0], p[1], p[2]];
    }
}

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

    /// Nodes `[x, y, z, .]` in the 128-bit halves of `r` (`r[q]`: nodes `q`
    /// and `q + 4`) as three 8-wide vectors x, y, z, lane `l` node `l`.
    #[inline(always)]
    unsafe fn transpose([r0, r1, r2, r3]: [__m256; 4]) -> [__m256; 3] {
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
        transpose([r0, r1, r2, r3])
    }

    /// The nodes `i[0..8]` of a padded `[x, y, z, pad]` array (node `n` at
    /// float offset `4 n`) as three 8-wide vectors x, y, z: one 16-byte
    /// load per node.
    ///
    /// # Safety
    /// Every offset `i[l] + 3` must lie in the array.
    #[inline(always)]
    pub unsafe fn gather4(base: *const f32, i: &[usize; L]) -> [__m256; 3] {
        // (no closure: it would not inherit AVX2)
        let r0 = _mm256_loadu2_m128(base.add(i[4]), base.add(i[0]));
        let r1 = _mm256_loadu2_m128(base.add(i[5]), base.add(i[1]));
        let r2 = _mm256_loadu2_m128(base.add(i[6]), base.add(i[2]));
        let r3 = _mm256_loadu2_m128(base.add(i[7]), base.add(i[3]));
        transpose([r0, r1, r2, r3])
    }

    /// Writes lane `l` of `[x, y, z]` to the padded node at offset `i[l]`
    /// (one 16-byte store each, the pad written as 0).
    ///
    /// # Safety
    /// Every offset `i[l] + 3` must lie in the array; no two lanes may
    /// name one node.
    #[inline(always)]
    pub unsafe fn scatter4(base: *mut f32, i: &[usize; L], [x, y, z]: [__m256; 3]) {
        let w = _mm256_setzero_ps();
        let lo = _mm256_unpacklo_ps(x, y); // x0 y0 x1 y1 | x4 y4 x5 y5
        let hi = _mm256_unpackhi_ps(x, y); // x2 y2 x3 y3 | x6 y6 x7 y7
        let zlo = _mm256_unpacklo_ps(z, w); // z0 0 z1 0 | z4 0 z5 0
        let zhi = _mm256_unpackhi_ps(z, w); // z2 0 z3 0 | z6 0 z7 0
        let n04 = _mm256_shuffle_ps::<0x44>(lo, zlo);
        let n15 = _mm256_shuffle_ps::<0xEE>(lo, zlo);
        let n26 = _mm256_shuffle_ps::<0x44>(hi, zhi);
        let n37 = _mm256_shuffle_ps::<0xEE>(hi, zhi);
        let at = |l: usize| base.add(i[l]);
        _mm256_storeu2_m128(at(4), at(0), n04);
        _mm256_storeu2_m128(at(5), at(1), n15);
        _mm256_storeu2_m128(at(6), at(2), n26);
        _mm256_storeu2_m128(at(7), at(3), n37);
    }
}

/// The AVX-512 helpers (x86-64 only): 16 padded nodes moved into and out
/// of three 16-wide vectors x, y, z, as [`avx2::gather4`] and
/// [`avx2::scatter4`] move 8.
#[cfg(target_arch = "x86_64")]
pub mod avx512 {
    use std::arch::x86_64::*;

    /// Nodes moved at once.
    pub const L: usize = 16;

    /// Nodes `[x, y, z, .]` in the 128-bit quarters of `r` (`r[q]`: nodes
    /// `q`, `q + 4`, `q + 8`, `q + 12`) as three 16-wide vectors x, y, z,
    /// lane `l` node `l`.
    #[inline(always)]
    unsafe fn transpose(r: [__m512; 4]) -> [__m512; 3] {
        let t0 = _mm512_unpacklo_ps(r[0], r[1]); // x0 x1 y0 y1 | x4 x5 y4 y5 | ...
        let t1 = _mm512_unpackhi_ps(r[0], r[1]); // z0 z1 .  .  | z4 z5 .  .  | ...
        let t2 = _mm512_unpacklo_ps(r[2], r[3]); // x2 x3 y2 y3 | ...
        let t3 = _mm512_unpackhi_ps(r[2], r[3]); // z2 z3 .  .  | ...
        [
            _mm512_shuffle_ps::<0x44>(t0, t2),
            _mm512_shuffle_ps::<0xEE>(t0, t2),
            _mm512_shuffle_ps::<0x44>(t1, t3),
        ]
    }

    /// The padded nodes at float offsets `i[0..16]` (`4 node`) as three
    /// 16-wide vectors x, y, z (lane `l` node `i[l]`): one 16-byte load per
    /// node.
    ///
    /// # Safety
    /// Every offset `i[l] + 3` must lie in the array.
    #[inline(always)]
    pub unsafe fn gather4(base: *const f32, i: &[usize; L]) -> [__m512; 3] {
        // r[q] holds nodes q, q + 4, q + 8, q + 12, one per 128-bit lane
        // (no closure: it would not inherit AVX-512)
        let mut r = [_mm512_setzero_ps(); 4];
        for q in 0..4 {
            let mut v = _mm512_castps128_ps512(_mm_loadu_ps(base.add(i[q])));
            v = _mm512_insertf32x4::<1>(v, _mm_loadu_ps(base.add(i[q + 4])));
            v = _mm512_insertf32x4::<2>(v, _mm_loadu_ps(base.add(i[q + 8])));
            v = _mm512_insertf32x4::<3>(v, _mm_loadu_ps(base.add(i[q + 12])));
            r[q] = v;
        }
        transpose(r)
    }

    /// Writes lane `l` of `[x, y, z]` to the padded node at offset `i[l]`
    /// (one 16-byte store each, the pad written as 0).
    ///
    /// # Safety
    /// Every offset `i[l] + 3` must lie in the array; no two lanes may
    /// name one node.
    #[inline(always)]
    pub unsafe fn scatter4(base: *mut f32, i: &[usize; L], [x, y, z]: [__m512; 3]) {
        let w = _mm512_setzero_ps();
        let lo = _mm512_unpacklo_ps(x, y); // x0 y0 x1 y1 | x4 y4 x5 y5 | ...
        let hi = _mm512_unpackhi_ps(x, y); // x2 y2 x3 y3 | ...
        let zlo = _mm512_unpacklo_ps(z, w); // z0 0 z1 0 | ...
        let zhi = _mm512_unpackhi_ps(z, w); // z2 0 z3 0 | ...
                                            // n[q]: nodes q, q + 4, q + 8, q + 12, one per 128-bit lane
        let n = [
            _mm512_shuffle_ps::<0x44>(lo, zlo),
            _mm512_shuffle_ps::<0xEE>(lo, zlo),
            _mm512_shuffle_ps::<0x44>(hi, zhi),
            _mm512_shuffle_ps::<0xEE>(hi, zhi),
        ];
        for q in 0..4 {
            _mm_storeu_ps(base.add(i[q]), _mm512_castps512_ps128(n[q]));
            _mm_storeu_ps(base.add(i[q + 4]), _mm512_extractf32x4_ps::<1>(n[q]));
            _mm_storeu_ps(base.add(i[q + 8]), _mm512_extractf32x4_ps::<2>(n[q]));
            _mm_storeu_ps(base.add(i[q + 12]), _mm512_extractf32x4_ps::<3>(n[q]));
        }
    }

    /// The nodes `i` of a plain `[x, y, z]` array (offsets `3 node`) as
    /// three 16-wide vectors: an 8-byte and a 4-byte load per node.
    ///
    /// # Safety
    /// Every offset `i[l] + 2` must lie in the array.
    #[inline(always)]
    pub unsafe fn gather3(base: *const f32, i: &[usize; L]) -> [__m512; 3] {
        let mut r = [_mm512_setzero_ps(); 4];
        for q in 0..4 {
            let mut v = _mm512_castps128_ps512(super::avx2::load_node(base, i[q]));
            v = _mm512_insertf32x4::<1>(v, super::avx2::load_node(base, i[q + 4]));
            v = _mm512_insertf32x4::<2>(v, super::avx2::load_node(base, i[q + 8]));
            v = _mm512_insertf32x4::<3>(v, super::avx2::load_node(base, i[q + 12]));
            r[q] = v;
        }
        transpose(r)
    }

    /// `a ^ b` bitwise (AVX-512F has no float xor of its own).
    ///
    /// # Safety
    /// Only from a kernel with AVX-512F enabled.
    #[inline(always)]
    pub unsafe fn xor(a: __m512, b: __m512) -> __m512 {
        _mm512_castsi512_ps(_mm512_xor_si512(
            _mm512_castps_si512(a),
            _mm512_castps_si512(b),
        ))
    }
}

//! The AVX-512 and AVX2 + FMA vectors of the fast path and the kernels compiled for them.

use super::Simd;
use std::arch::x86_64::*;

/// 2^f for |f| <= 1/2: Taylor series of exp(f ln 2) to the sixth power (Horner).
#[inline(always)]
fn pow2_fraction<V: Simd>(f: V) -> V {
    let ln2 = std::f32::consts::LN_2;
    let c = [
        1.0,
        ln2,
        ln2.powi(2) / 2.0,
        ln2.powi(3) / 6.0,
        ln2.powi(4) / 24.0,
        ln2.powi(5) / 120.0,
        ln2.powi(6) / 720.0,
    ];
    let mut p = V::splat(c[6]);
    for k in (0..6).rev() {
        p = p.fma(f, V::splat(c[k]));
    }
    p
}

/// Sixteen f32 lanes (AVX-512F). Invariant: a `V16` is used only in this private module, by the
/// `#[target_feature(enable = "avx512f")]` kernels at its end, which the dispatchers of
/// `fast.rs` call only after the CPU reported AVX-512F (`SimdLevel::available`); so every
/// intrinsic below runs where its instructions exist.
#[derive(Clone, Copy)]
pub(super) struct V16(pub __m512);
/// Eight f32 lanes (AVX2 and FMA). The same invariant as [`V16`], with the kernels enabling
/// `avx2,fma` and the CPU reporting both.
#[derive(Clone, Copy)]
pub(super) struct V8(pub __m256);

/// Newton step for 1/sqrt(x): y (1.5 - 0.5 x y^2).
macro_rules! newton {
    ($x:expr, $y:expr) => {{
        let (x, y) = ($x, $y);
        let t = Simd::fma(x.mul(Simd::splat(-0.5)).mul(y), y, Simd::splat(1.5));
        y.mul(t)
    }};
}

impl Simd for V16 {
    const LANES: usize = 16;
    type Mask = __mmask16;
    #[inline(always)]
    unsafe fn load(p: *const f32) -> Self {
        // SAFETY: `p` points to 16 readable (writable) f32s, the caller's part of
        // `Simd::load`/`store`; AVX-512F is present (V16's invariant).
        unsafe { V16(_mm512_loadu_ps(p)) }
    }
    #[inline(always)]
    unsafe fn store(self, p: *mut f32) {
        // SAFETY: `p` points to 16 readable (writable) f32s, the caller's part of
        // `Simd::load`/`store`; AVX-512F is present (V16's invariant).
        unsafe { _mm512_storeu_ps(p, self.0) }
    }
    #[inline(always)]
    fn splat(v: f32) -> Self {
        // SAFETY: AVX-512F is present (V16's invariant).
        unsafe { V16(_mm512_set1_ps(v)) }
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        // SAFETY: AVX-512F is present (V16's invariant).
        unsafe { V16(_mm512_add_ps(self.0, o.0)) }
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        // SAFETY: AVX-512F is present (V16's invariant).
        unsafe { V16(_mm512_sub_ps(self.0, o.0)) }
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        // SAFETY: AVX-512F is present (V16's invariant).
        unsafe { V16(_mm512_mul_ps(self.0, o.0)) }
    }
    #[inline(always)]
    fn fma(self, a: Self, b: Self) -> Self {
        // SAFETY: AVX-512F is present (V16's invariant).
        unsafe { V16(_mm512_fmadd_ps(self.0, a.0, b.0)) }
    }
    #[inline(always)]
    fn fms(self, a: Self, b: Self) -> Self {
        // SAFETY: AVX-512F is present (V16's invariant).
        unsafe { V16(_mm512_fmsub_ps(self.0, a.0, b.0)) }
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        // SAFETY: AVX-512F is present (V16's invariant).
        unsafe { V16(_mm512_min_ps(self.0, o.0)) }
    }
    #[inline(always)]
    fn rsqrt_pos(self) -> Self {
        // SAFETY: AVX-512F is present (V16's invariant).
        unsafe {
            let m = _mm512_cmp_ps_mask::<_CMP_GT_OQ>(self.0, _mm512_setzero_ps());
            let y = V16(_mm512_maskz_rsqrt14_ps(m, self.0));
            newton!(self, y)
        }
    }
    #[inline(always)]
    fn rsqrt(self) -> Self {
        // SAFETY: AVX-512F is present (V16's invariant).
        unsafe { newton!(self, V16(_mm512_rsqrt14_ps(self.0))) }
    }
    #[inline(always)]
    fn gt(self, o: Self) -> __mmask16 {
        // SAFETY: AVX-512F is present (V16's invariant).
        unsafe { _mm512_cmp_ps_mask::<_CMP_GT_OQ>(self.0, o.0) }
    }
    #[inline(always)]
    fn lt(self, o: Self) -> __mmask16 {
        // SAFETY: AVX-512F is present (V16's invariant).
        unsafe { _mm512_cmp_ps_mask::<_CMP_LT_OQ>(self.0, o.0) }
    }
    #[inline(always)]
    fn both(a: __mmask16, b: __mmask16) -> __mmask16 {
        a & b
    }
    #[inline(always)]
    fn select(m: __mmask16, a: Self, b: Self) -> Self {
        // SAFETY: AVX-512F is present (V16's invariant).
        unsafe { V16(_mm512_mask_blend_ps(m, b.0, a.0)) }
    }
    #[inline(always)]
    fn div_where(self, o: Self, m: __mmask16) -> Self {
        // SAFETY: AVX-512F is present (V16's invariant).
        unsafe { V16(_mm512_maskz_div_ps(m, self.0, o.0)) }
    }
    #[inline(always)]
    fn exp_neg(self) -> Self {
        // exp(-x) = 2^t, t = -x log2(e) = n + f, |f| <= 1/2: 2^f by its Taylor series to f^6
        // (truncation below 1.2e-7 relative), then scaled by 2^n with vscalefps
        // SAFETY: AVX-512F is present (V16's invariant).
        unsafe {
            let x = _mm512_min_ps(
                _mm512_max_ps(self.0, _mm512_setzero_ps()),
                _mm512_set1_ps(87.0),
            );
            let t = _mm512_mul_ps(x, _mm512_set1_ps(-std::f32::consts::LOG2_E));
            let n = _mm512_roundscale_ps::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(t);
            let f = V16(_mm512_sub_ps(t, n));
            V16(_mm512_scalef_ps(pow2_fraction(f).0, n))
        }
    }
}

impl Simd for V8 {
    const LANES: usize = 8;
    type Mask = __m256;
    #[inline(always)]
    unsafe fn load(p: *const f32) -> Self {
        // SAFETY: `p` points to 8 readable (writable) f32s, the caller's part of
        // `Simd::load`/`store`; AVX2 and FMA is present (V8's invariant).
        unsafe { V8(_mm256_loadu_ps(p)) }
    }
    #[inline(always)]
    unsafe fn store(self, p: *mut f32) {
        // SAFETY: `p` points to 8 readable (writable) f32s, the caller's part of
        // `Simd::load`/`store`; AVX2 and FMA is present (V8's invariant).
        unsafe { _mm256_storeu_ps(p, self.0) }
    }
    #[inline(always)]
    fn splat(v: f32) -> Self {
        // SAFETY: AVX2 and FMA is present (V8's invariant).
        unsafe { V8(_mm256_set1_ps(v)) }
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        // SAFETY: AVX2 and FMA is present (V8's invariant).
        unsafe { V8(_mm256_add_ps(self.0, o.0)) }
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        // SAFETY: AVX2 and FMA is present (V8's invariant).
        unsafe { V8(_mm256_sub_ps(self.0, o.0)) }
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        // SAFETY: AVX2 and FMA is present (V8's invariant).
        unsafe { V8(_mm256_mul_ps(self.0, o.0)) }
    }
    #[inline(always)]
    fn fma(self, a: Self, b: Self) -> Self {
        // SAFETY: AVX2 and FMA is present (V8's invariant).
        unsafe { V8(_mm256_fmadd_ps(self.0, a.0, b.0)) }
    }
    #[inline(always)]
    fn fms(self, a: Self, b: Self) -> Self {
        // SAFETY: AVX2 and FMA is present (V8's invariant).
        unsafe { V8(_mm256_fmsub_ps(self.0, a.0, b.0)) }
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        // SAFETY: AVX2 and FMA is present (V8's invariant).
        unsafe { V8(_mm256_min_ps(self.0, o.0)) }
    }
    #[inline(always)]
    fn rsqrt_pos(self) -> Self {
        // SAFETY: AVX2 and FMA is present (V8's invariant).
        unsafe {
            let m = _mm256_cmp_ps::<_CMP_GT_OQ>(self.0, _mm256_setzero_ps());
            let y = V8(_mm256_and_ps(_mm256_rsqrt_ps(self.0), m));
            newton!(self, y)
        }
    }
    #[inline(always)]
    fn rsqrt(self) -> Self {
        // SAFETY: AVX2 and FMA is present (V8's invariant).
        unsafe { newton!(self, V8(_mm256_rsqrt_ps(self.0))) }
    }
    #[inline(always)]
    fn gt(self, o: Self) -> __m256 {
        // SAFETY: AVX2 and FMA is present (V8's invariant).
        unsafe { _mm256_cmp_ps::<_CMP_GT_OQ>(self.0, o.0) }
    }
    #[inline(always)]
    fn lt(self, o: Self) -> __m256 {
        // SAFETY: AVX2 and FMA is present (V8's invariant).
        unsafe { _mm256_cmp_ps::<_CMP_LT_OQ>(self.0, o.0) }
    }
    #[inline(always)]
    fn both(a: __m256, b: __m256) -> __m256 {
        // SAFETY: AVX2 and FMA is present (V8's invariant).
        unsafe { _mm256_and_ps(a, b) }
    }
    #[inline(always)]
    fn select(m: __m256, a: Self, b: Self) -> Self {
        // SAFETY: AVX2 and FMA is present (V8's invariant).
        unsafe { V8(_mm256_blendv_ps(b.0, a.0, m)) }
    }
    #[inline(always)]
    fn div_where(self, o: Self, m: __m256) -> Self {
        // (the all-zero lanes of the mask clear whatever the division left there, NaN included)
        // SAFETY: AVX2 and FMA is present (V8's invariant).
        unsafe { V8(_mm256_and_ps(_mm256_div_ps(self.0, o.0), m)) }
    }
    #[inline(always)]
    fn exp_neg(self) -> Self {
        // as for V16, with 2^n built in the exponent bits (n >= -126 after the clamp)
        // SAFETY: AVX2 and FMA is present (V8's invariant).
        unsafe {
            let x = _mm256_min_ps(
                _mm256_max_ps(self.0, _mm256_setzero_ps()),
                _mm256_set1_ps(87.0),
            );
            let t = _mm256_mul_ps(x, _mm256_set1_ps(-std::f32::consts::LOG2_E));
            let n = _mm256_round_ps::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(t);
            let f = V8(_mm256_sub_ps(t, n));
            let p = pow2_fraction(f).0;
            let bits = _mm256_add_epi32(
                _mm256_castps_si256(p),
                _mm256_slli_epi32::<23>(_mm256_cvtps_epi32(n)),
            );
            V8(_mm256_castsi256_ps(bits))
        }
    }
}

#[target_feature(enable = "avx512f")]
pub(super) unsafe fn particles_avx512(
    s: &super::ParticlesSoa,
    t: &super::TargetsSoa,
    start: usize,
    end: usize,
    out: &mut [[f32; 3]],
) {
    super::particle_block::<V16>(s, t, start, end, out)
}
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn particles_avx2(
    s: &super::ParticlesSoa,
    t: &super::TargetsSoa,
    start: usize,
    end: usize,
    out: &mut [[f32; 3]],
) {
    super::particle_block::<V8>(s, t, start, end, out)
}
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn segments_avx512(
    s: &super::SegmentsSoa,
    t: &super::TargetsSoa,
    model: super::CoreModel,
    start: usize,
    end: usize,
    out: &mut [[f32; 3]],
) {
    super::segment_block::<V16>(s, t, model, start, end, out)
}
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn segments_avx2(
    s: &super::SegmentsSoa,
    t: &super::TargetsSoa,
    model: super::CoreModel,
    start: usize,
    end: usize,
    out: &mut [[f32; 3]],
) {
    super::segment_block::<V8>(s, t, model, start, end, out)
}
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn multipole_avx512(
    c: &[[f32; super::CLUSTER_FLOATS]],
    t: &super::TargetsSoa,
    cored: bool,
    start: usize,
    end: usize,
    out: &mut [[f32; 3]],
) {
    if cored {
        super::multipole_block::<V16, true>(c, t, start, end, out)
    } else {
        super::multipole_block::<V16, false>(c, t, start, end, out)
    }
}
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn multipole_avx2(
    c: &[[f32; super::CLUSTER_FLOATS]],
    t: &super::TargetsSoa,
    cored: bool,
    start: usize,
    end: usize,
    out: &mut [[f32; 3]],
) {
    if cored {
        super::multipole_block::<V8, true>(c, t, start, end, out)
    } else {
        super::multipole_block::<V8, false>(c, t, start, end, out)
    }
}

//! The machine's measured f32 FMA peak: twelve independent accumulator chains of the widest
//! vectors, on every core.

use super::*;

/// The measured peak.
#[derive(Debug, Clone, Serialize)]
pub struct Peak {
    /// f32 GFLOP/s over all threads (an FMA counts 2).
    pub gflops: f64,
    /// Vector width used.
    pub simd: String,
    /// Threads.
    pub threads: usize,
}

/// Measures the f32 FMA peak with 12 independent accumulator chains of the widest vectors per
/// thread, one thread per core.
pub fn fma_peak() -> Peak {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let level = SimdLevel::detect();
    let iters: u64 = 20_000_000;
    let start = Instant::now();
    let total: f64 = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|_| s.spawn(move || fma_chains(level, iters)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap_or(0.0)).sum()
    });
    let secs = start.elapsed().as_secs_f64();
    let flops = threads as f64 * iters as f64 * 12.0 * level.lanes() as f64 * 2.0;
    std::hint::black_box(total);
    Peak {
        gflops: flops / secs / 1e9,
        simd: level.name().into(),
        threads,
    }
}

pub(super) fn fma_chains(level: SimdLevel, iters: u64) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        if level == SimdLevel::Avx512 && level.available() {
            // SAFETY: the CPU reported AVX-512F (the guard), which the kernel enables.
            return unsafe { peak_x86::avx512(iters) };
        }
        if level == SimdLevel::Avx2Fma && level.available() {
            // SAFETY: the CPU reported AVX2 and FMA (the guard), which the kernel enables.
            return unsafe { peak_x86::avx2(iters) };
        }
    }
    let mut acc = [1.0f32; 12];
    for _ in 0..iters {
        for a in &mut acc {
            *a = a.mul_add(0.999_999, 1e-7);
        }
    }
    acc.iter().map(|&a| f64::from(a)).sum()
}

#[cfg(target_arch = "x86_64")]
mod peak_x86 {
    use std::arch::x86_64::*;
    macro_rules! chains {
        ($set:ident, $fma:ident, $store:ident, $ty:ty, $lanes:expr, $iters:expr) => {{
            let m = $set(0.999_999);
            let c = $set(1e-7);
            let mut a: [$ty; 12] = [$set(1.0); 12];
            for _ in 0..$iters {
                for x in a.iter_mut() {
                    *x = $fma(*x, m, c);
                }
            }
            let mut out = [0f32; $lanes];
            let mut sum = 0.0f64;
            for x in a {
                $store(out.as_mut_ptr(), x);
                sum += out.iter().map(|&v| f64::from(v)).sum::<f64>();
            }
            sum
        }};
    }
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn avx512(iters: u64) -> f64 {
        // SAFETY: the function enables AVX-512F and its caller checked the CPU has it; the
        // stores write 16 f32s into `out`, which holds 16.
        unsafe {
            chains!(
                _mm512_set1_ps,
                _mm512_fmadd_ps,
                _mm512_storeu_ps,
                __m512,
                16,
                iters
            )
        }
    }
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn avx2(iters: u64) -> f64 {
        // SAFETY: the function enables AVX2 and FMA and its caller checked the CPU has them;
        // the stores write 8 f32s into `out`, which holds 8.
        unsafe {
            chains!(
                _mm256_set1_ps,
                _mm256_fmadd_ps,
                _mm256_storeu_ps,
                __m256,
                8,
                iters
            )
        }
    }
}

//! The benchmark's sources and targets: seeded points, segments and particles, and the timer.

use super::*;

/// Deterministic pseudo-random points in the unit cube (SplitMix64).
pub(super) fn cloud(n: usize, seed: u64) -> Vec<DVec3> {
    let mut rng = crate::rng::SplitMix64(seed);
    (0..n)
        .map(|_| DVec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()))
        .collect()
}

pub(super) fn segments(n: usize) -> Vec<VortexSegment> {
    let p = cloud(2 * n, 1);
    (0..n)
        .map(|i| VortexSegment {
            start: p[2 * i],
            end: p[2 * i] + 0.05 * p[2 * i + 1],
            circulation: 1.0,
            core_radius: 0.01,
        })
        .collect()
}

pub(super) fn particles(n: usize) -> Vec<VortexParticle> {
    let p = cloud(2 * n, 2);
    (0..n)
        .map(|i| VortexParticle {
            position: p[2 * i],
            strength: 0.01 * p[2 * i + 1],
            smoothing_radius: 0.02,
        })
        .collect()
}

/// Times `f` until `min_seconds` have passed (at least once); returns seconds per call.
pub(super) fn time_per_call(
    min_seconds: f64,
    mut f: impl FnMut() -> Result<(), EngineError>,
) -> Result<f64, EngineError> {
    let start = Instant::now();
    let mut reps = 0;
    while reps == 0 || start.elapsed().as_secs_f64() < min_seconds {
        f()?;
        reps += 1;
    }
    Ok(start.elapsed().as_secs_f64() / reps as f64)
}

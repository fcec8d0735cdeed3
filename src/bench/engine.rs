//! Engine throughput (N sources, N targets, every backend) and the engine call inside a time
//! step.

use super::*;

/// The throughput of each kernel on each engine for the settings' sizes, within the budget.
pub(super) fn throughput(
    settings: &Settings,
    engines: &mut [(String, Engine)],
    peak: &Peak,
    log: &mut dyn FnMut(&str),
) -> Vec<Throughput> {
    // the fast CPU path and a hardware GPU get three shares of the budget each, the reference
    // and the software adapter (correctness paths) one each, so the fast paths reach the
    // largest sizes
    let weight = |name: &str| {
        if name == "cpu-fast" || name == "gpu" {
            3.0
        } else {
            1.0
        }
    };
    let total_weight: f64 = 2.0 * engines.iter().map(|(n, _)| weight(n)).sum::<f64>();
    let mut throughput = Vec::new();
    for kernel in ["particles", "segments"] {
        for (name, engine) in engines.iter_mut() {
            let per_combo = settings.budget_s * weight(name) / total_weight;
            let desc = engine.describe();
            let started = Instant::now();
            let mut last: Option<(usize, f64)> = None;
            for &n in &settings.sizes {
                let predicted = last.map_or(0.0, |(m, s)| s * (n as f64 / m as f64).powi(2));
                let spent = started.elapsed().as_secs_f64();
                let mut row = Throughput {
                    kernel: kernel.into(),
                    backend: desc.clone(),
                    n,
                    seconds: None,
                    pairs_per_s: None,
                    gflops: None,
                    fraction_of_cpu_peak: None,
                    note: None,
                };
                if spent + predicted.max(settings.min_window_s) > per_combo {
                    row.note = Some(format!(
                        "skipped: predicted {predicted:.1} s exceeds this backend's share of the budget"
                    ));
                    log(&format!(
                        "{kernel:9} {desc:40} N = {n:7}: {}",
                        row.note.as_deref().unwrap_or("")
                    ));
                    throughput.push(row);
                    continue;
                }
                let t = cloud(n, 3);
                let result = if kernel == "particles" {
                    let mut s = ParticleSources::new(&particles(n));
                    time_per_call(settings.min_window_s, || {
                        engine.particle_velocities(&mut s, &t).map(|_| ())
                    })
                } else {
                    let mut s = SegmentSources::new(&segments(n));
                    time_per_call(settings.min_window_s, || {
                        engine
                            .segment_velocities(&mut s, &t, CoreModel::Rankine)
                            .map(|_| ())
                    })
                };
                match result {
                    Ok(secs) => {
                        let pairs = (n * n) as f64 / secs;
                        let flops = if kernel == "particles" {
                            PARTICLE_FLOPS_PER_PAIR
                        } else {
                            SEGMENT_FLOPS_PER_PAIR
                        };
                        row.seconds = Some(secs);
                        row.pairs_per_s = Some(pairs);
                        row.gflops = Some(pairs * flops / 1e9);
                        row.fraction_of_cpu_peak = Some(pairs * flops / 1e9 / peak.gflops);
                        last = Some((n, secs));
                        log(&format!(
                            "{kernel:9} {desc:40} N = {n:7}: {secs:.3e} s, {pairs:.3e} pairs/s, {:.1} GFLOP/s, {:.1} % of CPU peak",
                            pairs * flops / 1e9,
                            100.0 * pairs * flops / 1e9 / peak.gflops
                        ));
                    }
                    Err(e) => row.note = Some(format!("failed: {e}")),
                }
                throughput.push(row);
            }
        }
    }
    throughput
}

/// One engine call inside a time step of a butterfly-like wake, per engine and wake size.
pub(super) fn step_calls(
    settings: &Settings,
    engines: &mut [(String, Engine)],
    log: &mut dyn FnMut(&str),
) -> Vec<StepCall> {
    let mut step_calls = Vec::new();
    for (_, engine) in engines.iter_mut() {
        for &w in &settings.wake_sizes {
            // a butterfly-like wake: 82 segments per shed row (2 wings x (20 + 21)), targets are
            // 40 collocation points plus the wake's nodes (about half the segment count)
            let row = 82;
            let all = segments(w + row * 20);
            let mut s = SegmentSources::new(&all[..w]);
            let targets = cloud(w / 2 + 40, 4);
            let _ = engine.segment_velocities(&mut s, &targets, CoreModel::LambOseen);
            let mut k = 0;
            let secs = time_per_call(settings.min_window_s, || {
                let start = w + (k % 20) * row;
                k += 1;
                s.truncate(start);
                s.push(&all[start..start + row]);
                engine
                    .segment_velocities(&mut s, &targets, CoreModel::LambOseen)
                    .map(|_| ())
            });
            if let Ok(secs) = secs {
                log(&format!(
                    "step call {:40} wake {w:6} targets {:6}: {secs:.3e} s",
                    engine.describe(),
                    targets.len()
                ));
                step_calls.push(StepCall {
                    backend: engine.describe(),
                    sources: w + row,
                    targets: targets.len(),
                    seconds: secs,
                });
            }
        }
    }
    step_calls
}

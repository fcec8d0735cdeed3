//! Several runs' velocity calls sent one dispatch each against one batched dispatch.

use super::*;

/// The same velocity calls of several runs, sent one dispatch each and as one batched dispatch.
#[derive(Debug, Clone, Serialize)]
pub struct BatchedCalls {
    /// Backend description.
    pub backend: String,
    /// Problems (runs) in the batch.
    pub problems: usize,
    /// Segments per problem.
    pub sources: usize,
    /// Targets per problem.
    pub targets: usize,
    /// All problems, one dispatch each, s.
    pub separate_s: f64,
    /// All problems in one batched dispatch, s.
    pub batched_s: f64,
}

/// `problems` butterfly-sized velocity calls (a wake of `wake` segments seen from `wake / 2 +
/// 40` points, each problem its own wake) timed one dispatch each against one batched dispatch,
/// side by side (alternating, so drifts of a shared machine fall on both).
pub(super) fn batched_vs_separate(
    gpu: &crate::induced::gpu::GpuContext,
    problems: usize,
    wake: usize,
    min_window_s: f64,
) -> Result<BatchedCalls, crate::induced::EngineError> {
    use crate::induced::gpu::{BatchProblem, Kernel};
    use crate::induced::layout::{GpuParams, GpuSegment};
    let data: Vec<(Vec<[f32; 4]>, Vec<GpuSegment>)> = (0..problems)
        .map(|k| {
            let t = cloud(wake / 2 + 40, 10 + k as u64)
                .iter()
                .map(|p| [p.x as f32, p.y as f32, p.z as f32, 0.0])
                .collect();
            let segs = segments(wake + 7 * k)
                .iter()
                .skip(7 * k)
                .map(|s| GpuSegment {
                    start_core: [s.start.x as f32, s.start.y as f32, s.start.z as f32, 0.0],
                    end_circulation: [s.end.x as f32, s.end.y as f32, s.end.z as f32, 1.0],
                })
                .collect();
            (t, segs)
        })
        .collect();
    let batch: Vec<BatchProblem<'_>> = data
        .iter()
        .map(|(t, s)| BatchProblem {
            targets: t,
            sources: bytemuck::cast_slice(s),
            source_bytes: std::mem::size_of::<GpuSegment>(),
            core_model: CoreModel::Rankine.code(),
        })
        .collect();
    let separate = || -> Result<(), crate::induced::EngineError> {
        for (t, s) in &data {
            let mut arr = gpu.create_array(s.len(), std::mem::size_of::<GpuSegment>())?;
            gpu.write_array(&mut arr, 0, bytemuck::cast_slice(s))?;
            let params = GpuParams {
                n_sources: s.len() as u32,
                n_targets: t.len() as u32,
                core_model: CoreModel::Rankine.code(),
                pad: 0,
            };
            gpu.dispatch(Kernel::SegmentVelocity, params, t, Some(&arr), None)?;
        }
        Ok(())
    };
    let batched = || {
        gpu.dispatch_batch(Kernel::SegmentVelocity, &batch)
            .map(|_| ())
    };
    separate()?;
    batched()?;
    let (mut separate_s, mut batched_s) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        separate_s = separate_s.min(time_per_call(min_window_s / 3.0, separate)?);
        batched_s = batched_s.min(time_per_call(min_window_s / 3.0, batched)?);
    }
    Ok(BatchedCalls {
        backend: String::new(),
        problems,
        sources: wake,
        targets: wake / 2 + 40,
        separate_s,
        batched_s,
    })
}

/// Batched against separate dispatches on every GPU engine.
pub(super) fn batched_calls(
    settings: &Settings,
    engines: &mut [(String, Engine)],
    log: &mut dyn FnMut(&str),
) -> Vec<BatchedCalls> {
    let mut batched_calls = Vec::new();
    for (_, engine) in engines.iter_mut() {
        let Some(gpu) = engine.gpu() else { continue };
        for &w in &settings.wake_sizes {
            match batched_vs_separate(gpu, settings.batch_problems, w, settings.min_window_s) {
                Ok(row) => {
                    log(&format!(
                        "batched calls {:40} {} x (wake {} targets {}): {:.3e} s separately, {:.3e} s batched",
                        engine.describe(),
                        row.problems,
                        row.sources,
                        row.targets,
                        row.separate_s,
                        row.batched_s
                    ));
                    batched_calls.push(BatchedCalls {
                        backend: engine.describe(),
                        ..row
                    });
                }
                Err(e) => log(&format!("batched calls {}: failed: {e}", engine.describe())),
            }
        }
    }
    batched_calls
}

//! Headless benchmarks of the induced-velocity engine: the machine's measured f32 FMA peak, the
//! throughput of every backend for N sources = N targets, and the cost of one engine call inside
//! a time step. Prints a table and writes JSON; never asserts a time.

use crate::induced::Backend;
use crate::induced::fast::{PARTICLE_FLOPS_PER_PAIR, SEGMENT_FLOPS_PER_PAIR, SimdLevel};
use crate::induced::{
    CoreModel, Engine, EngineError, ParticleSources, SegmentSources, VortexParticle, VortexSegment,
};
use glam::DVec3;
use serde::Serialize;
use std::time::Instant;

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

/// One throughput measurement.
#[derive(Debug, Clone, Serialize)]
pub struct Throughput {
    /// `segments` or `particles`.
    pub kernel: String,
    /// Backend description.
    pub backend: String,
    /// N sources = N targets.
    pub n: usize,
    /// Seconds per evaluation (None when skipped).
    pub seconds: Option<f64>,
    /// Pairs per second.
    pub pairs_per_s: Option<f64>,
    /// GFLOP/s from the counted flops per pair.
    pub gflops: Option<f64>,
    /// Fraction of the measured CPU peak (GPU rows: of the CPU peak too; see BENCHMARKS.md).
    pub fraction_of_cpu_peak: Option<f64>,
    /// Why a size was skipped.
    pub note: Option<String>,
}

/// One engine call inside a time step.
#[derive(Debug, Clone, Serialize)]
pub struct StepCall {
    /// Backend description.
    pub backend: String,
    /// Wake segments resident before the call.
    pub sources: usize,
    /// Targets (collocation points and wake nodes).
    pub targets: usize,
    /// Seconds for: append one wake row, upload what changed, dispatch, read back.
    pub seconds: f64,
}

/// One vortex-method run of a shipped scene, its wall time split by stage.
#[derive(Debug, Clone, Serialize)]
pub struct VortexRun {
    /// Scene name.
    pub case: String,
    /// Backend description.
    pub backend: String,
    /// Steps.
    pub steps: usize,
    /// Whole run, s.
    pub wall_s: f64,
    /// Per stage, summed over the steps, s.
    pub stages: crate::aero::vortex::StageTimings,
    /// Whether a mirror pair's wakes were convected from one wing's velocities.
    pub mirror_shortcut: bool,
    /// The treecode's opening angle, when the free wake went through it.
    pub far_field_theta: Option<f64>,
    /// Why it did not run, if it did not.
    pub note: Option<String>,
}

/// Sweep throughput: a sweep of a shipped scene run with one worker and with every core.
#[derive(Debug, Clone, Serialize)]
pub struct SweepThroughput {
    /// Scene name.
    pub case: String,
    /// Runs in the sweep.
    pub runs: usize,
    /// Worker threads.
    pub workers: usize,
    /// Wall time of the whole sweep (rows written), s.
    pub wall_s: f64,
    /// Runs per second.
    pub runs_per_s: f64,
    /// Runs per second per worker.
    pub runs_per_s_per_core: f64,
    /// The backend the runs asked for (the base scene's, or the case's override).
    pub backend: String,
    /// Whether the runs' GPU calls were batched (`induced::batch`).
    pub gpu_batch: bool,
    /// Engine calls per dispatch, when batched and on a GPU.
    pub calls_per_dispatch: Option<f64>,
    /// Why it did not run, if it did not.
    pub note: Option<String>,
}

/// One sweep-throughput case.
#[derive(Debug, Clone)]
pub struct SweepCase {
    /// Base scene file.
    pub scene: &'static str,
    /// Runs.
    pub runs: usize,
    /// Run on this backend rather than the scene's, for one wingbeat (the GPU cases: every
    /// core, batched and not, side by side), or `None` (the scene as shipped, one worker and
    /// every core).
    pub gpu: Option<Backend>,
}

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

/// The whole report.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// CPU model.
    pub cpu: String,
    /// Logical cores.
    pub cores: usize,
    /// The peak.
    pub peak: Peak,
    /// Flops counted per segment pair.
    pub segment_flops_per_pair: f64,
    /// Flops counted per particle pair.
    pub particle_flops_per_pair: f64,
    /// Throughputs.
    pub throughput: Vec<Throughput>,
    /// Time-step calls.
    pub step_calls: Vec<StepCall>,
    /// Vortex-method runs of shipped scenes.
    pub vortex_runs: Vec<VortexRun>,
    /// Batched against separate dispatches of several runs' calls, per GPU adapter.
    pub batched_calls: Vec<BatchedCalls>,
    /// Sweep throughput.
    pub sweeps: Vec<SweepThroughput>,
    /// Adapters that could not be opened.
    pub unavailable: Vec<String>,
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

fn fma_chains(level: SimdLevel, iters: u64) -> f64 {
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

/// Deterministic pseudo-random points in the unit cube (SplitMix64).
fn cloud(n: usize, seed: u64) -> Vec<DVec3> {
    let mut rng = crate::rng::SplitMix64(seed);
    (0..n)
        .map(|_| DVec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()))
        .collect()
}

fn segments(n: usize) -> Vec<VortexSegment> {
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

fn particles(n: usize) -> Vec<VortexParticle> {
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
fn time_per_call(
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

/// Benchmark settings.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Sizes N.
    pub sizes: Vec<usize>,
    /// Wall-clock budget for the throughput sweep, s.
    pub budget_s: f64,
    /// Minimum timing window per measurement, s.
    pub min_window_s: f64,
    /// Wake sizes for the time-step calls.
    pub wake_sizes: Vec<usize>,
    /// Vortex runs: (scene file, backends).
    pub vortex_cases: Vec<(&'static str, Vec<Backend>)>,
    /// A mirror-pair scene run on the fast CPU path with the mirror shortcut on and off.
    pub mirror_case: Option<&'static str>,
    /// Scenes run on the fast CPU path with the free wake through the treecode at
    /// [`TREECODE_THETA`], right after the same run with direct sums.
    pub treecode_cases: Vec<&'static str>,
    /// Sweep throughput cases.
    pub sweep_cases: Vec<SweepCase>,
    /// Batched calls: problems per batch.
    pub batch_problems: usize,
}

impl Settings {
    /// The full benchmark: N from 1 000 to 262 144 within about two minutes.
    pub fn full() -> Self {
        Self {
            sizes: vec![1000, 4096, 16384, 65536, 262144],
            budget_s: 120.0,
            min_window_s: 0.3,
            wake_sizes: vec![820, 3280, 13120],
            vortex_cases: vec![
                (
                    "scenes/butterfly_vortex.toml",
                    vec![Backend::Cpu, Backend::Gpu],
                ),
                (
                    "scenes/peer_flap_u1.toml",
                    vec![
                        Backend::Cpu,
                        Backend::Gpu,
                        Backend::GpuSoftware,
                        Backend::CpuReference,
                    ],
                ),
                ("scenes/peer_flap_u5.toml", vec![Backend::Cpu, Backend::Gpu]),
                // the peer's other cases, on the fast CPU path
                ("scenes/peer_flap_u2.toml", vec![Backend::Cpu]),
                ("scenes/peer_flap_u3.toml", vec![Backend::Cpu]),
                ("scenes/peer_flap_u4.toml", vec![Backend::Cpu]),
                ("scenes/peer_flap_u6.toml", vec![Backend::Cpu]),
                ("scenes/peer_flap_u7.toml", vec![Backend::Cpu]),
                ("scenes/peer_flap_u8.toml", vec![Backend::Cpu]),
            ],
            mirror_case: Some("scenes/butterfly_vortex.toml"),
            treecode_cases: vec![
                "scenes/peer_flap_u1.toml",
                "scenes/peer_flap_u5.toml",
                "scenes/butterfly_vortex.toml",
            ],
            sweep_cases: vec![
                SweepCase {
                    scene: "scenes/butterfly_senda.toml",
                    runs: 128,
                    gpu: None,
                },
                SweepCase {
                    scene: "scenes/butterfly_quasi_steady.toml",
                    runs: 128,
                    gpu: None,
                },
                SweepCase {
                    scene: "scenes/butterfly_vortex.toml",
                    runs: 8,
                    gpu: Some(Backend::Gpu),
                },
                SweepCase {
                    scene: "scenes/butterfly_vortex.toml",
                    runs: 4,
                    gpu: Some(Backend::GpuSoftware),
                },
            ],
            batch_problems: 8,
        }
    }
    /// A seconds-long smoke run (tests, CI).
    pub fn quick() -> Self {
        Self {
            sizes: vec![1000, 2048],
            budget_s: 10.0,
            min_window_s: 0.01,
            wake_sizes: vec![820],
            vortex_cases: vec![("scenes/peer_flap_u6.toml", vec![Backend::Cpu])],
            mirror_case: None,
            treecode_cases: vec!["scenes/peer_flap_u6.toml"],
            sweep_cases: vec![
                SweepCase {
                    scene: "scenes/butterfly_senda.toml",
                    runs: 8,
                    gpu: None,
                },
                SweepCase {
                    scene: "scenes/peer_flap_u6.toml",
                    runs: 2,
                    gpu: Some(Backend::GpuSoftware),
                },
            ],
            batch_problems: 4,
        }
    }
}

/// Runs the benchmark; `log` receives one line per measurement as it is made.
pub fn run(settings: &Settings, log: &mut dyn FnMut(&str)) -> Report {
    let peak = fma_peak();
    log(&format!(
        "peak: {:.1} GFLOP/s f32 ({} x {} threads)",
        peak.gflops, peak.simd, peak.threads
    ));
    let mut engines: Vec<(String, Engine)> = vec![
        ("cpu-fast".into(), Engine::fast_cpu()),
        ("cpu-reference".into(), Engine::reference()),
    ];
    let mut unavailable = Vec::new();
    for (name, backend) in [
        ("gpu", Backend::Gpu),
        ("gpu-software", Backend::GpuSoftware),
    ] {
        match Engine::new(backend) {
            Ok(e) => engines.push((name.into(), e)),
            Err(e) => unavailable.push(format!("{name}: {e}")),
        }
    }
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
    let mut vortex_runs = Vec::new();
    let cases = settings
        .vortex_cases
        .iter()
        .flat_map(|(path, backends)| backends.iter().map(move |b| (*path, *b, true, None)));
    let mirror = settings.mirror_case.iter().flat_map(|p| {
        [
            (*p, Backend::Cpu, true, None),
            (*p, Backend::Cpu, false, None),
        ]
    });
    let tree = settings.treecode_cases.iter().flat_map(|p| {
        [
            (*p, Backend::Cpu, true, None),
            (*p, Backend::Cpu, true, Some(TREECODE_THETA)),
        ]
    });
    for (path, backend, shortcut, theta) in cases.chain(mirror).chain(tree) {
        let run = vortex_run(path, backend, shortcut, theta);
        match (&run.note, run.wall_s) {
            (Some(n), _) => log(&format!("vortex {path} on {}: {n}", backend.name())),
            (None, w) => log(&format!(
                "vortex {}{} {:40} {} steps: {w:.3} s ({:.2} ms a step)",
                run.case,
                run_label(&run),
                run.backend,
                run.steps,
                1e3 * w / run.steps.max(1) as f64
            )),
        }
        vortex_runs.push(run);
    }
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
    let mut sweeps = Vec::new();
    for case in &settings.sweep_cases {
        let variants: Vec<(usize, bool)> = match case.gpu {
            None => vec![(1, false), (peak.threads, false)],
            Some(_) => vec![(peak.threads, false), (peak.threads, true)],
        };
        for (workers, batch) in variants {
            let row = sweep_throughput(case, workers, batch);
            match &row.note {
                Some(n) => log(&format!("sweep {}: {n}", case.scene)),
                None => log(&format!(
                    "sweep {} ({}{}) {} runs on {} workers: {:.3} s, {:.1} runs/s, {:.1} runs/s/core",
                    row.case,
                    row.backend,
                    if row.gpu_batch { ", batched" } else { "" },
                    row.runs,
                    row.workers,
                    row.wall_s,
                    row.runs_per_s,
                    row.runs_per_s_per_core
                )),
            }
            sweeps.push(row);
        }
    }
    Report {
        cpu: cpu_model(),
        cores: peak.threads,
        peak,
        segment_flops_per_pair: SEGMENT_FLOPS_PER_PAIR,
        particle_flops_per_pair: PARTICLE_FLOPS_PER_PAIR,
        throughput,
        step_calls,
        vortex_runs,
        batched_calls,
        sweeps,
        unavailable,
    }
}

/// `problems` butterfly-sized velocity calls (a wake of `wake` segments seen from `wake / 2 +
/// 40` points, each problem its own wake) timed one dispatch each against one batched dispatch,
/// side by side (alternating, so drifts of a shared machine fall on both).
fn batched_vs_separate(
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

/// A sweep of `case.runs` thorax angles (0 to 40 deg) of a shipped scene on `workers` threads,
/// rows written to a temporary folder as a real sweep does; a GPU case runs one wingbeat on its
/// backend, its calls batched (`induced::batch`, 2 ms wait as `flapsim sweep`) or not.
fn sweep_throughput(case: &SweepCase, workers: usize, batch: bool) -> SweepThroughput {
    let path = case.scene;
    let runs = case.runs;
    let mut row = SweepThroughput {
        case: path.into(),
        runs,
        workers,
        wall_s: 0.0,
        runs_per_s: 0.0,
        runs_per_s_per_core: 0.0,
        backend: "scene's".into(),
        gpu_batch: batch,
        calls_per_dispatch: None,
        note: None,
    };
    let out = std::env::temp_dir().join(format!(
        "flapsim-bench-sweep-{}-{workers}-{batch}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&out);
    let base = match base_scene(case, &out) {
        Ok(b) => b,
        Err(e) => {
            row.note = Some(format!("skipped: {path}: {e}"));
            return row;
        }
    };
    if let Some(b) = case.gpu {
        row.backend = b.name().into();
        if let Err(e) = Engine::new(b) {
            row.note = Some(format!("skipped: {e}"));
            return row;
        }
    }
    let text = format!(
        "base = {:?}\n[[parameter]]\npath = \"kinematics.theta_t.constant_deg\"\nfrom = 0.0\nto = 40.0\ncount = {runs}\n",
        base.display().to_string()
    );
    let spec =
        crate::sweep::spec::SweepSpec::parse(std::path::Path::new("bench-sweep.toml"), &text);
    let sweep = match spec
        .map_err(|e| e.to_string())
        .and_then(|s| crate::sweep::Sweep::new(s).map_err(|e| e.to_string()))
    {
        Ok(s) => s,
        Err(e) => {
            row.note = Some(format!("skipped: {e}"));
            return row;
        }
    };
    if let Ok(scene) = crate::scene::Scene::parse(&sweep.spec.base, &sweep.spec.base_src) {
        row.case = scene.name;
    }
    let opts = crate::sweep::Options {
        out: out.clone(),
        resume: false,
        shard: None,
        jobs: Some(workers),
        gpu_batch_wait: batch.then(|| std::time::Duration::from_millis(2)),
    };
    let start = Instant::now();
    let result = crate::sweep::run_sweep(&sweep, &opts, &|_, _, _| {});
    row.wall_s = start.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&out);
    match result {
        Ok(s) if s.failed == 0 => {
            row.runs_per_s = runs as f64 / row.wall_s;
            row.runs_per_s_per_core = row.runs_per_s / workers as f64;
            row.calls_per_dispatch = s
                .gpu_batch
                .filter(|b| b.dispatches > 0)
                .map(|b| b.calls as f64 / b.dispatches as f64);
        }
        Ok(s) => row.note = Some(format!("{} runs failed", s.failed)),
        Err(e) => row.note = Some(format!("failed: {e}")),
    }
    row
}

/// The base scene of a sweep case: the shipped file, or (a GPU case) a copy in `dir` on the
/// case's backend for one wingbeat.
fn base_scene(case: &SweepCase, dir: &std::path::Path) -> Result<std::path::PathBuf, String> {
    let path = std::fs::canonicalize(case.scene).map_err(|e| e.to_string())?;
    let Some(backend) = case.gpu else {
        return Ok(path);
    };
    let src = std::fs::read_to_string(&path).map_err(|e| e.to_string())?;
    let edited = crate::scene::edit::apply(
        &src,
        &[
            ("run.backend", &toml::Value::String(backend.name().into())),
            ("run.cycles", &toml::Value::Float(1.0)),
        ],
    )
    .map_err(|e| e.to_string())?;
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let copy = dir.join("base.toml");
    std::fs::write(&copy, edited).map_err(|e| e.to_string())?;
    Ok(copy)
}

/// The treecode's opening angle in the benchmark's treecode rows.
pub const TREECODE_THETA: f64 = 0.5;

/// What sets a vortex row apart from the scene as shipped, for tables and logs.
fn run_label(run: &VortexRun) -> String {
    let mut label = String::new();
    if !run.mirror_shortcut {
        label.push_str(" (mirror shortcut off)");
    }
    if let Some(theta) = run.far_field_theta {
        label.push_str(&format!(" (treecode {theta})"));
    }
    label
}

/// Runs a shipped vortex scene on one backend (skipped with a note when the scene or the
/// backend is not available), with the mirror shortcut as given and the free wake through the
/// treecode at `far_field_theta` (direct sums for `None`).
fn vortex_run(
    path: &str,
    backend: Backend,
    mirror_shortcut: bool,
    far_field_theta: Option<f64>,
) -> VortexRun {
    let mut row = VortexRun {
        case: path.into(),
        backend: backend.name().into(),
        steps: 0,
        wall_s: 0.0,
        stages: Default::default(),
        mirror_shortcut,
        far_field_theta,
        note: None,
    };
    let mut scene = match crate::scene::Scene::load(std::path::Path::new(path)) {
        Ok(s) => s,
        Err(e) => {
            row.note = Some(format!("skipped: {e}"));
            return row;
        }
    };
    if let Err(e) = Engine::new(backend) {
        row.note = Some(format!("skipped: {e}"));
        return row;
    }
    scene.backend = backend;
    scene.vortex_mirror_shortcut = mirror_shortcut;
    scene.vortex_far_field_theta = far_field_theta;
    row.case = scene.name.clone();
    let model = crate::sim::Model::from_scene(&scene);
    let start = Instant::now();
    let out = crate::sim::run::run(&model, &scene, &mut |_| {});
    row.wall_s = start.elapsed().as_secs_f64();
    row.steps = out.steps;
    if let Some(e) = &out.engine {
        row.backend = e.description.clone();
        row.stages = e.stages;
    }
    if let Some(e) = out.error {
        row.note = Some(format!("failed: {e}"));
    }
    row
}

fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string())
}

/// The report as a table.
pub fn table(r: &Report) -> String {
    let mut s = format!(
        "machine: {} ({} threads); peak {:.1} GFLOP/s f32 ({})\n",
        r.cpu, r.cores, r.peak.gflops, r.peak.simd
    );
    s.push_str(&format!(
        "{:<10} {:<44} {:>8} {:>12} {:>12} {:>9} {:>7}\n",
        "kernel", "backend", "N", "s/eval", "pairs/s", "GFLOP/s", "% peak"
    ));
    for t in &r.throughput {
        match t.seconds {
            Some(sec) => s.push_str(&format!(
                "{:<10} {:<44} {:>8} {:>12.3e} {:>12.3e} {:>9.1} {:>7.1}\n",
                t.kernel,
                t.backend,
                t.n,
                sec,
                t.pairs_per_s.unwrap_or(0.0),
                t.gflops.unwrap_or(0.0),
                100.0 * t.fraction_of_cpu_peak.unwrap_or(0.0)
            )),
            None => s.push_str(&format!(
                "{:<10} {:<44} {:>8} {}\n",
                t.kernel,
                t.backend,
                t.n,
                t.note.as_deref().unwrap_or("")
            )),
        }
    }
    s.push_str("engine call in a time step (append one wake row, upload, dispatch, read back):\n");
    for c in &r.step_calls {
        s.push_str(&format!(
            "  {:<44} wake {:>6} targets {:>6}: {:.3e} s\n",
            c.backend, c.sources, c.targets, c.seconds
        ));
    }
    if !r.vortex_runs.is_empty() {
        s.push_str("vortex-method runs (s in all; geometry / engine / solve / loads / wake):\n");
    }
    for v in &r.vortex_runs {
        match &v.note {
            Some(n) => s.push_str(&format!("  {:<22} {:<36} {n}\n", v.case, v.backend)),
            None => {
                let t = &v.stages;
                s.push_str(&format!(
                    "  {:<22} {:<36} {:>4} steps {:>8.3} s: {:.3} / {:.3} / {:.3} / {:.3} / {:.3}{}\n",
                    v.case,
                    v.backend,
                    v.steps,
                    v.wall_s,
                    t.geometry,
                    t.engine,
                    t.solve,
                    t.loads,
                    t.wake,
                    run_label(v)
                ))
            }
        }
    }
    if !r.batched_calls.is_empty() {
        s.push_str("several runs' calls, one dispatch each vs one batched dispatch:\n");
    }
    for b in &r.batched_calls {
        s.push_str(&format!(
            "  {:<44} {} x (wake {} targets {}): {:.3e} s vs {:.3e} s ({:.2}x)\n",
            b.backend,
            b.problems,
            b.sources,
            b.targets,
            b.separate_s,
            b.batched_s,
            b.separate_s / b.batched_s
        ));
    }
    if !r.sweeps.is_empty() {
        s.push_str("sweep throughput (rows written as each run finishes):\n");
    }
    for w in &r.sweeps {
        let how = match (w.gpu_batch, w.calls_per_dispatch) {
            (true, Some(c)) => format!("{} batched, {c:.2} calls/dispatch", w.backend),
            (true, None) => format!("{} batched", w.backend),
            (false, _) => w.backend.clone(),
        };
        match &w.note {
            Some(n) => s.push_str(&format!("  {:<22} {how:<40} {n}\n", w.case)),
            None => s.push_str(&format!(
                "  {:<22} {how:<40} {:>5} runs {:>3} workers {:>8.3} s {:>9.3} runs/s {:>9.3} runs/s/core\n",
                w.case, w.runs, w.workers, w.wall_s, w.runs_per_s, w.runs_per_s_per_core
            )),
        }
    }
    for u in &r.unavailable {
        s.push_str(&format!("unavailable: {u}\n"));
    }
    s
}

//! The wgpu backend: one device, five compute pipelines (one per WGSL entry point: the three
//! kernels and the batched forms of the two velocity kernels), resident source buffers that
//! grow in place, and typed errors for everything the device can refuse.

use super::EngineError;
use super::layout::{
    GpuBatchBlock, GpuParams, GpuParticle, GpuSegment, GpuVelocityGradient, SHADER_SOURCE,
    WORKGROUP_SIZE,
};
pub use crate::gpu::AdapterChoice;
use crate::gpu::{map_for_reading, open_device};
use bytemuck::Zeroable;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The three kernels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// `segment_velocity`
    SegmentVelocity,
    /// `particle_velocity`
    ParticleVelocity,
    /// `particle_velocity_gradient`
    ParticleVelocityGradient,
}

impl Kernel {
    /// The WGSL entry point.
    pub fn entry_point(self) -> &'static str {
        match self {
            Kernel::SegmentVelocity => "segment_velocity",
            Kernel::ParticleVelocity => "particle_velocity",
            Kernel::ParticleVelocityGradient => "particle_velocity_gradient",
        }
    }

    /// The WGSL entry point of the batched form (`None`: the kernel is not batched).
    pub fn batched_entry_point(self) -> Option<&'static str> {
        match self {
            Kernel::SegmentVelocity => Some("segment_velocity_batched"),
            Kernel::ParticleVelocity => Some("particle_velocity_batched"),
            Kernel::ParticleVelocityGradient => None,
        }
    }

    fn floats_per_target(self) -> usize {
        if self == Kernel::ParticleVelocityGradient {
            16
        } else {
            4
        }
    }
}

/// A storage buffer on the device holding `len` items, with room for `capacity`.
#[derive(Debug)]
pub struct DeviceArray {
    buffer: wgpu::Buffer,
    capacity: usize,
    item_size: usize,
}

/// One problem of a batched dispatch: its targets, and its sources as packed bytes
/// ([`GpuSegment`] or [`GpuParticle`] items of `source_bytes` each).
#[derive(Debug, Clone, Copy)]
pub struct BatchProblem<'a> {
    /// Targets (xyz, w unused).
    pub targets: &'a [[f32; 4]],
    /// Packed sources.
    pub sources: &'a [u8],
    /// Bytes per source item.
    pub source_bytes: usize,
    /// Core model code (segments only).
    pub core_model: u32,
}

/// A GPU and its pipelines.
pub struct GpuContext {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    layout: wgpu::BindGroupLayout,
    pipelines: [wgpu::ComputePipeline; 3],
    /// The batched forms of `segment_velocity` and `particle_velocity`.
    batched_pipelines: [wgpu::ComputePipeline; 2],
    lost: Arc<AtomicBool>,
    /// Stand-ins for the bindings a kernel does not use (one read-only, one read-write: a
    /// buffer may not be both within one dispatch).
    dummy_read: wgpu::Buffer,
    dummy_write: wgpu::Buffer,
}

impl std::fmt::Debug for GpuContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "GpuContext({} / {:?})",
            self.info.name, self.info.device_type
        )
    }
}

fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

impl GpuContext {
    /// Opens an adapter of the chosen kind and builds the pipelines.
    pub fn new(choice: AdapterChoice) -> Result<Self, EngineError> {
        let (device, queue, info) = open_device(choice, "flapsim induced velocity")?;
        let lost = Arc::new(AtomicBool::new(false));
        let flag = lost.clone();
        device.set_device_lost_callback(move |_, _| flag.store(true, Ordering::SeqCst));
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("biot_savart.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER_SOURCE.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("biot_savart"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                storage_entry(1, true),
                storage_entry(2, true),
                storage_entry(3, true),
                storage_entry(4, false),
                storage_entry(5, false),
                storage_entry(6, true),
            ],
        });
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("biot_savart"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let make = |entry: &str| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: Some(&pl),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let pipelines = [
            Kernel::SegmentVelocity,
            Kernel::ParticleVelocity,
            Kernel::ParticleVelocityGradient,
        ]
        .map(|k| make(k.entry_point()));
        let batched_pipelines = [Kernel::SegmentVelocity, Kernel::ParticleVelocity]
            .map(|k| make(k.batched_entry_point().expect("a batched kernel")));
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(EngineError::Validation(e.to_string()));
        }
        let dummy = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 64,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            })
        };
        let (dummy_read, dummy_write) = (dummy("unused input"), dummy("unused output"));
        Ok(Self {
            device,
            queue,
            info,
            layout,
            pipelines,
            batched_pipelines,
            lost,
            dummy_read,
            dummy_write,
        })
    }

    /// Adapter name.
    pub fn adapter_name(&self) -> &str {
        &self.info.name
    }

    /// Adapter type (`Cpu` for a software adapter).
    pub fn adapter_type(&self) -> String {
        format!("{:?}", self.info.device_type)
    }

    /// Whether the device was lost (or destroyed).
    pub fn is_lost(&self) -> bool {
        self.lost.load(Ordering::SeqCst)
    }

    fn check_lost(&self) -> Result<(), EngineError> {
        if self.lost.load(Ordering::SeqCst) {
            return Err(EngineError::DeviceLost("the device was lost".into()));
        }
        Ok(())
    }

    /// A resident array with room for `capacity` items of `item_size` bytes.
    pub fn create_array(
        &self,
        capacity: usize,
        item_size: usize,
    ) -> Result<DeviceArray, EngineError> {
        self.check_lost()?;
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("sources"),
            size: ((capacity.max(1) * item_size) as u64).next_multiple_of(16),
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_DST
                | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(EngineError::OutOfMemory(e.to_string()));
        }
        Ok(DeviceArray {
            buffer,
            capacity: capacity.max(1),
            item_size,
        })
    }

    /// Writes `bytes` at item `offset`, growing the array (keeping its contents) if needed.
    pub fn write_array(
        &self,
        array: &mut DeviceArray,
        offset: usize,
        bytes: &[u8],
    ) -> Result<(), EngineError> {
        let items = bytes.len() / array.item_size;
        if offset + items > array.capacity {
            let grown =
                self.create_array((offset + items).max(2 * array.capacity), array.item_size)?;
            let mut enc = self.device.create_command_encoder(&Default::default());
            enc.copy_buffer_to_buffer(
                &array.buffer,
                0,
                &grown.buffer,
                0,
                Some((array.capacity * array.item_size) as u64),
            );
            self.queue.submit([enc.finish()]);
            *array = grown;
        }
        if !bytes.is_empty() {
            self.queue
                .write_buffer(&array.buffer, (offset * array.item_size) as u64, bytes);
        }
        Ok(())
    }

    /// Runs a kernel over `targets` with `n_sources` resident sources; returns the raw output
    /// (`vec4` per target for velocities, four `vec4` per target for gradients).
    pub fn dispatch(
        &self,
        kernel: Kernel,
        params: GpuParams,
        targets: &[[f32; 4]],
        segments: Option<&DeviceArray>,
        particles: Option<&DeviceArray>,
    ) -> Result<Vec<f32>, EngineError> {
        let pipeline = match kernel {
            Kernel::SegmentVelocity => &self.pipelines[0],
            Kernel::ParticleVelocity => &self.pipelines[1],
            Kernel::ParticleVelocityGradient => &self.pipelines[2],
        };
        self.run_kernel(
            kernel,
            pipeline,
            params,
            targets,
            [
                segments.map(|a| &a.buffer),
                particles.map(|a| &a.buffer),
                None,
            ],
            (targets.len() as u32).div_ceil(WORKGROUP_SIZE),
        )
    }

    /// The most workgroups one dispatch may have along x (a batch is split to fit).
    pub fn max_workgroups(&self) -> u32 {
        self.device.limits().max_compute_workgroups_per_dimension
    }

    /// Runs a velocity kernel on several independent problems in one dispatch (one upload, one
    /// submission, one readback): each problem's targets see only its own sources
    /// (`shaders/biot_savart.wgsl`, `segment_velocity_batched`). Returns each problem's raw
    /// output (`vec4` per target) in order.
    pub fn dispatch_batch(
        &self,
        kernel: Kernel,
        problems: &[BatchProblem<'_>],
    ) -> Result<Vec<Vec<f32>>, EngineError> {
        let pipeline = match kernel {
            Kernel::SegmentVelocity => &self.batched_pipelines[0],
            Kernel::ParticleVelocity => &self.batched_pipelines[1],
            Kernel::ParticleVelocityGradient => {
                return Err(EngineError::Validation(
                    "particle_velocity_gradient has no batched form".into(),
                ));
            }
        };
        let mut targets: Vec<[f32; 4]> = Vec::new();
        let mut sources: Vec<u8> = Vec::new();
        let mut blocks: Vec<GpuBatchBlock> = Vec::new();
        for p in problems {
            let first_target = targets.len() as u32;
            let end_target = first_target + p.targets.len() as u32;
            let first_source = (sources.len() / p.source_bytes.max(1)) as u32;
            let n_sources = (p.sources.len() / p.source_bytes.max(1)) as u32;
            for b in (first_target..end_target).step_by(WORKGROUP_SIZE as usize) {
                blocks.push(GpuBatchBlock {
                    first_target: b,
                    end_target,
                    first_source,
                    n_sources,
                    core_model: p.core_model,
                    ..GpuBatchBlock::zeroed()
                });
            }
            targets.extend_from_slice(p.targets);
            sources.extend_from_slice(p.sources);
        }
        if blocks.is_empty() {
            return Ok(problems.iter().map(|_| Vec::new()).collect());
        }
        let upload = |label: &str, bytes: &[u8]| {
            let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: (bytes.len() as u64).max(64).next_multiple_of(16),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            if !bytes.is_empty() {
                self.queue.write_buffer(&buffer, 0, bytes);
            }
            buffer
        };
        let source_buf = upload("batched sources", &sources);
        let block_buf = upload("batch blocks", bytemuck::cast_slice(&blocks));
        let (segments, particles) = if kernel == Kernel::SegmentVelocity {
            (Some(&source_buf), None)
        } else {
            (None, Some(&source_buf))
        };
        let params = GpuParams {
            n_sources: 0,
            n_targets: targets.len() as u32,
            core_model: 0,
            pad: 0,
        };
        let raw = self.run_kernel(
            kernel,
            pipeline,
            params,
            &targets,
            [segments, particles, Some(&block_buf)],
            blocks.len() as u32,
        )?;
        let mut out = Vec::with_capacity(problems.len());
        let mut at = 0;
        for p in problems {
            let n = p.targets.len() * 4;
            out.push(raw[at..at + n].to_vec());
            at += n;
        }
        Ok(out)
    }

    /// One dispatch of `workgroups` workgroups of `pipeline` over `targets`, with the bound
    /// `[segments, particles, batch blocks]` (stand-ins for those not given), read back.
    fn run_kernel(
        &self,
        kernel: Kernel,
        pipeline: &wgpu::ComputePipeline,
        params: GpuParams,
        targets: &[[f32; 4]],
        inputs: [Option<&wgpu::Buffer>; 3],
        workgroups: u32,
    ) -> Result<Vec<f32>, EngineError> {
        self.check_lost()?;
        let n = targets.len();
        if n == 0 {
            return Ok(Vec::new());
        }
        let out_bytes = (n * kernel.floats_per_target() * 4) as u64;
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let val = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mk = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(16),
                usage,
                mapped_at_creation: false,
            })
        };
        let uniform = mk(
            "params",
            16,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        self.queue
            .write_buffer(&uniform, 0, bytemuck::bytes_of(&params));
        let target_buf = mk(
            "targets",
            (n * 16) as u64,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        );
        self.queue
            .write_buffer(&target_buf, 0, bytemuck::cast_slice(targets));
        let out = mk(
            "out",
            out_bytes,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        );
        let staging = mk(
            "readback",
            out_bytes,
            wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        );
        let (vel, grad) = if kernel == Kernel::ParticleVelocityGradient {
            (&self.dummy_write, &out)
        } else {
            (&out, &self.dummy_write)
        };
        let input = |k: usize| inputs[k].unwrap_or(&self.dummy_read).as_entire_binding();
        let entry = |binding: u32, resource| wgpu::BindGroupEntry { binding, resource };
        let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("biot_savart"),
            layout: &self.layout,
            entries: &[
                entry(0, uniform.as_entire_binding()),
                entry(1, target_buf.as_entire_binding()),
                entry(2, input(0)),
                entry(3, input(1)),
                entry(4, vel.as_entire_binding()),
                entry(5, grad.as_entire_binding()),
                entry(6, input(2)),
            ],
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(kernel.entry_point()),
                timestamp_writes: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(workgroups, 1, 1);
        }
        enc.copy_buffer_to_buffer(&out, 0, &staging, 0, Some(out_bytes));
        self.queue.submit([enc.finish()]);
        if let Some(e) = pollster::block_on(val.pop()) {
            return Err(EngineError::Validation(e.to_string()));
        }
        if let Some(e) = pollster::block_on(oom.pop()) {
            return Err(EngineError::OutOfMemory(e.to_string()));
        }
        let slice = staging.slice(..);
        map_for_reading(&self.device, &slice)?;
        self.check_lost()?;
        let data = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| EngineError::DeviceLost(e.to_string()))?;
            bytemuck::cast_slice::<u8, f32>(&view).to_vec()
        };
        staging.unmap();
        Ok(data)
    }

    /// Simulates the loss of the device (for tests of the fallback path).
    pub fn destroy_for_test(&self) {
        self.device.destroy();
        self.lost.store(true, Ordering::SeqCst);
    }
}

/// Size of one item of each source kind, bytes.
pub const SEGMENT_BYTES: usize = std::mem::size_of::<GpuSegment>();
/// Size of one particle, bytes.
pub const PARTICLE_BYTES: usize = std::mem::size_of::<GpuParticle>();
/// Size of one gradient result, bytes.
pub const GRADIENT_BYTES: usize = std::mem::size_of::<GpuVelocityGradient>();

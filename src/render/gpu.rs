//! The offscreen frame renderer on wgpu: the triangle list of [`super::raster::triangles`]
//! drawn into an RGBA8 texture with a 32-bit depth buffer (depth test `Less`, no culling, the
//! same rules as the CPU rasteriser) and read back. Works on a hardware GPU or on the software
//! adapter (lavapipe).

use super::raster::{BACKGROUND, Image, Vertex};
use crate::gpu::{AdapterChoice, DeviceError, map_for_reading, open_device};

/// The frame shader (`shaders/frame.wgsl`).
pub const FRAME_SHADER: &str = include_str!("../../shaders/frame.wgsl");
const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A device and the frame pipeline.
pub struct GpuRenderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    pipeline: wgpu::RenderPipeline,
}

impl std::fmt::Debug for GpuRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "GpuRenderer({} / {:?})",
            self.info.name, self.info.device_type
        )
    }
}

impl GpuRenderer {
    /// Opens an adapter of the chosen kind and builds the pipeline.
    pub fn new(choice: AdapterChoice) -> Result<Self, DeviceError> {
        let (device, queue, info) = open_device(choice, "flapsim frames")?;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("frame.wgsl"),
            source: wgpu::ShaderSource::Wgsl(FRAME_SHADER.into()),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("frame"),
            bind_group_layouts: &[],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("frame"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: COLOUR_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(DeviceError::Validation(e.to_string()));
        }
        Ok(Self {
            device,
            queue,
            info,
            pipeline,
        })
    }

    /// Adapter name and type, e.g. `llvmpipe (...)`, `Cpu`.
    pub fn adapter(&self) -> (String, String) {
        (
            self.info.name.clone(),
            format!("{:?}", self.info.device_type),
        )
    }

    /// Draws a triangle list into a `width` x `height` image: the frame's textures, the
    /// vertices uploaded, one render pass, the colour copied to a readback buffer and read back
    /// row by row (validation errors of the whole submission reported as one).
    pub fn render(
        &self,
        vertices: &[Vertex],
        width: u32,
        height: u32,
    ) -> Result<Image, DeviceError> {
        let dev = &self.device;
        let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let (colour, depth) = self.frame_textures(size);
        // rows padded to the 256-byte copy alignment
        let row = (4 * width).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame readback"),
            size: u64::from(row) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let vbuf = self.vertex_buffer(vertices);
        let mut enc = dev.create_command_encoder(&Default::default());
        self.draw_pass(&mut enc, (&colour, &depth), &vbuf, vertices.len() as u32);
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &colour,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(height),
                },
            },
            size,
        );
        self.queue.submit([enc.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(DeviceError::Validation(e.to_string()));
        }
        let rgba = read_rows(dev, &readback, row, width, height)?;
        Ok(Image {
            width,
            height,
            rgba,
        })
    }

    /// The frame's colour texture (a render target to copy from) and depth texture.
    fn frame_textures(&self, size: wgpu::Extent3d) -> (wgpu::Texture, wgpu::Texture) {
        let texture = |format, usage, label| {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let colour = texture(
            COLOUR_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            "frame colour",
        );
        let depth = texture(
            DEPTH_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
            "frame depth",
        );
        (colour, depth)
    }

    /// The vertices in a vertex buffer (at least 16 bytes: an empty frame still binds one).
    fn vertex_buffer(&self, vertices: &[Vertex]) -> wgpu::Buffer {
        let bytes: &[u8] = bytemuck::cast_slice(vertices);
        let vbuf = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame vertices"),
            size: (bytes.len() as u64).max(16),
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        if !bytes.is_empty() {
            self.queue.write_buffer(&vbuf, 0, bytes);
        }
        vbuf
    }

    /// Records the render pass: colour cleared to the background, depth to 1, the `count`
    /// vertices of `vbuf` drawn as triangles.
    fn draw_pass(
        &self,
        enc: &mut wgpu::CommandEncoder,
        (colour, depth): (&wgpu::Texture, &wgpu::Texture),
        vbuf: &wgpu::Buffer,
        count: u32,
    ) {
        let colour_view = colour.create_view(&Default::default());
        let depth_view = depth.create_view(&Default::default());
        let bg = BACKGROUND.map(|c| f64::from(c) / 255.0);
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("frame"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &colour_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: bg[0],
                        g: bg[1],
                        b: bg[2],
                        a: bg[3],
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_vertex_buffer(0, vbuf.slice(..));
        pass.draw(0..count, 0..1);
    }
}

/// The `width` x `height` RGBA pixels of a mapped-for-reading copy whose rows are `row` bytes
/// apart (padded to the copy alignment), unpadded.
fn read_rows(
    dev: &wgpu::Device,
    readback: &wgpu::Buffer,
    row: u32,
    width: u32,
    height: u32,
) -> Result<Vec<u8>, DeviceError> {
    let slice = readback.slice(..);
    map_for_reading(dev, &slice)?;
    let mut rgba = Vec::with_capacity((4 * width * height) as usize);
    {
        let view = slice
            .get_mapped_range()
            .map_err(|e| DeviceError::DeviceLost(e.to_string()))?;
        for y in 0..height as usize {
            let start = y * row as usize;
            rgba.extend_from_slice(&view[start..start + 4 * width as usize]);
        }
    }
    readback.unmap();
    Ok(rgba)
}

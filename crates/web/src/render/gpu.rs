//! The wgpu backend: WebGPU where the browser has it, WebGL2 otherwise. Every shape becomes
//! triangles (lines as quads, so widths hold on both APIs) coloured per vertex.

use super::{Renderer, Rgba, Scene, Shape};
use std::sync::Arc;
use web_sys::HtmlCanvasElement;

const SHADER: &str = r#"
struct Out { @builtin(position) pos: vec4<f32>, @location(0) color: vec4<f32> };
@vertex fn vs(@location(0) p: vec2<f32>, @location(1) c: vec4<f32>) -> Out {
    var o: Out;
    o.pos = vec4<f32>(p, 0.0, 1.0);
    o.color = c;
    return o;
}
@fragment fn fs(i: Out) -> @location(0) vec4<f32> { return i.color; }
"#;

/// Words per vertex: x, y (clip space, f32) and the colour (r, g, b, a as unorm8, one word):
/// half the bytes of four f32 colours, for the 10,000-point trails uploaded every frame.
const VERTEX_WORDS: usize = 3;

pub struct Gpu {
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipeline: wgpu::RenderPipeline,
    buffer: Option<wgpu::Buffer>,
    srgb: bool,
    name: &'static str,
    verts: Vec<u32>,
}

impl Gpu {
    /// `webgpu`: whether WebGPU may be used (else WebGL2 only).
    pub async fn new(canvas: HtmlCanvasElement, webgpu: bool) -> Result<Gpu, String> {
        let (w, h) = (canvas.width().max(1), canvas.height().max(1));
        let backends = if webgpu {
            wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL
        } else {
            wgpu::Backends::GL
        };
        let desc = wgpu::InstanceDescriptor {
            backends,
            ..Default::default()
        };
        let instance = wgpu::util::new_instance_with_webgpu_detection(&desc).await;
        let surface = instance
            .create_surface(wgpu::SurfaceTarget::Canvas(canvas))
            .map_err(|e| format!("surface: {e}"))?;
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                compatible_surface: Some(&surface),
                ..Default::default()
            })
            .await
            .map_err(|e| format!("adapter: {e}"))?;
        let name = match adapter.get_info().backend {
            wgpu::Backend::BrowserWebGpu => "webgpu",
            _ => "webgl2",
        };
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("rdw"),
                required_limits: adapter.limits(),
                ..Default::default()
            })
            .await
            .map_err(|e| format!("device: {e}"))?;
        // The default handler panics; a drawing error must only be logged.
        device.on_uncaptured_error(Arc::new(|e| {
            web_sys::console::warn_1(&format!("wgpu: {e}").into())
        }));
        let caps = surface.get_capabilities(&adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or(caps.formats.first().copied())
            .ok_or("surface: no format")?;
        let alpha = caps
            .alpha_modes
            .first()
            .copied()
            .unwrap_or(wgpu::CompositeAlphaMode::Auto);
        surface.configure(
            &device,
            &wgpu::SurfaceConfiguration {
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                format,
                width: w,
                height: h,
                present_mode: wgpu::PresentMode::Fifo,
                desired_maximum_frame_latency: 2,
                alpha_mode: alpha,
                view_formats: vec![],
            },
        );
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("rdw"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let attrs = [
            wgpu::VertexAttribute {
                format: wgpu::VertexFormat::Float32x2,
                offset: 0,
                shader_location: 0,
            },
            wgpu::VertexAttribute {
                format: wgpu::VertexFormat::Unorm8x4,
                offset: 8,
                shader_location: 1,
            },
        ];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("rdw"),
            layout: None,
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[wgpu::VertexBufferLayout {
                    array_stride: (VERTEX_WORDS * 4) as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attrs,
                }],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        Ok(Gpu {
            surface,
            device,
            queue,
            pipeline,
            buffer: None,
            srgb: format.is_srgb(),
            name,
            verts: Vec::new(),
        })
    }

    fn colour(&self, c: Rgba) -> Rgba {
        if self.srgb {
            [c[0].powf(2.2), c[1].powf(2.2), c[2].powf(2.2), c[3]]
        } else {
            c
        }
    }
}

/// A colour as four unorm8 in one word (r in the lowest byte, as `Unorm8x4` reads it).
fn pack(c: Rgba) -> u32 {
    let b = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u32;
    b(c[0]) | b(c[1]) << 8 | b(c[2]) << 16 | b(c[3]) << 24
}

/// Appends the triangles of a scene, in clip space.
fn tessellate(scene: &Scene, out: &mut Vec<u32>, colour: impl Fn(Rgba) -> Rgba) {
    let (sx, sy) = (2.0 / scene.width, -2.0 / scene.height);
    let mut tri = |p: [[f32; 2]; 3], c: u32| {
        for v in p {
            out.extend_from_slice(&[(v[0] * sx - 1.0).to_bits(), (v[1] * sy + 1.0).to_bits(), c]);
        }
    };
    for s in &scene.shapes {
        match s {
            Shape::Line {
                pts,
                width,
                color,
                closed,
            } => {
                let c = pack(colour(*color));
                let n = pts.len();
                let segs = if *closed { n } else { n.saturating_sub(1) };
                for i in 0..segs {
                    let (a, b) = (pts[i], pts[(i + 1) % n]);
                    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                    let len = (dx * dx + dy * dy).sqrt();
                    if len < 1e-6 {
                        continue;
                    }
                    let h = width / 2.0;
                    // Extend each end by half the width so segments meet without gaps.
                    let (ux, uy) = (dx / len * h, dy / len * h);
                    let (nx, ny) = (-uy, ux);
                    let a0 = [a[0] - ux + nx, a[1] - uy + ny];
                    let a1 = [a[0] - ux - nx, a[1] - uy - ny];
                    let b0 = [b[0] + ux + nx, b[1] + uy + ny];
                    let b1 = [b[0] + ux - nx, b[1] + uy - ny];
                    tri([a0, a1, b0], c);
                    tri([a1, b1, b0], c);
                }
            }
            Shape::Rect { min, max, color } => {
                let c = pack(colour(*color));
                tri([*min, [max[0], min[1]], *max], c);
                tri([*min, *max, [min[0], max[1]]], c);
            }
            Shape::Polygon { tris, color, .. } => {
                let c = pack(colour(*color));
                for t in tris {
                    tri(*t, c);
                }
            }
            Shape::Dot { at, radius, color } => {
                let c = pack(colour(*color));
                const K: usize = 12;
                let p = |k: usize| {
                    let a = k as f32 * std::f32::consts::TAU / K as f32;
                    [at[0] + radius * a.cos(), at[1] + radius * a.sin()]
                };
                for k in 0..K {
                    tri([*at, p(k), p(k + 1)], c);
                }
            }
        }
    }
}

impl Renderer for Gpu {
    fn name(&self) -> &'static str {
        self.name
    }

    fn draw(&mut self, scene: &Scene) -> Result<(), String> {
        let mut verts = std::mem::take(&mut self.verts);
        verts.clear();
        tessellate(scene, &mut verts, |c| self.colour(c));
        // SAFETY: any u32 is four initialised bytes; the slice borrows `verts` only here.
        let bytes =
            unsafe { std::slice::from_raw_parts(verts.as_ptr() as *const u8, verts.len() * 4) };
        let need = (bytes.len() as u64).max(16).next_power_of_two();
        if self.buffer.as_ref().is_none_or(|b| b.size() < need) {
            self.buffer = Some(self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("rdw vertices"),
                size: need,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        let buffer = self.buffer.as_ref().ok_or("no vertex buffer")?;
        if !bytes.is_empty() {
            self.queue.write_buffer(buffer, 0, bytes);
        }
        let frame = self
            .surface
            .get_current_texture()
            .map_err(|e| format!("frame: {e}"))?;
        let view = frame
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let bg = self.colour(scene.background);
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("rdw") });
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("rdw"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: bg[0] as f64,
                            g: bg[1] as f64,
                            b: bg[2] as f64,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.draw(0..(verts.len() / VERTEX_WORDS) as u32, 0..1);
        }
        self.queue.submit([enc.finish()]);
        frame.present();
        self.verts = verts;
        Ok(())
    }
}

//! Shaders, pipelines and the attachments shared by every frame, as one struct per pass.
//!
//! Per frame: [`ShadowPass`], a depth-only pass from the key light into the shadow map;
//! [`ShadePass`], the lit pass (MSAA, resolved into one sRGB image); and, when depth is asked
//! for, [`DepthPass`], a single-sample pass writing view depth into an `R32Float` image. Bind
//! group 0 is the uniform block; group 1 (lit pass only) is the shadow map with its comparison
//! sampler, kept apart because the shadow pass writes it.

use super::gpu::Gpu;
use super::lights::{Globals, SHADOW_MAP_SIZE};
use super::topology::{AlbedoCache, Topology};
use super::{RenderError, RenderSettings};
use crate::frame::srgb8_to_linear;

/// Every shader starts with the shared uniform block (`shaders/globals.wgsl`): WGSL has no
/// includes, so the prelude is prepended here.
macro_rules! shader {
    ($file:literal) => {
        concat!(
            include_str!("../../shaders/globals.wgsl"),
            include_str!(concat!("../../shaders/", $file))
        )
    };
}

/// The lit pass shader (`shaders/shade.wgsl`).
pub(super) const SHADE_WGSL: &str = shader!("shade.wgsl");
/// The view-depth shader (`shaders/depth.wgsl`).
pub(super) const DEPTH_WGSL: &str = shader!("depth.wgsl");
/// The key light's shadow-map shader (`shaders/shadow.wgsl`).
pub(super) const SHADOW_WGSL: &str = shader!("shadow.wgsl");

const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const VIEW_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Everything that lives as long as the renderer: the uniform block and the passes.
pub(super) struct Pipelines {
    pub globals: wgpu::Buffer,
    pub globals_group: wgpu::BindGroup,
    /// `None` with `shadows: false` (the lit pass then reads a cleared 1×1 map).
    pub shadow: Option<ShadowPass>,
    pub shade: ShadePass,
    /// `Some` exactly when depth is read back.
    pub depth: Option<DepthPass>,
    /// Textured parts' images, uploaded once each.
    pub albedo: AlbedoCache,
}

/// The key light's depth-only pass into the shadow map the lit pass samples.
pub(super) struct ShadowPass {
    pipeline: Sided,
    map: wgpu::TextureView,
}

/// The lit pass: multisampled colour (with MSAA) resolved into `color`.
pub(super) struct ShadePass {
    pipeline: Sided,
    /// The same for textured parts (`vs_textured` / `fs_textured`, bind group 2: the image),
    /// built when the first textured mesh comes ([`Self::ensure_textured`]), so that renderers
    /// of untextured heads never compile it.
    textured: Option<Sided>,
    textured_layout: wgpu::PipelineLayout,
    samples: u32,
    /// The shadow map and its comparison sampler (bind group 1).
    shadow_group: wgpu::BindGroup,
    /// Multisampled colour target resolved into `color` (None without MSAA).
    msaa_color: Option<wgpu::TextureView>,
    /// The single-sample sRGB image of the frame being drawn; copied to the readback buffer after
    /// each frame. (One target reused per frame rather than one array layer per frame: lavapipe
    /// 22.3 resolved MSAA into layer 0 whatever layer the resolve view named.)
    pub color: wgpu::Texture,
    color_view: wgpu::TextureView,
    /// Depth buffer (multisampled like the colour target).
    depth: wgpu::TextureView,
    clear: wgpu::Color,
}

/// The single-sample pass writing view depth into `image`.
pub(super) struct DepthPass {
    pipeline: Sided,
    pub image: wgpu::Texture,
    image_view: wgpu::TextureView,
    depth: wgpu::TextureView,
}

/// One posed frame's vertex data on the GPU, with the mesh's fixed part.
pub(super) struct FrameBuffers<'a> {
    pub topology: &'a Topology,
    pub positions: wgpu::BufferSlice<'a>,
    pub normals: wgpu::BufferSlice<'a>,
    pub creases: wgpu::BufferSlice<'a>,
}

impl ShadowPass {
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        globals: &wgpu::BindGroup,
        f: &FrameBuffers,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("facevo shadow map"),
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.map,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        pass.set_bind_group(0, globals, &[]);
        pass.set_vertex_buffer(0, f.positions);
        self.pipeline.draw_topology(&mut pass, f.topology);
    }
}

impl ShadePass {
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        globals: &wgpu::BindGroup,
        f: &FrameBuffers,
    ) {
        let (view, resolve_target, store) = match &self.msaa_color {
            Some(msaa) => (msaa, Some(&self.color_view), wgpu::StoreOp::Discard),
            None => (&self.color_view, None, wgpu::StoreOp::Store),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("facevo shade"),
            color_attachments: &[Some(cleared(view, resolve_target, self.clear, store))],
            depth_stencil_attachment: Some(depth_attachment(&self.depth)),
            ..Default::default()
        });
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, &self.shadow_group, &[]);
        pass.set_vertex_buffer(0, f.positions);
        pass.set_vertex_buffer(1, f.normals);
        pass.set_vertex_buffer(2, f.topology.albedo_gloss.slice(..));
        pass.set_vertex_buffer(3, f.creases);
        if let Some(uvs) = &f.topology.uvs {
            pass.set_vertex_buffer(4, uvs.slice(..));
        }
        let t = f.topology;
        pass.set_index_buffer(t.indices.slice(..), wgpu::IndexFormat::Uint32);
        for d in &t.draws {
            match (d.albedo, &self.textured) {
                (Some(slot), Some(textured)) => {
                    pass.set_pipeline(textured.get(d.culled));
                    pass.set_bind_group(2, &t.albedo_groups[slot], &[]);
                }
                _ => pass.set_pipeline(self.pipeline.get(d.culled)),
            }
            pass.draw_indexed(d.range.clone(), 0, 0..1);
        }
    }

    /// Builds the textured pipelines if they are not there yet.
    pub fn ensure_textured(&mut self, device: &wgpu::Device) {
        if self.textured.is_none() {
            self.textured = Some(Sided::new(
                device,
                PipelineSpec {
                    source: SHADE_WGSL,
                    layout: &self.textured_layout,
                    inputs: Inputs::Textured,
                    fragment: Some(COLOR_FORMAT),
                    samples: self.samples,
                },
            ));
        }
    }
}

impl DepthPass {
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        globals: &wgpu::BindGroup,
        f: &FrameBuffers,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("facevo view depth"),
            // 0 marks background: every visible surface lies beyond the near plane.
            color_attachments: &[Some(cleared(
                &self.image_view,
                None,
                wgpu::Color::TRANSPARENT,
                wgpu::StoreOp::Store,
            ))],
            depth_stencil_attachment: Some(depth_attachment(&self.depth)),
            ..Default::default()
        });
        pass.set_bind_group(0, globals, &[]);
        pass.set_vertex_buffer(0, f.positions);
        self.pipeline.draw_topology(&mut pass, f.topology);
    }
}

/// A colour attachment cleared to `clear` at the start of its pass.
fn cleared<'a>(
    view: &'a wgpu::TextureView,
    resolve_target: Option<&'a wgpu::TextureView>,
    clear: wgpu::Color,
    store: wgpu::StoreOp,
) -> wgpu::RenderPassColorAttachment<'a> {
    wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target,
        ops: wgpu::Operations {
            load: wgpu::LoadOp::Clear(clear),
            store,
        },
    }
}

fn depth_attachment(view: &wgpu::TextureView) -> wgpu::RenderPassDepthStencilAttachment<'_> {
    wgpu::RenderPassDepthStencilAttachment {
        view,
        depth_ops: Some(wgpu::Operations {
            load: wgpu::LoadOp::Clear(1.0),
            store: wgpu::StoreOp::Discard,
        }),
        stencil_ops: None,
    }
}

/// The vertex inputs of a pipeline, and its shader entry points.
#[derive(Clone, Copy, PartialEq)]
enum Inputs {
    /// Positions only (shadow and view-depth passes).
    Position,
    /// Positions, normals, albedo + gloss, creases (the lit pass).
    Lit,
    /// The lit pass's inputs and texture coordinates (textured parts).
    Textured,
}

impl Inputs {
    fn entry_points(self) -> (&'static str, &'static str) {
        match self {
            Inputs::Textured => ("vs_textured", "fs_textured"),
            _ => ("vs_main", "fs_main"),
        }
    }
}

fn vertex_layouts(inputs: Inputs) -> Vec<Option<wgpu::VertexBufferLayout<'static>>> {
    const POSITION: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![0 => Float32x3];
    const NORMAL: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![1 => Float32x3];
    const ALBEDO_GLOSS: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![2 => Float32x4];
    const CREASE: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![3 => Float32];
    const UV: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![4 => Float32x2];
    let layout = |stride: u64, attributes: &'static [wgpu::VertexAttribute]| {
        Some(wgpu::VertexBufferLayout {
            array_stride: stride,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes,
        })
    };
    let mut layouts = vec![layout(12, &POSITION)];
    if inputs != Inputs::Position {
        layouts.extend([
            layout(12, &NORMAL),
            layout(16, &ALBEDO_GLOSS),
            layout(4, &CREASE),
        ]);
    }
    if inputs == Inputs::Textured {
        layouts.push(layout(8, &UV));
    }
    layouts
}

fn texture(
    gpu: &Gpu,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    samples: u32,
    usage: wgpu::TextureUsages,
) -> (wgpu::Texture, wgpu::TextureView) {
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("facevo attachment"),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: samples,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    });
    let view = texture.create_view(&Default::default());
    (texture, view)
}

fn check_limits(gpu: &Gpu, s: &RenderSettings) -> Result<(), RenderError> {
    let max = gpu.device.limits().max_texture_dimension_2d;
    if s.width > max || s.height > max {
        return Err(RenderError::Settings {
            field: "size",
            value: format!("{}x{}", s.width, s.height),
            expected: format!("at most {max} pixels a side on this adapter"),
        });
    }
    let features = gpu.adapter.get_texture_format_features(COLOR_FORMAT);
    if !features.flags.sample_count_supported(s.msaa) {
        return Err(RenderError::Settings {
            field: "msaa",
            value: s.msaa.to_string(),
            expected: format!(
                "one of {:?} on this adapter",
                features.flags.supported_sample_counts()
            ),
        });
    }
    Ok(())
}

/// A pass's pipeline twice: culling back faces, for closed surfaces (whose back faces are always
/// hidden, so culling only saves work), and double sided, for open ones.
struct Sided {
    culled: wgpu::RenderPipeline,
    double_sided: wgpu::RenderPipeline,
}

impl Sided {
    fn new(device: &wgpu::Device, spec: PipelineSpec) -> Self {
        // One shader module for both: WGSL is parsed and validated once.
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("facevo shader"),
            source: wgpu::ShaderSource::Wgsl(spec.source.into()),
        });
        Sided {
            culled: pipeline(device, &module, &spec, Some(wgpu::Face::Back)),
            double_sided: pipeline(device, &module, &spec, None),
        }
    }

    fn get(&self, culled: bool) -> &wgpu::RenderPipeline {
        if culled {
            &self.culled
        } else {
            &self.double_sided
        }
    }

    /// Binds `topology`'s indices and draws its closed ranges culled, its open ones double sided
    /// (for passes that see only shape: images do not matter there).
    fn draw_topology(&self, pass: &mut wgpu::RenderPass<'_>, topology: &Topology) {
        pass.set_index_buffer(topology.indices.slice(..), wgpu::IndexFormat::Uint32);
        let mut current = None;
        for d in &topology.draws {
            if current != Some(d.culled) {
                pass.set_pipeline(self.get(d.culled));
                current = Some(d.culled);
            }
            pass.draw_indexed(d.range.clone(), 0, 0..1);
        }
    }
}

/// One pipeline: `fragment` is `Some((format, samples))` for a colour pass, `None` for the
/// depth-only shadow pass (which also gets a slope-scaled depth bias).
struct PipelineSpec<'a> {
    source: &'a str,
    layout: &'a wgpu::PipelineLayout,
    inputs: Inputs,
    fragment: Option<wgpu::TextureFormat>,
    samples: u32,
}

fn pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    spec: &PipelineSpec,
    cull_mode: Option<wgpu::Face>,
) -> wgpu::RenderPipeline {
    let (vertex_entry, fragment_entry) = spec.inputs.entry_points();
    let targets = spec.fragment.map(|format| {
        [Some(wgpu::ColorTargetState {
            format,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        })]
    });
    let bias = match spec.fragment {
        None => wgpu::DepthBiasState {
            constant: 2,
            slope_scale: 2.0,
            clamp: 0.0,
        },
        Some(_) => Default::default(),
    };
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("facevo pipeline"),
        layout: Some(spec.layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(vertex_entry),
            compilation_options: Default::default(),
            buffers: &vertex_layouts(spec.inputs),
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias,
        }),
        multisample: wgpu::MultisampleState {
            count: spec.samples,
            ..Default::default()
        },
        fragment: targets.as_ref().map(|targets| wgpu::FragmentState {
            module,
            entry_point: Some(fragment_entry),
            compilation_options: Default::default(),
            targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}

impl Pipelines {
    pub fn new(gpu: &Gpu, s: &RenderSettings) -> Result<Self, RenderError> {
        check_limits(gpu, s)?;
        let device = &gpu.device;
        let entry = |binding, visibility, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility,
            ty,
            count: None,
        };
        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("facevo globals"),
            entries: &[entry(
                0,
                wgpu::ShaderStages::VERTEX_FRAGMENT,
                wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
            )],
        });
        let shadow_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("facevo shadow map"),
            entries: &[
                entry(
                    0,
                    wgpu::ShaderStages::FRAGMENT,
                    wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                ),
                entry(
                    1,
                    wgpu::ShaderStages::FRAGMENT,
                    wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                ),
            ],
        });
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("facevo globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("facevo globals"),
            layout: &globals_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let map_size = if s.shadows { SHADOW_MAP_SIZE } else { 1 };
        let (_, shadow_map) = texture(
            gpu,
            (map_size, map_size),
            DEPTH_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("facevo shadow compare"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let shadow_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("facevo shadow map"),
            layout: &shadow_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&shadow_map),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&sampler),
                },
            ],
        });
        let layout = |groups: &[Option<&wgpu::BindGroupLayout>]| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("facevo"),
                bind_group_layouts: groups,
                immediate_size: 0,
            })
        };
        let lit_layout = layout(&[Some(&globals_layout), Some(&shadow_layout)]);
        let albedo = AlbedoCache::new(device);
        let textured_layout = layout(&[
            Some(&globals_layout),
            Some(&shadow_layout),
            Some(&albedo.layout),
        ]);
        let plain_layout = layout(&[Some(&globals_layout)]);
        let shade_pipeline = Sided::new(
            device,
            PipelineSpec {
                source: SHADE_WGSL,
                layout: &lit_layout,
                inputs: Inputs::Lit,
                fragment: Some(COLOR_FORMAT),
                samples: s.msaa,
            },
        );
        let size = (s.width, s.height);
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let readable = attachment | wgpu::TextureUsages::COPY_SRC;
        let depth = s.depth.then(|| {
            let pipeline = Sided::new(
                device,
                PipelineSpec {
                    source: DEPTH_WGSL,
                    layout: &plain_layout,
                    inputs: Inputs::Position,
                    fragment: Some(VIEW_DEPTH_FORMAT),
                    samples: 1,
                },
            );
            let (image, image_view) = texture(gpu, size, VIEW_DEPTH_FORMAT, 1, readable);
            DepthPass {
                pipeline,
                image,
                image_view,
                depth: texture(gpu, size, DEPTH_FORMAT, 1, attachment).1,
            }
        });
        let shadow = s.shadows.then(|| ShadowPass {
            pipeline: Sided::new(
                device,
                PipelineSpec {
                    source: SHADOW_WGSL,
                    layout: &plain_layout,
                    inputs: Inputs::Position,
                    fragment: None,
                    samples: 1,
                },
            ),
            map: shadow_map,
        });
        let [r, g, b] = [0, 1, 2].map(|i| srgb8_to_linear(s.background[i]) as f64);
        let (color, color_view) = texture(gpu, size, COLOR_FORMAT, 1, readable);
        let shade = ShadePass {
            pipeline: shade_pipeline,
            textured: None,
            textured_layout,
            samples: s.msaa,
            shadow_group,
            msaa_color: (s.msaa > 1)
                .then(|| texture(gpu, size, COLOR_FORMAT, s.msaa, attachment).1),
            color,
            color_view,
            depth: texture(gpu, size, DEPTH_FORMAT, s.msaa, attachment).1,
            clear: wgpu::Color {
                r,
                g,
                b,
                a: s.background[3] as f64 / 255.0,
            },
        };
        Ok(Pipelines {
            globals,
            globals_group,
            shadow,
            shade,
            depth,
            albedo,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn validate(name: &str, source: &str, entries: &[&str]) {
        let module = naga::front::wgsl::parse_str(source)
            .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
        for entry in entries {
            assert!(
                module.entry_points.iter().any(|e| e.name == *entry),
                "{name} lacks {entry}"
            );
        }
    }

    #[test]
    fn every_shader_parses_and_validates_without_a_gpu() {
        validate(
            "shade.wgsl",
            SHADE_WGSL,
            &["vs_main", "fs_main", "vs_textured", "fs_textured"],
        );
        validate("depth.wgsl", DEPTH_WGSL, &["vs_main", "fs_main"]);
        validate("shadow.wgsl", SHADOW_WGSL, &["vs_main"]);
    }
}

//! Shaders, pipelines, shared attachments and the light rig.
//!
//! Two pipelines: the lit pass (MSAA, resolved into an sRGB array layer per frame) and, when
//! depth is asked for, a single-sample pass writing view depth into an `R32Float` layer.

use super::camera::Camera;
use super::gpu::Gpu;
use super::{srgb_to_linear, RenderError, RenderSettings};
use glam::Vec3;

/// The lit pass shader (`shaders/shade.wgsl`).
pub(super) const SHADE_WGSL: &str = include_str!("../../shaders/shade.wgsl");
/// The view-depth shader (`shaders/depth.wgsl`).
pub(super) const DEPTH_WGSL: &str = include_str!("../../shaders/depth.wgsl");

const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const VIEW_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A light in the uniform block: direction toward the light and colour, `color[3]` = wrap.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct LightBlock {
    dir: [f32; 4],
    color: [f32; 4],
}

/// Mirrors `struct Globals` in both shaders (every member 16-byte aligned).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct Globals {
    view_proj: [[f32; 4]; 4],
    view: [[f32; 4]; 4],
    camera_pos: [f32; 4],
    key: LightBlock,
    fill: LightBlock,
    rim: LightBlock,
    sky: [f32; 4],
    ground: [f32; 4],
}

/// A studio light fixed to the camera, so a turning head is lit like a portrait: `dir` points from
/// the subject toward the light in view space (+x right, +y up, +z toward the camera).
struct StudioLight {
    dir: Vec3,
    color: [f32; 3],
    wrap: f32,
}

/// Key from the upper left (warm), fill from the right (cool, soft), rim from behind above.
/// Wrapped diffuse softens the terminator the way light scattering under skin does.
const KEY: StudioLight = StudioLight {
    dir: Vec3::new(-0.55, 0.55, 0.63),
    color: [1.5, 1.38, 1.25],
    wrap: 0.15,
};
const FILL: StudioLight = StudioLight {
    dir: Vec3::new(0.75, 0.05, 0.66),
    color: [0.14, 0.16, 0.21],
    wrap: 0.5,
};
const RIM: StudioLight = StudioLight {
    dir: Vec3::new(0.35, 0.45, -0.82),
    color: [0.75, 0.75, 0.8],
    wrap: 0.3,
};
const SKY: [f32; 4] = [0.06, 0.065, 0.08, 0.0];
const GROUND: [f32; 4] = [0.03, 0.026, 0.022, 0.0];

impl Globals {
    pub fn new(camera: &Camera, aspect: f32) -> Self {
        let view = camera.view();
        let to_world = view.inverse();
        let light = |l: &StudioLight| LightBlock {
            dir: to_world
                .transform_vector3(l.dir)
                .normalize()
                .extend(0.0)
                .into(),
            color: [l.color[0], l.color[1], l.color[2], l.wrap],
        };
        Globals {
            view_proj: (camera.projection(aspect) * view).to_cols_array_2d(),
            view: view.to_cols_array_2d(),
            camera_pos: camera.eye.extend(1.0).into(),
            key: light(&KEY),
            fill: light(&FILL),
            rim: light(&RIM),
            sky: SKY,
            ground: GROUND,
        }
    }
}

/// Everything that lives as long as the renderer.
pub(super) struct Pipelines {
    pub shade: wgpu::RenderPipeline,
    pub depth: Option<wgpu::RenderPipeline>,
    pub globals: wgpu::Buffer,
    pub bind_group: wgpu::BindGroup,
    /// Multisampled colour target resolved into `color` (None without MSAA).
    pub msaa_color: Option<wgpu::TextureView>,
    /// The single-sample sRGB image of the frame being drawn; copied to the readback buffer after
    /// each frame. (One target reused per frame rather than one array layer per frame: lavapipe
    /// 22.3 resolved MSAA into layer 0 whatever layer the resolve view named.)
    pub color: (wgpu::Texture, wgpu::TextureView),
    /// View-depth image of the frame being drawn, when depth is read back.
    pub view_depth: Option<(wgpu::Texture, wgpu::TextureView)>,
    /// Depth buffer of the lit pass (multisampled like it).
    pub shade_depth: wgpu::TextureView,
    /// Depth buffer of the view-depth pass (single sample).
    pub view_depth_depth: Option<wgpu::TextureView>,
    pub clear: wgpu::Color,
}

fn vertex_layouts(with_color: bool) -> Vec<Option<wgpu::VertexBufferLayout<'static>>> {
    const POSITION: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![0 => Float32x3];
    const NORMAL: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![1 => Float32x3];
    const ALBEDO_GLOSS: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![2 => Float32x4];
    let layout = |stride: u64, attributes: &'static [wgpu::VertexAttribute]| {
        Some(wgpu::VertexBufferLayout {
            array_stride: stride,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes,
        })
    };
    if with_color {
        vec![
            layout(12, &POSITION),
            layout(12, &NORMAL),
            layout(16, &ALBEDO_GLOSS),
        ]
    } else {
        vec![layout(12, &POSITION)]
    }
}

fn attachment(
    gpu: &Gpu,
    s: &RenderSettings,
    format: wgpu::TextureFormat,
    samples: u32,
) -> wgpu::TextureView {
    texture(
        gpu,
        s,
        format,
        samples,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
    )
    .1
}

fn texture(
    gpu: &Gpu,
    s: &RenderSettings,
    format: wgpu::TextureFormat,
    samples: u32,
    usage: wgpu::TextureUsages,
) -> (wgpu::Texture, wgpu::TextureView) {
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("facevo attachment"),
        size: wgpu::Extent3d {
            width: s.width,
            height: s.height,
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

impl Pipelines {
    pub fn new(gpu: &Gpu, s: &RenderSettings) -> Result<Self, RenderError> {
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
        let device = &gpu.device;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("facevo globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("facevo globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("facevo globals"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("facevo"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let make = |source: &str, with_color: bool, format, samples| {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("facevo shader"),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("facevo pipeline"),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &vertex_layouts(with_color),
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    // Open meshes (lids, mouth cavity) must show both sides.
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
                multisample: wgpu::MultisampleState {
                    count: samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let shade = make(SHADE_WGSL, true, COLOR_FORMAT, s.msaa);
        let depth = s
            .depth
            .then(|| make(DEPTH_WGSL, false, VIEW_DEPTH_FORMAT, 1));
        let readable = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
        let [r, g, b] = [0, 1, 2].map(|i| srgb_to_linear(s.background[i]) as f64);
        Ok(Pipelines {
            shade,
            depth,
            globals,
            bind_group,
            msaa_color: (s.msaa > 1).then(|| attachment(gpu, s, COLOR_FORMAT, s.msaa)),
            color: texture(gpu, s, COLOR_FORMAT, 1, readable),
            view_depth: s
                .depth
                .then(|| texture(gpu, s, VIEW_DEPTH_FORMAT, 1, readable)),
            shade_depth: attachment(gpu, s, DEPTH_FORMAT, s.msaa),
            view_depth_depth: s.depth.then(|| attachment(gpu, s, DEPTH_FORMAT, 1)),
            clear: wgpu::Color {
                r,
                g,
                b,
                a: s.background[3] as f64 / 255.0,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Mat4;

    fn validate(name: &str, source: &str) {
        let module = naga::front::wgsl::parse_str(source)
            .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
        for entry in ["vs_main", "fs_main"] {
            assert!(
                module.entry_points.iter().any(|e| e.name == entry),
                "{name} lacks {entry}"
            );
        }
    }

    #[test]
    fn every_shader_parses_and_validates_without_a_gpu() {
        validate("shade.wgsl", SHADE_WGSL);
        validate("depth.wgsl", DEPTH_WGSL);
    }

    #[test]
    fn uniform_block_matches_the_wgsl_struct_size() {
        // 2 mat4 (128) + camera (16) + 3 lights (96) + sky + ground (32).
        assert_eq!(std::mem::size_of::<Globals>(), 272);
        let g = Globals::new(&Camera::look_at(Vec3::Z * 5.0, Vec3::ZERO, 30.0), 1.0);
        let clip = Mat4::from_cols_array_2d(&g.view_proj) * Vec3::ZERO.extend(1.0);
        assert!((clip.x / clip.w).abs() < 1e-6);
        // The key light comes from the camera side, upper left.
        assert!(g.key.dir[2] > 0.0 && g.key.dir[1] > 0.0 && g.key.dir[0] < 0.0);
    }
}

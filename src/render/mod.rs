//! Offscreen rendering of posed meshes into RGBA frames, headless on wgpu's Vulkan
//! backend. By default it runs on Mesa's lavapipe (llvmpipe) so every machine renders the same
//! pixels; a real GPU is opt-in via [`AdapterChoice`].
//!
//! The renderer knows meshes and cameras, never genes. A caller uploads a mesh's topology once
//! per animation and streams posed vertex data ([`PosedFrame`]) through
//! [`Renderer::render_sequence`]; frames come back in order as [`Frame`]s. Several frames go to
//! the GPU per submission and two submissions are kept in flight, so the caller's posing (pulled
//! from its iterator) and encoding (of yielded frames) overlap GPU rendering and readback.
//!
//! All wgpu calls live in this module's files: wgpu renames its API between releases.

mod camera;
mod gpu;
mod lights;
mod lod;
mod mips;
mod pipeline;
mod readback;
mod stream;
mod topology;

pub use camera::{Camera, CameraHint};
pub use gpu::AdapterChoice;
pub use lod::{
    auto_triangles, simplify, Lod, Simplified, AUTO_MIN_SHARE, AUTO_PIXELS_PER_TRIANGLE,
    PREVIEW_MIN_SHARE, PREVIEW_PIXELS_PER_TRIANGLE,
};
pub use stream::FrameStream;

use crate::frame::Frame;
use crate::mesh::Mesh;
use glam::Vec3;

/// How frames are rendered; fixed for a [`Renderer`]'s life.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    /// MSAA sample count: 1 (off) or 4 (default). Measured costs are in `docs/render.md`.
    pub msaa: u32,
    /// Background as 8-bit sRGB RGBA, straight alpha. With alpha below 255, anti-aliased edge
    /// pixels carry a blend of the mesh colour and this RGB, so pick the RGB you will composite
    /// over.
    pub background: [u8; 4],
    pub adapter: AdapterChoice,
    /// Also read back per-pixel view depth into [`Frame::depth`] (one extra non-MSAA pass).
    pub depth: bool,
    /// Frames rendered per GPU submission, 1 to 64.
    pub frames_per_batch: u32,
    /// Shadows from the key light (lids on the eyes, nose on the cheek): one extra depth-only
    /// pass per frame into a 512² shadow map.
    pub shadows: bool,
    /// Mesh detail (`--lod`): the renderer draws the mesh it is given; callers that pose a rig
    /// simplify it first (`Rig::level_of_detail`).
    pub lod: Lod,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            width: 256,
            height: 256,
            msaa: 4,
            background: [232, 234, 238, 255],
            adapter: AdapterChoice::Cpu,
            depth: false,
            frames_per_batch: 8,
            shadows: true,
            lod: Lod::default(),
        }
    }
}

/// Per-frame vertex data of a posed mesh: the only data uploaded per frame. Both vectors have
/// one entry per vertex of the topology mesh given to [`Renderer::render_sequence`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PosedFrame {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    /// Fold depth per vertex, 0…1 (see [`Mesh::creases`]); empty for none.
    pub creases: Vec<f32>,
}

/// A posed mesh (e.g. from `pose::Animation::frames`) gives up its positions and normals
/// without copying.
impl From<Mesh> for PosedFrame {
    fn from(mesh: Mesh) -> Self {
        PosedFrame {
            positions: mesh.positions,
            normals: mesh.normals,
            creases: mesh.creases,
        }
    }
}

impl PosedFrame {
    /// The rest pose of `mesh` (its own positions and normals).
    pub fn of_mesh(mesh: &Mesh) -> Self {
        PosedFrame {
            positions: mesh.positions.clone(),
            normals: mesh.normals.clone(),
            creases: mesh.creases.clone(),
        }
    }
}

/// What an adapter choice may be (an empty name would match every adapter).
pub const ADAPTER_CHOICES: &str = "cpu, gpu, auto or a part of an adapter's name";

/// Errors of the render stage.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("{}", gpu::no_adapter_message(.wanted, .found))]
    NoAdapter {
        wanted: String,
        /// Adapters that were found, comma-separated, or "none".
        found: String,
    },
    #[error("cannot open Vulkan device {adapter}: {reason}")]
    Device { adapter: String, reason: String },
    #[error("invalid render setting {field} = {value}: expected {expected}")]
    Settings {
        field: &'static str,
        value: String,
        expected: String,
    },
    #[error("invalid camera: {0}")]
    Camera(String),
    #[error("invalid mesh: {0}")]
    Mesh(String),
    #[error("posed frame {frame}: {problem}")]
    PosedFrame { frame: usize, problem: String },
    #[error("GPU readback failed: {0}")]
    Readback(String),
}

/// An offscreen renderer: one GPU device, its pipelines and render targets.
pub struct Renderer {
    settings: RenderSettings,
    gpu: gpu::Gpu,
    pipelines: pipeline::Pipelines,
}

impl Renderer {
    /// Opens the adapter named by `settings.adapter` and builds pipelines and targets.
    pub fn new(settings: RenderSettings) -> Result<Self, RenderError> {
        check_settings(&settings)?;
        let gpu = gpu::Gpu::open(&settings.adapter)?;
        let pipelines = pipeline::Pipelines::new(&gpu, &settings)?;
        Ok(Renderer {
            settings,
            gpu,
            pipelines,
        })
    }

    /// The settings this renderer was made with.
    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// Adapter name and driver, e.g. `llvmpipe (LLVM 15.0.6, 256 bits) / Mesa 22.3.6`, for logs
    /// and golden-image file names.
    pub fn adapter_description(&self) -> String {
        self.gpu.description()
    }

    /// How many albedo images this renderer keeps on the GPU: each is uploaded once and freed
    /// at the next upload of a mesh after the last mesh holding it is dropped.
    pub fn albedo_images_held(&self) -> usize {
        self.pipelines.albedo.len()
    }

    /// Renders `frames` (posed positions and normals of `topology`) as seen by `camera`.
    ///
    /// `topology`'s indices, colours and gloss are uploaded once here; its positions are unused.
    /// Empty `colors` / `gloss` default to mid grey / 0.1. Frames come back in input order; the
    /// stream pulls the next batch from `frames` (running the caller's posing) before it waits
    /// for the GPU, so posing overlaps rendering. A posed frame whose vertex count differs from
    /// `topology` yields an error item.
    pub fn render_sequence<I>(
        &mut self,
        topology: &Mesh,
        camera: &Camera,
        frames: I,
    ) -> Result<FrameStream<'_, I::IntoIter>, RenderError>
    where
        I: IntoIterator<Item = PosedFrame>,
    {
        if let Some(problem) = camera.problem() {
            return Err(RenderError::Camera(problem));
        }
        FrameStream::new(self, topology, camera, frames.into_iter())
    }

    /// Renders `mesh` as it is (one frame).
    pub fn render_mesh(&mut self, mesh: &Mesh, camera: &Camera) -> Result<Frame, RenderError> {
        let mut stream = self.render_sequence(mesh, camera, [PosedFrame::of_mesh(mesh)])?;
        match stream.next() {
            Some(frame) => frame,
            None => Err(RenderError::Readback("no frame came back".into())),
        }
    }
}

fn check_settings(s: &RenderSettings) -> Result<(), RenderError> {
    let bad = |field, value: String, expected: &str| RenderError::Settings {
        field,
        value,
        expected: expected.into(),
    };
    if s.width == 0 || s.height == 0 {
        return Err(bad(
            "size",
            format!("{}x{}", s.width, s.height),
            "width and height ≥ 1",
        ));
    }
    if s.msaa != 1 && s.msaa != 4 {
        return Err(bad("msaa", s.msaa.to_string(), "1 or 4"));
    }
    // An empty name is a part of every adapter's name: it would pick whichever comes first.
    if matches!(&s.adapter, AdapterChoice::Name(n) if n.trim().is_empty()) {
        return Err(bad("adapter", s.adapter.to_string(), ADAPTER_CHOICES));
    }
    if s.frames_per_batch == 0 || s.frames_per_batch > 64 {
        return Err(bad(
            "frames_per_batch",
            s.frames_per_batch.to_string(),
            "1 to 64",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_outside_their_range_are_named() {
        let s = RenderSettings {
            msaa: 2,
            ..Default::default()
        };
        let e = check_settings(&s).unwrap_err().to_string();
        assert!(e.contains("msaa = 2"), "{e}");
        let s = RenderSettings {
            width: 0,
            ..Default::default()
        };
        assert!(check_settings(&s).unwrap_err().to_string().contains("size"));
        for name in ["", "  "] {
            let s = RenderSettings {
                adapter: AdapterChoice::Name(name.into()),
                ..Default::default()
            };
            let e = check_settings(&s).unwrap_err().to_string();
            assert!(e.contains("adapter") && e.contains("cpu, gpu, auto"), "{e}");
        }
        assert!(check_settings(&RenderSettings::default()).is_ok());
    }

    #[test]
    fn a_renderer_can_move_to_a_worker_thread() {
        fn assert_send<T: Send>() {}
        assert_send::<Renderer>();
    }
}

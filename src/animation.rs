//! Chromosome → rendered frames: the composition of pose and render that every frame consumer
//! (files, streams, sheets, a UI embedding facevo) shares.

use crate::frame::Frame;
use crate::genome::Chromosome;
use crate::pose::{PoseError, PoseTargets, Poser};
use crate::render::{Camera, PosedFrame, RenderError, RenderSettings, Renderer};
use crate::rig::Rig;
use crate::timeline::{AnimationSettings, Timeline};

/// Renders whole animations of one rig: a [`Renderer`], the rig's [`Poser`] and its camera.
///
/// ```no_run
/// use facevo::animation::AnimationRenderer;
/// use facevo::render::RenderSettings;
/// let rig = facevo::rig::Rig::default_head();
/// let mut renderer = AnimationRenderer::new(&rig, RenderSettings::default()).unwrap();
/// let c = facevo::genome::Chromosome::random(&mut facevo::rng::seeded(1));
/// let timing = facevo::timeline::AnimationSettings::default(); // frame cap 10, smoothstep, 20 fps
/// for frame in renderer.frames(&c, &timing).unwrap() {
///     let frame = frame.unwrap(); // RGBA8 sRGB, frame.width × frame.height
/// }
/// ```
pub struct AnimationRenderer {
    renderer: Renderer,
    poser: Poser,
    camera: Camera,
}

/// The triangle budget `settings.lod` gives `rig` at the settings' size; `None`: the full mesh.
pub fn lod_triangles(rig: &Rig, settings: &RenderSettings) -> Option<usize> {
    let camera = Camera::from_hint(&rig.camera);
    settings
        .lod
        .triangles(&rig.mesh, &camera, settings.width, settings.height)
}

/// Why an animation could not be rendered.
#[derive(Debug, thiserror::Error)]
pub enum AnimationError {
    #[error(transparent)]
    Pose(#[from] PoseError),
    #[error(transparent)]
    Render(#[from] RenderError),
}

impl AnimationRenderer {
    /// Opens the renderer and prepares the rig's deformation (once, SPEC §4).
    /// `settings.lod` picks the mesh: the rig is simplified first where it asks for fewer
    /// triangles, and posing then runs on the simplified rig.
    pub fn new(rig: &Rig, settings: RenderSettings) -> Result<Self, AnimationError> {
        let camera = Camera::from_hint(&rig.camera);
        let poser = match lod_triangles(rig, &settings) {
            Some(n) => Poser::new(&rig.level_of_detail(n))?,
            None => Poser::new(rig)?,
        };
        let renderer = Renderer::new(settings)?;
        Ok(AnimationRenderer {
            renderer,
            poser,
            camera,
        })
    }

    /// Triangles of the mesh this renderer draws (the LOD's when simplified).
    pub fn triangle_count(&self) -> usize {
        self.poser.rest_mesh().triangle_count()
    }

    /// `n` renderers (at least one) for parallel GPU workers of [`run_batch`](super::run_batch),
    /// opened side by side: each prepares its own deformation and device.
    pub fn open_many(
        rig: &Rig,
        settings: &RenderSettings,
        n: usize,
    ) -> Result<Vec<Self>, AnimationError> {
        std::thread::scope(|s| {
            let opening: Vec<_> = (0..n.max(1))
                .map(|_| s.spawn(|| AnimationRenderer::new(rig, settings.clone())))
                .collect();
            opening
                .into_iter()
                .map(|h| h.join().expect("opening a renderer does not panic"))
                .collect()
        })
    }

    /// Adapter and driver that render, e.g. `llvmpipe (LLVM 15.0.6, 256 bits) / Mesa …`.
    pub fn adapter_description(&self) -> String {
        self.renderer.adapter_description()
    }

    pub fn settings(&self) -> &RenderSettings {
        self.renderer.settings()
    }

    /// Frames in the animation of `chromosome` (SPEC §3: `1 + T₁ + T₂`): the timeline alone
    /// decides it, so nothing is posed.
    pub fn frame_count(&self, chromosome: &Chromosome, settings: &AnimationSettings) -> u32 {
        Timeline::new(&chromosome.decode(), settings).frame_count()
    }

    /// The frames of `chromosome`'s animation, in order. Posing runs lazily inside the
    /// renderer's pipeline, so it overlaps the GPU work.
    ///
    /// Frames whose pose equals the previous frame's (every part holding: P1-s, P2-s, or done
    /// early, SPEC §3) are not rendered again: the previous image is repeated, which gives the
    /// same pixels for no render cost.
    pub fn frames<'a>(
        &'a mut self,
        chromosome: &Chromosome,
        settings: &AnimationSettings,
    ) -> Result<impl Iterator<Item = Result<Frame, RenderError>> + 'a, AnimationError> {
        let animation = self.poser.animate(&chromosome.decode(), settings);
        // repeats[k]: how many frames the k-th distinct pose lasts.
        let mut distinct: Vec<PoseTargets> = Vec::new();
        let mut repeats: Vec<usize> = Vec::new();
        for t in (0..animation.frame_count()).map(|f| animation.targets(f)) {
            if distinct.last() == Some(&t) {
                *repeats.last_mut().expect("a pose before") += 1;
            } else {
                distinct.push(t);
                repeats.push(1);
            }
        }
        let poser = &self.poser;
        let mut mesh = poser.rest_mesh().clone();
        let posed = distinct.into_iter().map(move |t| {
            poser.pose_into(&t, &mut mesh);
            PosedFrame::of_mesh(&mesh)
        });
        let rendered = self
            .renderer
            .render_sequence(poser.rest_mesh(), &self.camera, posed)?;
        Ok(rendered.zip(repeats).flat_map(|(frame, n)| {
            let copies: Vec<Result<Frame, RenderError>> = match frame {
                Ok(f) => std::iter::repeat_n(f, n).map(Ok).collect(),
                Err(e) => vec![Err(e)],
            };
            copies
        }))
    }

    /// All frames of `chromosome`'s animation, or the first error.
    pub fn render(
        &mut self,
        chromosome: &Chromosome,
        settings: &AnimationSettings,
    ) -> Result<Vec<Frame>, AnimationError> {
        Ok(self
            .frames(chromosome, settings)?
            .collect::<Result<Vec<_>, _>>()?)
    }
}

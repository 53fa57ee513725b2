//! One validated batch request: parsed options go in once, and the renderers, the manifest's
//! settings record and every individual's hash all come out of the same value, so what is
//! hashed is what is rendered.

use super::outputs::Formats;
use super::{rig_hash, RenderSettingsRecord, Shard};
use crate::animation::{AnimationError, AnimationRenderer};
use crate::render::RenderSettings;
use crate::rig::Rig;
use crate::timeline::{AnimationSettings, AnimationSettingsError};
use std::path::{Path, PathBuf};

/// What to render into a directory and how: the settings that shape the pixels (validated) and
/// the run's own knobs (`force`, `shard`, `jobs`), which do not.
#[derive(Clone, Debug)]
pub struct BatchRequest {
    out_dir: PathBuf,
    formats: Formats,
    animation: AnimationSettings,
    render: RenderSettings,
    rig_label: String,
    rig_hash: String,
    /// Re-render even outputs whose manifest hash is current, and replace a manifest made with
    /// other settings that lists outputs this run does not render (they are left in place, no
    /// longer recorded).
    pub force: bool,
    pub shard: Option<Shard>,
    /// Encoder threads (the GPU workers run on threads of their own); default: all cores.
    pub jobs: usize,
    /// Names (or ids) whose writing fails on purpose, for crash-safety tests.
    pub inject_failures: Vec<String>,
}

impl BatchRequest {
    /// Validates the animation settings for `formats` (GIFs play at most 50 frames per second)
    /// and records the rig's hash. Depth is rendered exactly when EXR is written.
    pub fn new(
        out_dir: &Path,
        formats: Formats,
        animation: AnimationSettings,
        mut render: RenderSettings,
        rig: &Rig,
        rig_label: &str,
    ) -> Result<Self, AnimationSettingsError> {
        animation.validate(formats.gif)?;
        render.depth = formats.exr;
        Ok(BatchRequest {
            out_dir: out_dir.to_path_buf(),
            formats,
            animation,
            render,
            rig_label: rig_label.to_string(),
            rig_hash: rig_hash(rig),
            force: false,
            shard: None,
            jobs: std::thread::available_parallelism().map_or(1, |n| n.get()),
            inject_failures: Vec::new(),
        })
    }

    pub fn out_dir(&self) -> &Path {
        &self.out_dir
    }

    pub fn formats(&self) -> Formats {
        self.formats
    }

    pub fn animation(&self) -> &AnimationSettings {
        &self.animation
    }

    pub fn render_settings(&self) -> &RenderSettings {
        &self.render
    }

    /// `n` renderers (at least one) of `rig` with the request's render settings: the GPU
    /// workers of [`run_batch`](super::run_batch).
    pub fn open_renderers(
        &self,
        rig: &Rig,
        n: usize,
    ) -> Result<Vec<AnimationRenderer>, AnimationError> {
        AnimationRenderer::open_many(rig, &self.render, n)
    }

    /// The settings as the manifest records them (and as every hash covers them), for the
    /// adapter that renders.
    pub fn record(&self, adapter: &str) -> RenderSettingsRecord {
        RenderSettingsRecord {
            width: self.render.width,
            height: self.render.height,
            frame_cap: self.animation.frame_cap,
            easing: self.animation.easing.name().into(),
            fps: self.animation.fps,
            msaa: self.render.msaa,
            shadows: self.render.shadows,
            lod: self.render.lod.to_string(),
            background: crate::frame::rgba_hex(self.render.background),
            formats: self.formats.names(),
            rig: self.rig_label.clone(),
            rig_hash: self.rig_hash.clone(),
            adapter: adapter.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_record_is_the_request() {
        let rig = Rig::default_head();
        let animation = AnimationSettings {
            frame_cap: 7,
            fps: 12,
            ..Default::default()
        };
        let render = RenderSettings {
            width: 64,
            height: 48,
            background: [1, 2, 3, 128],
            ..RenderSettings::default()
        };
        let formats = Formats::parse("gif,exr").unwrap();
        let req = BatchRequest::new(
            Path::new("out"),
            formats,
            animation,
            render.clone(),
            &rig,
            "default",
        )
        .unwrap();
        assert!(req.render_settings().depth, "EXR needs depth");
        let r = req.record("lavapipe");
        assert_eq!((r.width, r.height, r.frame_cap, r.fps), (64, 48, 7, 12));
        assert_eq!(r.background, "#01020380");
        assert_eq!(r.formats, ["gif", "exr"]);
        assert_eq!(
            (r.rig.as_str(), r.adapter.as_str()),
            ("default", "lavapipe")
        );
        assert_eq!(r.rig_hash, rig_hash(&rig));
        let too_fast = AnimationSettings {
            fps: 60,
            ..animation
        };
        let e = BatchRequest::new(Path::new("o"), formats, too_fast, render, &rig, "default");
        assert!(e.is_err(), "GIFs play at most 50 frames per second");
    }
}

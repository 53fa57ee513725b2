//! Rendering a session's generation with the batch renderer: GIFs, manifest and a labelled
//! contact sheet in `generations/gen-NNN/render/`.

use super::{Session, SessionError};
use crate::batch::{
    contact_sheet, default_gpu_workers, plan, run_batch, BatchRequest, Formats, Manifest, Progress,
    Summary,
};
use crate::encode::{decode_gif, gif_bytes, GifOptions};
use crate::render::{AdapterChoice, RenderSettings};
use crate::rig::Rig;

/// Columns of a generation's contact sheet.
pub const SHEET_COLUMNS: u32 = 5;

fn render_err(e: impl std::fmt::Display) -> SessionError {
    SessionError::Render(e.to_string())
}

impl Session {
    /// The session's rig: the default head, or its `render.rig` (relative to the session).
    pub fn rig(&self) -> Result<(Rig, String), SessionError> {
        let stored = self.settings.render.rig.as_ref();
        let path = stored.map(|p| self.dir.join(p));
        let (rig, label) = Rig::load_or_default(path.as_deref()).map_err(render_err)?;
        // The label is the path as stored, not as joined to the session directory.
        Ok((rig, stored.cloned().unwrap_or(label)))
    }

    /// Whether generation `g` has every GIF of its manifest on disk and its sheet.
    pub fn is_rendered(&self, g: usize) -> Result<bool, SessionError> {
        let dir = self.render_dir(g);
        let Some(m) = Manifest::read(&dir.join("manifest.json")).map_err(render_err)? else {
            return Ok(false);
        };
        let ids = self.population_ids(g)?;
        Ok(dir.join("sheet.gif").is_file()
            && ids.iter().all(|id| {
                m.get(id)
                    .is_some_and(|e| crate::batch::outputs_present(&dir, &e.outputs))
            }))
    }

    /// Renders generation `g` (resuming: up-to-date GIFs are kept) with `jobs` encoder threads,
    /// then its contact sheet.
    pub fn render_generation(
        &self,
        g: usize,
        adapter: AdapterChoice,
        jobs: usize,
        progress: &mut dyn Progress,
    ) -> Result<Summary, SessionError> {
        let r = &self.settings.render;
        let (rig, rig_label) = self.rig()?;
        let settings = RenderSettings {
            width: r.width,
            height: r.height,
            adapter,
            ..RenderSettings::default()
        };
        let dir = self.render_dir(g);
        let gif = Formats::parse("gif").expect("gif");
        let mut request = BatchRequest::new(&dir, gif, r.animation(), settings, &rig, &rig_label)
            .map_err(render_err)?;
        request.jobs = jobs;
        let mut renderers = request
            .open_renderers(&rig, default_gpu_workers())
            .map_err(render_err)?;
        let jobs = plan(&[self.population_path(g)]).map_err(render_err)?;
        let summary = run_batch(&jobs, &mut renderers, &request, progress).map_err(render_err)?;
        if let Some((name, e)) = summary.failed.first() {
            return Err(SessionError::Render(format!("{name}: {e}")));
        }
        let mut cells = Vec::new();
        for job in &jobs {
            let path = dir.join(format!("{}.gif", job.name));
            let bytes = std::fs::read(&path).map_err(|source| SessionError::Io {
                path: path.display().to_string(),
                source,
            })?;
            cells.push((
                job.id.clone(),
                decode_gif(&bytes).map_err(render_err)?.frames,
            ));
        }
        let background = request.render_settings().background;
        let sheet = contact_sheet(&cells, SHEET_COLUMNS, background);
        let options = GifOptions {
            fps: r.fps as f32,
            matte: background,
        };
        let bytes = gif_bytes(&sheet, &options).map_err(render_err)?;
        let path = dir.join("sheet.gif");
        crate::fsutil::write_atomic(&path, &bytes).map_err(|source| SessionError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Ok(summary)
    }
}

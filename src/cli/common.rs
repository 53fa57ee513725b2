//! Options shared by every command that renders (render, sheet, stream, session).

use anyhow::Context;
use facevo::batch::{rig_hash, AnimationRenderer, RenderSettingsRecord};
use facevo::render::{AdapterChoice, RenderSettings};
use facevo::rig::Rig;
use facevo::timeline::Easing;
use std::path::PathBuf;

/// How animations look and are timed.
#[derive(clap::Args, Clone, Debug)]
pub struct RenderOpts {
    /// Image size: `W` (square) or `WxH`.
    #[arg(long, default_value = "256", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Frames per process F (SPEC §3).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub frame_cap: u32,
    /// Frames per second: 1 to 50 for GIFs (their delays are whole hundredths of a second),
    /// up to 240 for PNG/EXR sequences and streams.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=240))]
    pub fps: u32,
    /// Easing of moves.
    #[arg(long, default_value = "smoothstep")]
    pub easing: Easing,
    /// MSAA samples: 1 (off) or 4.
    #[arg(long, default_value_t = 4, value_parser = parse_msaa)]
    pub msaa: u32,
    /// Mesh detail: `auto` (simplified for small outputs, from the head's size on screen),
    /// `full`, or a triangle count N (at least 500).
    #[arg(long, default_value = "auto")]
    pub lod: facevo::render::Lod,
    /// Background colour, `#rrggbb` or `#rrggbbaa` (sRGB).
    #[arg(long, default_value = "#e8eaee", value_parser = parse_colour)]
    pub background: [u8; 4],
    /// Vulkan adapter: `cpu` (lavapipe, reproducible; default), `gpu`, `auto`, or a name substring.
    #[arg(long, default_value = "cpu")]
    pub adapter: String,
    /// Head rig (`*.rig.json`); default: the embedded head.
    #[arg(long)]
    pub rig: Option<PathBuf>,
}

/// The most individuals or users one command makes (`random -n`, `users --count`): each is a
/// line of about 3 KB, so the largest file is about 300 MB.
pub const MAX_COUNT: usize = 100_000;

/// A count of individuals or users: 1 to [`MAX_COUNT`].
pub fn parse_count(s: &str) -> Result<usize, String> {
    match s.parse::<u64>() {
        Ok(n) if (1..=MAX_COUNT as u64).contains(&n) => Ok(n as usize),
        _ => Err(format!(
            "{s:?}: expected a whole number from 1 to {MAX_COUNT}"
        )),
    }
}

/// A parser for a whole number in `lo..=hi` whose error says so (a count with no upper bound
/// aborted with an allocation failure).
pub fn count_in(
    lo: usize,
    hi: usize,
) -> impl Fn(&str) -> Result<usize, String> + Clone + Send + Sync + 'static {
    move |s: &str| match s.parse::<u64>() {
        Ok(n) if (lo as u64..=hi as u64).contains(&n) => Ok(n as usize),
        _ => Err(format!("{s:?}: expected a whole number from {lo} to {hi}")),
    }
}

pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("bad size {s:?}: expected W or WxH with 16..=4096, e.g. 256 or 320x240");
    let (w, h) = match s.split_once(['x', 'X']) {
        Some((w, h)) => (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?),
        None => {
            let w = s.parse().map_err(|_| bad())?;
            (w, w)
        }
    };
    if !(16..=4096).contains(&w) || !(16..=4096).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

pub fn parse_msaa(s: &str) -> Result<u32, String> {
    match s {
        "1" => Ok(1),
        "4" => Ok(4),
        _ => Err(format!("{s:?}: expected 1 (off) or 4")),
    }
}

pub fn parse_colour(s: &str) -> Result<[u8; 4], String> {
    let bad = || format!("bad colour {s:?}: expected #rrggbb or #rrggbbaa");
    let hex = s.strip_prefix('#').ok_or_else(bad)?;
    if hex.len() != 6 && hex.len() != 8 {
        return Err(bad());
    }
    let byte =
        |i: usize| u8::from_str_radix(hex.get(i..i + 2).ok_or_else(bad)?, 16).map_err(|_| bad());
    Ok([
        byte(0)?,
        byte(2)?,
        byte(4)?,
        if hex.len() == 8 { byte(6)? } else { 255 },
    ])
}

/// A loaded rig with the label and hash the manifest records.
pub struct LoadedRig {
    pub rig: Rig,
    pub label: String,
    pub hash: String,
}

/// The fastest GIF: delays are whole hundredths of a second, and players treat less than two
/// as slow, so 50 frames per second.
pub const MAX_GIF_FPS: u32 = 50;

/// Ends the process like clap does for a bad option (message on stderr, exit code 2).
pub fn usage_error(message: String) -> ! {
    clap::Error::raw(
        clap::error::ErrorKind::ValueValidation,
        format!("{message}\n"),
    )
    .exit()
}

impl RenderOpts {
    /// `--fps` above [`MAX_GIF_FPS`] is a usage error for commands that write GIFs.
    pub fn check_gif_fps(&self) {
        if self.fps > MAX_GIF_FPS {
            usage_error(format!(
                "invalid value '{}' for '--fps <FPS>': GIFs play at most {MAX_GIF_FPS} frames per second (expected 1..={MAX_GIF_FPS}; PNG/EXR and streams allow up to 240)",
                self.fps
            ));
        }
    }

    /// The rig named by `--rig`, or the embedded default head.
    pub fn load_rig(&self) -> anyhow::Result<LoadedRig> {
        let (rig, label) = match &self.rig {
            Some(p) => (Rig::load(p)?, p.display().to_string()),
            None => (Rig::default_head(), "default".to_string()),
        };
        let hash = rig_hash(&rig);
        Ok(LoadedRig { rig, label, hash })
    }

    /// Renderer settings (with depth when EXR is written).
    pub fn render_settings(&self, depth: bool) -> RenderSettings {
        let adapter: AdapterChoice = self.adapter.parse().expect("infallible");
        RenderSettings {
            width: self.size.0,
            height: self.size.1,
            msaa: self.msaa,
            background: self.background,
            adapter,
            depth,
            lod: self.lod,
            ..RenderSettings::default()
        }
    }

    /// Opens `n` renderers for `rig` (parallel GPU workers of a batch).
    pub fn studios(
        &self,
        rig: &LoadedRig,
        depth: bool,
        n: usize,
    ) -> anyhow::Result<Vec<AnimationRenderer>> {
        AnimationRenderer::open_many(&rig.rig, &self.render_settings(depth), n)
            .with_context(|| format!("cannot set up rendering of rig {}", rig.label))
    }

    /// Opens the renderer for `rig`.
    pub fn studio(&self, rig: &LoadedRig, depth: bool) -> anyhow::Result<AnimationRenderer> {
        AnimationRenderer::new(&rig.rig, self.render_settings(depth))
            .with_context(|| format!("cannot set up rendering of rig {}", rig.label))
    }

    /// The settings as the manifest records them.
    pub fn record(
        &self,
        rig: &LoadedRig,
        formats: Vec<String>,
        adapter: String,
    ) -> RenderSettingsRecord {
        let settings = self.render_settings(false);
        RenderSettingsRecord::new(
            &settings,
            self.frame_cap,
            self.easing,
            self.fps,
            formats,
            &rig.label,
            &rig.hash,
            &adapter,
        )
    }
}

/// The built-in demo population: the designed individuals of `assets/demo.json`.
pub fn demo_population() -> Vec<facevo::population::Individual> {
    facevo::iga::archetypes::demo_designs()
        .into_iter()
        .map(|a| facevo::population::Individual::new(a.name, a.chromosome))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn option_parsers() {
        assert_eq!(parse_size("256"), Ok((256, 256)));
        assert_eq!(parse_size("320x240"), Ok((320, 240)));
        assert!(parse_size("8").is_err() && parse_size("axb").is_err());
        assert_eq!(parse_colour("#ff8000"), Ok([255, 128, 0, 255]));
        assert_eq!(parse_colour("#ff800080"), Ok([255, 128, 0, 128]));
        assert!(parse_colour("ff8000").is_err() && parse_colour("#ff80").is_err());
    }
}

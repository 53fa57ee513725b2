//! Golden-image harness shared by the GPU integration tests.
//!
//! A golden is `golden/<area>/<case>.png`. A case renders a [`Scene`], checks the image is not
//! blank or uniform, and compares it with its golden by mean FLIP (nv-flip, a perceptual
//! metric); the threshold is stated at the call site. On failure the actual image, the FLIP
//! error map and an expected | error | actual sheet go to `target/golden-diff/<area>/`, named
//! with the adapter, and the message prints their paths.
//!
//! Bless: `FACEVO_BLESS=all` (or `1`), or a comma list of case names (`banded-sphere` or
//! `render/banded-sphere`) or areas (`face`), writes the goldens and then *fails* the case, so a
//! blessing run can never pass by accident. A missing golden is an error.
//!
//! No Vulkan adapter: under `CI=true` the case fails (install `mesa-vulkan-drivers`); elsewhere it
//! prints a loud skip notice and returns.

#![allow(dead_code)] // each test binary uses its own subset

pub mod cli;
pub mod scenes;
pub mod synthetic_rig;

#[allow(unused_imports)] // not every test binary uses the rig
pub use synthetic_rig::*;

use facevo::encode::png_bytes;
use facevo::frame::Frame;
use facevo::mesh::Mesh;
use facevo::render::{Camera, RenderError, RenderSettings, Renderer};
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// What a golden case renders.
pub struct Scene {
    pub mesh: Mesh,
    pub camera: Camera,
    pub settings: RenderSettings,
}

/// Declares one `#[test]` per golden case of an area. The case name is the test name with `_`
/// written as `-`. Adding a case is one line:
///
/// ```ignore
/// golden_cases! { "render";
///     banded_sphere => scenes::banded_sphere_scene(), max_mean_flip 0.01;
/// }
/// ```
#[macro_export]
macro_rules! golden_cases {
    ($area:literal; $($case:ident => $scene:expr, max_mean_flip $threshold:expr;)*) => {
        $(
            #[test]
            fn $case() {
                $crate::common::run_case($area, stringify!($case), || $scene, $threshold);
            }
        )*
    };
}

/// Like [`golden_cases!`] for cases that render their own frame (a posed face at some frame of
/// an animation, a decoded GIF frame): the expression yields `Option<(Frame, adapter)>`, `None`
/// when [`renderer`] (or a caller's equivalent) skipped for want of an adapter.
///
/// ```ignore
/// golden_frame_cases! { "face";
///     smile => render_face(&smile_genes(), 12), max_mean_flip 0.01;
/// }
/// ```
#[macro_export]
macro_rules! golden_frame_cases {
    ($area:literal; $($case:ident => $frame:expr, max_mean_flip $threshold:expr;)*) => {
        $(
            #[test]
            fn $case() {
                let rendered: Option<(facevo::frame::Frame, String)> = $frame;
                if let Some((frame, adapter)) = rendered {
                    $crate::common::compare($area, &stringify!($case).replace('_', "-"), &frame, &adapter)
                        .assert_mean_flip_below($threshold);
                }
            }
        )*
    };
}

/// A renderer, or `None` (after a loud notice) when there is no Vulkan adapter outside CI.
pub fn renderer(settings: RenderSettings) -> Option<Renderer> {
    match Renderer::new(settings) {
        Ok(r) => Some(r),
        Err(e @ RenderError::NoAdapter { .. }) => {
            if std::env::var("CI").is_ok_and(|v| v == "true") {
                panic!(
                    "CI=true and no Vulkan adapter: install mesa-vulkan-drivers (lavapipe) and \
                     check with `vulkaninfo --summary`: {e}"
                );
            }
            eprintln!(
                "\n!!!!!!!! SKIPPED GPU TEST: no Vulkan adapter. Install mesa-vulkan-drivers \
                 (lavapipe) to run it. {e}\n"
            );
            None
        }
        Err(e) => panic!("renderer set-up failed: {e}"),
    }
}

/// Renders `scene` and compares it with `golden/<area>/<case>.png`.
pub fn run_case(area: &str, case: &str, scene: impl FnOnce() -> Scene, max_mean_flip: f32) {
    let scene = scene();
    let Some(mut r) = renderer(scene.settings) else {
        return;
    };
    let frame = r
        .render_mesh(&scene.mesh, &scene.camera)
        .unwrap_or_else(|e| panic!("{area}/{case}: render failed: {e}"));
    compare(
        area,
        &case.replace('_', "-"),
        &frame,
        &r.adapter_description(),
    )
    .assert_mean_flip_below(max_mean_flip);
}

/// The outcome of a golden comparison; call [`Comparison::assert_mean_flip_below`].
#[must_use = "a comparison checks nothing until assert_mean_flip_below is called"]
pub struct Comparison {
    name: String,
    diff_dir: PathBuf,
    adapter_slug: String,
    expected: Vec<u8>,
    actual: Vec<u8>,
    width: u32,
    height: u32,
    error_rgb: Vec<u8>,
    pub mean_flip: f32,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rgb(frame: &Frame) -> Vec<u8> {
    frame
        .rgba
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect()
}

/// Whether `FACEVO_BLESS` asks to (re)write this case.
fn bless_requested(area: &str, case: &str) -> bool {
    let Ok(v) = std::env::var("FACEVO_BLESS") else {
        return false;
    };
    let names: HashSet<String> = v.split(',').map(|s| s.trim().replace('_', "-")).collect();
    ["all", "1", area, case, &format!("{area}/{case}")]
        .iter()
        .any(|n| names.contains(*n))
}

/// Fails unless the frame has some structure: at least 8 distinct colours, and at least 2 % of
/// its pixels differ from the top-left (background) pixel.
pub fn assert_not_blank(name: &str, frame: &Frame) {
    let px: Vec<[u8; 4]> = frame
        .rgba
        .chunks_exact(4)
        .map(|p| [p[0], p[1], p[2], p[3]])
        .collect();
    let distinct: HashSet<[u8; 4]> = px.iter().copied().collect();
    let covered = px.iter().filter(|&&p| p != px[0]).count() as f64 / px.len() as f64;
    assert!(
        distinct.len() >= 8 && covered >= 0.02,
        "{name}: image is blank or uniform ({} colours, {:.1} % differ from the background)",
        distinct.len(),
        covered * 100.0
    );
}

fn write(path: &Path, frame: &Frame) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, png_bytes(frame).unwrap())
        .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
}

fn golden_path(area: &str, case: &str) -> PathBuf {
    root().join("golden").join(area).join(format!("{case}.png"))
}

/// Writes `frame` as `golden/<area>/<case>.png` if `FACEVO_BLESS` asks for this case, and says
/// whether it did. For a case that checks several goldens: bless them all, then fail once.
pub fn bless_if_requested(area: &str, case: &str, frame: &Frame) -> bool {
    let requested = bless_requested(area, case);
    if requested {
        write(&golden_path(area, case), frame);
    }
    requested
}

/// Mean FLIP between two RGBA8 images of the same size (alpha ignored).
pub fn mean_flip(width: u32, height: u32, a: &[u8], b: &[u8]) -> f32 {
    let rgb = |x: &[u8]| -> Vec<u8> { x.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect() };
    let error = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(width, height, &rgb(a)),
        nv_flip::FlipImageRgb8::with_data(width, height, &rgb(b)),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    nv_flip::FlipPool::from_image(&error).mean()
}

/// Channel differences up to this many 8-bit levels are rounding, not a change: llvmpipe's
/// JIT rounds differently on different CPUs (the same Mesa and LLVM on an AMD EPYC and an
/// Intel Xeon give 2.5 % of a face's pixels one or two levels apart, mean FLIP 0.0014, which a
/// 0.001 threshold would fail). Such channels count as equal; anything further is compared by
/// FLIP in full.
pub const NOISE_LEVELS: u8 = 2;

/// Sets each channel of `actual` within [`NOISE_LEVELS`] of `expected` to the expected value.
pub fn snap_within_noise(expected: &[u8], actual: &mut [u8]) {
    for (a, e) in actual.iter_mut().zip(expected) {
        if a.abs_diff(*e) <= NOISE_LEVELS {
            *a = *e;
        }
    }
}

/// Checks `frame` against `golden/<area>/<case>.png`; blesses it when asked.
pub fn compare(area: &str, case: &str, frame: &Frame, adapter: &str) -> Comparison {
    let name = format!("{area}/{case}");
    assert_not_blank(&name, frame);
    let golden = golden_path(area, case);
    if bless_if_requested(area, case, frame) {
        panic!(
            "{name}: blessed {} on {adapter}; FACEVO_BLESS fails the run on purpose, rerun \
             without it to check",
            golden.display()
        );
    }
    compare_with_golden(area, case, frame, adapter)
}

/// Like [`compare`] but never blesses: for checking a frame against *another* case's golden
/// (a test that proves a threshold can fail must not overwrite that golden under
/// `FACEVO_BLESS=all`).
pub fn compare_with_golden(area: &str, case: &str, frame: &Frame, adapter: &str) -> Comparison {
    let name = format!("{area}/{case}");
    let golden = golden_path(area, case);
    let expected = image::open(&golden).unwrap_or_else(|e| {
        panic!(
            "{name}: missing or unreadable golden {} ({e}); create it with FACEVO_BLESS={case}",
            golden.display()
        )
    });
    let expected = expected.to_rgb8();
    assert_eq!(
        expected.dimensions(),
        (frame.width, frame.height),
        "{name}: golden size differs from the render"
    );
    let (expected, mut actual) = (expected.into_raw(), rgb(frame));
    snap_within_noise(&expected, &mut actual);
    let error = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(frame.width, frame.height, &expected),
        nv_flip::FlipImageRgb8::with_data(frame.width, frame.height, &actual),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let mean_flip = nv_flip::FlipPool::from_image(&error).mean();
    let error_rgb = error.apply_color_lut(&nv_flip::magma_lut()).to_vec();
    let adapter_slug: String = adapter
        .to_lowercase()
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect::<String>()
        .split('-')
        .filter(|s| !s.is_empty())
        .take(6)
        .collect::<Vec<_>>()
        .join("-");
    Comparison {
        diff_dir: root().join("target").join("golden-diff").join(area),
        name,
        adapter_slug,
        expected,
        actual,
        width: frame.width,
        height: frame.height,
        error_rgb,
        mean_flip,
    }
}

impl Comparison {
    /// Passes when the mean FLIP error is below `threshold`; otherwise writes the diff images
    /// and fails naming them.
    pub fn assert_mean_flip_below(self, threshold: f32) {
        let case = self.name.rsplit('/').next().unwrap().to_string();
        // Joined by hand: `with_extension` would replace the adapter slug, not append.
        let paths = ["actual", "flip", "sheet"].map(|k| {
            self.diff_dir
                .join(format!("{case}.{}.{k}.png", self.adapter_slug))
        });
        if self.mean_flip < threshold {
            for p in &paths {
                let _ = std::fs::remove_file(p);
            }
            return;
        }
        let to_frame = |rgb: &[u8], width: u32| Frame {
            width,
            height: self.height,
            rgba: rgb
                .chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect(),
            depth: None,
        };
        let w = self.width as usize;
        let mut sheet = Vec::with_capacity(w * 9 * self.height as usize);
        for y in 0..self.height as usize {
            for img in [&self.expected, &self.error_rgb, &self.actual] {
                sheet.extend_from_slice(&img[3 * y * w..3 * (y + 1) * w]);
            }
        }
        write(&paths[0], &to_frame(&self.actual, self.width));
        write(&paths[1], &to_frame(&self.error_rgb, self.width));
        write(&paths[2], &to_frame(&sheet, 3 * self.width));
        panic!(
            "{}: mean FLIP {:.5} ≥ {threshold}\n  actual: {}\n  FLIP error map: {}\n  \
             expected | error | actual: {}\n  if the change is intended: FACEVO_BLESS={case}",
            self.name,
            self.mean_flip,
            paths[0].display(),
            paths[1].display(),
            paths[2].display()
        );
    }
}

/// The embedded default head and its poser, built once per test binary.
pub fn default_head() -> &'static (facevo::rig::Rig, facevo::pose::Poser) {
    static HEAD: std::sync::OnceLock<(facevo::rig::Rig, facevo::pose::Poser)> =
        std::sync::OnceLock::new();
    HEAD.get_or_init(|| {
        let rig = facevo::rig::Rig::default_head();
        let poser = facevo::pose::Poser::new(&rig).expect("the default head poses");
        (rig, poser)
    })
}

/// The first random chromosome (seeds 0, 1, … below `seeds`) whose three-second smoothstep
/// animation on `poser` passes `wanted`: a seeded search, so a test never depends on luck.
/// Panics naming `what` when none does.
pub fn chromosome_where(
    poser: &facevo::pose::Poser,
    seeds: u64,
    what: &str,
    wanted: impl Fn(&facevo::pose::Animation) -> bool,
) -> facevo::genome::Chromosome {
    use facevo::timeline::{AnimationSettings, Easing};
    for seed in 0..seeds {
        let c = facevo::genome::Chromosome::random(&mut facevo::rng::seeded(seed));
        let anim = poser.animate(
            &c.decode(),
            &AnimationSettings::timing(3, Easing::Smoothstep),
        );
        if wanted(&anim) {
            return c;
        }
    }
    panic!("no seed below {seeds} {what}");
}

/// Asserts that an error message names every one of `parts`.
pub fn assert_names(message: &str, parts: &[&str]) {
    for p in parts {
        assert!(message.contains(p), "{p:?} not in:\n{message}");
    }
}
pub mod study;

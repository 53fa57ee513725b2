//! The default head through the real pipeline: the DFFD poser and the GPU renderer, neutral
//! and three expressions, side by side at 256×256.
//!
//! `cargo run --example head_render -- [OUT.png]` (default `target/head-render.png`).

use facevo::pose::{PoseTargets, Poser};
use facevo::render::{Camera, RenderSettings, Renderer};
use facevo::rig::Rig;

fn main() -> anyhow::Result<()> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "target/head-render.png".into());
    let rig = Rig::default_head();
    let poser = Poser::new(&rig)?;
    let neutral = PoseTargets::neutral();
    let mut surprise = neutral;
    for k in [0, 1, 2, 3, 4, 5] {
        surprise.key_points[k][1] = 1.0;
    }
    surprise.key_points[9][1] = -1.0;
    surprise.eyes = [facevo::genome::EyeTarget {
        closure: -1.0,
        ..Default::default()
    }; 2];
    let mut smile = neutral;
    smile.key_points[6] = [0.6, 1.0, 0.0];
    smile.key_points[7] = [-0.6, 1.0, 0.0];
    smile.key_points[9][1] = -0.3;
    smile.eyes = [facevo::genome::EyeTarget {
        closure: 0.35,
        ..Default::default()
    }; 2];
    let mut frown = neutral;
    frown.key_points[0] = [-1.0, -0.8, 0.0];
    frown.key_points[3] = [1.0, -0.8, 0.0];
    frown.key_points[2][1] = 0.3;
    frown.key_points[5][1] = 0.3;
    frown.key_points[6][1] = -1.0;
    frown.key_points[7][1] = -1.0;
    frown.eyes[0].closure = 1.0;
    frown.head = [0.0, 1.0, 0.3];
    let mut renderer = Renderer::new(RenderSettings::default())?;
    let camera = Camera::from_hint(&rig.camera);
    let poses = [neutral, surprise, smile, frown];
    let mut sheet = image::RgbaImage::new(256 * poses.len() as u32, 256);
    for (i, t) in poses.iter().enumerate() {
        let frame = renderer.render_mesh(&poser.pose(t), &camera)?;
        let img = image::RgbaImage::from_raw(frame.width, frame.height, frame.rgba)
            .ok_or_else(|| anyhow::anyhow!("frame size"))?;
        image::imageops::overlay(&mut sheet, &img, 256 * i as i64, 0);
    }
    sheet.save(&out)?;
    println!("wrote {out} ({})", renderer.adapter_description());
    Ok(())
}

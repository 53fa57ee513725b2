//! The contact sheet of the README and docs/head.md: the default head neutral, the six basic
//! emotions of `render --demo` at their peak (expression 1 of each design, fully reached), and
//! the neutral face turned three-quarters, each labelled.
//!
//! ```text
//! cargo run --release --example emotion_sheet -- docs/emotions.png [--size 512] [--rig R.rig.json]
//! ```
//! `--all` adds the four non-prototypical designs on a third row.

use anyhow::{bail, Context, Result};
use facevo::batch::contact_sheet;
use facevo::encode::png_bytes;
use facevo::iga::archetypes::demo_designs;
use facevo::pose::{PoseTargets, Poser};
use facevo::render::{Camera, RenderSettings, Renderer};
use facevo::rig::Rig;

const BASIC: [&str; 6] = ["happy", "sad", "surprised", "angry", "afraid", "disgusted"];

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let (mut out, mut size, mut rig_path, mut all) = (None, 512u32, None, false);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--size" => size = args.next().context("--size N")?.parse()?,
            "--rig" => rig_path = Some(args.next().context("--rig FILE")?),
            "--all" => all = true,
            _ if out.is_none() => out = Some(a),
            _ => bail!("usage: emotion_sheet OUT.png [--size N] [--rig FILE] [--all]"),
        }
    }
    let out = out.context("usage: emotion_sheet OUT.png [--size N] [--rig FILE] [--all]")?;
    let rig = match &rig_path {
        Some(p) => Rig::load(p.as_ref())?,
        None => Rig::default_head(),
    };
    let poser = Poser::new(&rig)?;
    let designs = demo_designs();
    let mut poses: Vec<(String, PoseTargets)> = vec![("neutral".into(), PoseTargets::neutral())];
    let wanted: Vec<&str> = designs
        .iter()
        .map(|d| d.name.as_str())
        .filter(|n| all || BASIC.contains(n))
        .collect();
    for name in wanted {
        let d = designs
            .iter()
            .find(|d| d.name == name)
            .context(name.to_string())?;
        let e = &d.chromosome.decode().expressions[0];
        poses.push((name.to_string(), PoseTargets::of_expression(e)));
    }
    let mut turned = PoseTargets::neutral();
    turned.head = [0.0, 1.0, 0.0];
    poses.insert(7, ("neutral, turned".into(), turned));
    let mut renderer = Renderer::new(RenderSettings {
        width: size,
        height: size,
        ..RenderSettings::default()
    })?;
    let camera = Camera::from_hint(&rig.camera);
    let mut cells = Vec::new();
    for (label, t) in &poses {
        cells.push((
            label.clone(),
            vec![renderer.render_mesh(&poser.pose(t), &camera)?],
        ));
    }
    let sheet = contact_sheet(&cells, 4, [255; 4]).remove(0);
    std::fs::write(&out, png_bytes(&sheet)?).with_context(|| format!("cannot write {out}"))?;
    println!("wrote {out} ({})", renderer.adapter_description());
    Ok(())
}

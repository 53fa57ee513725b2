//! Renders an OBJ turntable to a looping GIF: the render and encode stages end to end.
//!
//! ```text
//! cargo run --release --example render_mesh -- model.obj turntable.gif [FRAMES] [SIZE] [ADAPTER]
//! ```
//! FRAMES defaults to 36 (10° a frame), SIZE to 256, ADAPTER to `cpu` (lavapipe); also `auto`,
//! `gpu` or a name substring. Colours come from OBJ vertex colours (sRGB), else MTL diffuse
//! colours, else a skin tone; objects named `eye…` or `lip…` are glossy; vertex normals are
//! computed when the OBJ has none.

use anyhow::{bail, Context, Result};
use facevo::encode::{gif_bytes, GifOptions};
use facevo::mesh::{compute_normals, Mesh};
use facevo::render::{Camera, PosedFrame, RenderSettings, Renderer};
use glam::{Quat, Vec3};
use std::time::Instant;

/// Linear albedo for meshes without materials: a light skin tone.
const DEFAULT_ALBEDO: [f32; 3] = [0.62, 0.42, 0.33];

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn load(path: &str) -> Result<Mesh> {
    let (models, materials) = tobj::load_obj(path, &tobj::GPU_LOAD_OPTIONS)
        .with_context(|| format!("cannot load OBJ {path}"))?;
    let materials = materials.unwrap_or_default();
    let mut mesh = Mesh::default();
    for model in &models {
        let m = &model.mesh;
        let base = mesh.positions.len() as u32;
        let albedo = m
            .material_id
            .and_then(|i| materials.get(i))
            .and_then(|mat| mat.diffuse)
            .map(|d| d.map(srgb_to_linear))
            .unwrap_or(DEFAULT_ALBEDO);
        // Wet parts shine: objects named eye… or lip… get a high gloss.
        let name = model.name.to_lowercase();
        let gloss = if name.starts_with("eye") || name.starts_with("lip") {
            0.9
        } else {
            0.15
        };
        let positions: Vec<Vec3> = m
            .positions
            .chunks_exact(3)
            .map(|p| Vec3::new(p[0], p[1], p[2]))
            .collect();
        let mut normals: Vec<Vec3> = m
            .normals
            .chunks_exact(3)
            .map(|n| Vec3::new(n[0], n[1], n[2]).normalize_or(Vec3::Z))
            .collect();
        if normals.len() != positions.len() {
            compute_normals(&positions, &m.indices, &mut normals);
        }
        if m.vertex_color.len() == m.positions.len() {
            // OBJ vertex colours are sRGB.
            let colors = m.vertex_color.chunks_exact(3);
            mesh.colors
                .extend(colors.map(|c| [c[0], c[1], c[2]].map(srgb_to_linear)));
        } else {
            mesh.colors
                .extend(std::iter::repeat_n(albedo, positions.len()));
        }
        mesh.gloss
            .extend(std::iter::repeat_n(gloss, positions.len()));
        mesh.positions.extend(positions);
        mesh.normals.extend(normals);
        mesh.indices.extend(m.indices.iter().map(|i| i + base));
    }
    if mesh.indices.is_empty() {
        bail!("{path} has no triangles");
    }
    Ok(mesh)
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [input, output, rest @ ..] = args.as_slice() else {
        bail!("usage: render_mesh MODEL.obj OUT.gif [FRAMES=36] [SIZE=256] [ADAPTER=cpu]");
    };
    let number = |i: usize, default: u32, name: &str| -> Result<u32> {
        rest.get(i).map_or(Ok(default), |s| {
            s.parse()
                .with_context(|| format!("{name} must be a positive integer, got {s:?}"))
        })
    };
    let frames = number(0, 36, "FRAMES")?.max(1);
    let size = number(1, 256, "SIZE")?;
    let adapter = rest.get(2).map_or("cpu", |s| s.as_str()).parse()?;

    let mesh = load(input)?;
    let (min, max) = mesh.bounds().context("empty mesh")?;
    let center = (min + max) * 0.5;
    let camera = Camera::framing(min, max, 30.0);
    let mut renderer = Renderer::new(RenderSettings {
        width: size,
        height: size,
        adapter,
        ..Default::default()
    })?;
    eprintln!(
        "{}: {} triangles on {}",
        input,
        mesh.triangle_count(),
        renderer.adapter_description()
    );

    // Posing happens lazily, batch by batch, while the GPU renders the previous batch.
    let turntable = (0..frames).map(|k| {
        let q = Quat::from_rotation_y(std::f32::consts::TAU * k as f32 / frames as f32);
        PosedFrame {
            positions: mesh
                .positions
                .iter()
                .map(|&p| center + q * (p - center))
                .collect(),
            normals: mesh.normals.iter().map(|&n| q * n).collect(),
            creases: Vec::new(),
        }
    });
    let start = Instant::now();
    let rendered = renderer
        .render_sequence(&mesh, &camera, turntable)?
        .collect::<Result<Vec<_>, _>>()?;
    let render_time = start.elapsed();
    let gif = gif_bytes(&rendered, &GifOptions::default())?;
    std::fs::write(output, &gif).with_context(|| format!("cannot write {output}"))?;
    eprintln!(
        "{} frames {size}x{size} in {:.0} ms ({:.1} ms/frame), GIF {} bytes ({:.0} bytes/frame) → {}",
        frames,
        render_time.as_secs_f64() * 1e3,
        render_time.as_secs_f64() * 1e3 / frames as f64,
        gif.len(),
        gif.len() as f64 / frames as f64,
        output
    );
    Ok(())
}

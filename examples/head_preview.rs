//! CPU preview of the default head: a small z-buffer rasteriser (Lambert + ambient + a touch of
//! specular, per-vertex colour) writing front and three-quarter views, neutral and crudely posed,
//! at 256×256 and 128×128, so the head can be judged without the GPU renderer.
//!
//! `cargo run --example head_preview -- [OUT.png] [--generate]` (default `target/head-preview.png`;
//! `--generate` rebuilds the head from code instead of loading the embedded assets).

use facevo::mesh::Mesh;
use facevo::rig::Rig;
use glam::{Mat3, Vec3};

const SIZE: usize = 256;
const SUPERSAMPLE: usize = 2;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = args
        .iter()
        .find(|a| !a.starts_with("--"))
        .cloned()
        .unwrap_or_else(|| "target/head-preview.png".into());
    let rig = if args.iter().any(|a| a == "--generate") {
        let assets = facevo::head::build();
        Rig::from_sources(
            &assets.rig_json,
            assets.obj.as_bytes(),
            "head.rig.json",
            "head.obj",
        )?
    } else {
        Rig::default_head()
    };
    // Brows up, left lid closed, mouth open (gene 28 = −1): the real DFFD poser when asked,
    // else a crude Gaussian stand-in that uses only the rig.
    let posed = if args.iter().any(|a| a == "--poser") {
        let poser = facevo::pose::Poser::new(&rig)?;
        let mut t = facevo::pose::PoseTargets::neutral();
        t.key_points[1][1] = 1.0;
        t.key_points[4][1] = 1.0;
        t.key_points[9][1] = -1.0;
        t.eyes[0].closure = 1.0;
        let mut m = poser.pose(&t);
        m.recompute_normals();
        m
    } else {
        crude_pose(&rig)
    };
    let views = [
        render(&rig.mesh, 0.0, 0.0, SIZE),
        render(&rig.mesh, 35f32.to_radians(), 0.0, SIZE),
        render(&posed, 0.0, 0.0, SIZE),
        render(&posed, 35f32.to_radians(), 0.0, SIZE),
        upscale(&render(&rig.mesh, 0.0, 0.0, SIZE / 2)),
        upscale(&render(&rig.mesh, 90f32.to_radians(), 0.0, SIZE / 2)),
    ];
    let mut sheet = image::RgbImage::new((SIZE * 3) as u32, (SIZE * 2) as u32);
    for (i, v) in views.iter().enumerate() {
        let order = [0usize, 1, 4, 2, 3, 5];
        let slot = order.iter().position(|&o| o == i).unwrap_or(i);
        let (ox, oy) = ((slot % 3) * SIZE, (slot / 3) * SIZE);
        for y in 0..SIZE {
            for x in 0..SIZE {
                sheet.put_pixel(
                    (ox + x) as u32,
                    (oy + y) as u32,
                    image::Rgb(v[y * SIZE + x]),
                );
            }
        }
    }
    sheet.save(&out)?;
    if let Ok(zoom) = std::env::var("ZOOM") {
        // Close-up for inspection: ZOOM=x,y,z,distance (posed if POSED is set).
        let mesh = if std::env::var("POSED").is_ok() {
            &posed
        } else {
            &rig.mesh
        };
        let big = render_at(mesh, 0.0, 0.0, 512, parse_zoom(&zoom)?);
        let mut img = image::RgbImage::new(512, 512);
        for (i, px) in big.iter().enumerate() {
            img.put_pixel((i % 512) as u32, (i / 512) as u32, image::Rgb(*px));
        }
        img.save("target/head-zoom.png")?;
    }
    println!("wrote {out}");
    Ok(())
}

/// Brows raised, left lid closed, mouth opened: moves by the rig's own data, crudely (a
/// Gaussian falloff around each key point times the mask instead of the DFFD).
fn crude_pose(rig: &Rig) -> Mesh {
    let mut mesh = rig.mesh.clone();
    let kp = &rig.key_points;
    let moves = [
        (kp[1].position, Vec3::new(0.0, kp[1].limits.y, 0.0), 14.0),
        (kp[4].position, Vec3::new(0.0, kp[4].limits.y, 0.0), 14.0),
        (kp[9].position, Vec3::new(0.0, -kp[9].limits.y, 0.0), 9.0),
    ];
    let rest = mesh.positions.clone();
    for (i, p) in mesh.positions.iter_mut().enumerate() {
        let mut d = Vec3::ZERO;
        for &(at, by, radius) in &moves {
            let r2 = ((rest[i] - at) * Vec3::new(1.0, 1.0, 0.0)).length_squared();
            // The lower lip pull stays below the slit so the lips separate.
            if by.y < 0.0 && rest[i].y > at.y + 1.5 {
                continue;
            }
            d += by * (-r2 / (2.0 * radius * radius)).exp();
        }
        *p += d * rig.mask[i];
    }
    // Close the left lid by its lid weights (SPEC §5).
    let eye = &rig.eyes[0];
    let angle = eye.lid_angles_deg[2].to_radians();
    for (i, p) in mesh.positions.iter_mut().enumerate() {
        let w = eye.lid_weights[i];
        if w > 0.0 {
            let rot = Mat3::from_rotation_x(angle * w);
            *p = eye.center + rot * (*p - eye.center);
        }
    }
    mesh.recompute_normals();
    mesh
}

type Image = Vec<[u8; 3]>;

fn parse_zoom(v: &str) -> anyhow::Result<(Vec3, f32)> {
    let f: Vec<f32> = v.split(',').map(str::parse).collect::<Result<_, _>>()?;
    anyhow::ensure!(f.len() == 4, "ZOOM=x,y,z,distance");
    Ok((Vec3::new(f[0], f[1], f[2]), f[3]))
}

/// Renders `mesh` turned by `yaw` (about y) and `pitch`, framed like the rig's camera hint.
fn render(mesh: &Mesh, yaw: f32, pitch: f32, size: usize) -> Image {
    render_at(mesh, yaw, pitch, size, (Vec3::new(0.0, -8.0, 0.0), 620.0))
}

/// Renders with a perspective camera (30° vertical field) looking down −z at `view.0` from
/// `view.1` away.
fn render_at(mesh: &Mesh, yaw: f32, pitch: f32, size: usize, view: (Vec3, f32)) -> Image {
    let s = size * SUPERSAMPLE;
    let rot = Mat3::from_rotation_x(pitch) * Mat3::from_rotation_y(yaw);
    let (target, distance) = view;
    let focal = (s as f32 * 0.5) / (15f32.to_radians()).tan();
    let project = |p: Vec3| {
        let v = rot * (p - target);
        let z = distance - v.z;
        Vec3::new(
            s as f32 * 0.5 + focal * v.x / z,
            s as f32 * 0.5 - focal * v.y / z,
            z,
        )
    };
    let screen: Vec<Vec3> = mesh.positions.iter().map(|&p| project(p)).collect();
    let normals: Vec<Vec3> = mesh.normals.iter().map(|&n| rot * n).collect();
    let mut depth = vec![f32::INFINITY; s * s];
    let mut color = vec![Vec3::splat(0.09); s * s];
    let light = Vec3::new(-0.45, 0.55, 0.70).normalize();
    let fill = Vec3::new(0.6, -0.1, 0.5).normalize();
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0] as usize, t[1] as usize, t[2] as usize];
        let (pa, pb, pc) = (screen[a], screen[b], screen[c]);
        let area = (pb.x - pa.x) * (pc.y - pa.y) - (pb.y - pa.y) * (pc.x - pa.x);
        if area >= 0.0 {
            continue; // back face (screen y points down)
        }
        let x0 = pa.x.min(pb.x).min(pc.x).floor().max(0.0) as usize;
        let x1 = (pa.x.max(pb.x).max(pc.x).ceil() as usize).min(s - 1);
        let y0 = pa.y.min(pb.y).min(pc.y).floor().max(0.0) as usize;
        let y1 = (pa.y.max(pb.y).max(pc.y).ceil() as usize).min(s - 1);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                let w0 = ((pb.x - px) * (pc.y - py) - (pb.y - py) * (pc.x - px)) / area;
                let w1 = ((pc.x - px) * (pa.y - py) - (pc.y - py) * (pa.x - px)) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                let z = w0 * pa.z + w1 * pb.z + w2 * pc.z;
                let i = y * s + x;
                if z >= depth[i] {
                    continue;
                }
                depth[i] = z;
                let n = (normals[a] * w0 + normals[b] * w1 + normals[c] * w2).normalize_or_zero();
                let albedo = Vec3::from(mesh.colors[a]) * w0
                    + Vec3::from(mesh.colors[b]) * w1
                    + Vec3::from(mesh.colors[c]) * w2;
                let gloss = mesh.gloss[a] * w0 + mesh.gloss[b] * w1 + mesh.gloss[c] * w2;
                let diffuse = 0.85 * n.dot(light).max(0.0) + 0.25 * n.dot(fill).max(0.0) + 0.18;
                let half = (light + Vec3::Z).normalize();
                let spec = gloss * 0.5 * n.dot(half).max(0.0).powf(40.0);
                color[i] = albedo * diffuse + Vec3::splat(spec);
            }
        }
    }
    let mut out = vec![[0u8; 3]; size * size];
    for y in 0..size {
        for x in 0..size {
            let mut sum = Vec3::ZERO;
            for dy in 0..SUPERSAMPLE {
                for dx in 0..SUPERSAMPLE {
                    sum += color[(y * SUPERSAMPLE + dy) * s + x * SUPERSAMPLE + dx];
                }
            }
            let c = sum / (SUPERSAMPLE * SUPERSAMPLE) as f32;
            out[y * size + x] = c
                .to_array()
                .map(|v| (linear_to_srgb(v) * 255.0).round() as u8);
        }
    }
    out
}

fn upscale(small: &Image) -> Image {
    let half = SIZE / 2;
    let mut out = vec![[0u8; 3]; SIZE * SIZE];
    for y in 0..SIZE {
        for x in 0..SIZE {
            out[y * SIZE + x] = small[(y / 2) * half + x / 2];
        }
    }
    out
}

fn linear_to_srgb(v: f32) -> f32 {
    let v = v.clamp(0.0, 1.0);
    if v <= 0.003_130_8 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

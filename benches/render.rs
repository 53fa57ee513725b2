//! Render and GIF costs on the configured adapter (default lavapipe): ms/frame at 256×256 for a
//! ~20k-triangle mesh with and without MSAA and for several frames per submission, the gain from
//! overlapping CPU posing with the GPU, and GIF bytes per frame.
//!
//! `cargo bench --bench render` (add `--profile dev` to skip a release build of every
//! dependency). Prints a table, then one JSON line.

#[path = "../tests/common/scenes.rs"]
mod scenes;

use facevo::encode::{gif_bytes, GifOptions};
use facevo::frame::Frame;
use facevo::mesh::{compute_normals, Mesh};
use facevo::render::{Camera, PosedFrame, RenderSettings, Renderer};
use glam::{Quat, Vec3};
use std::time::Instant;

const FRAMES: usize = 48;

/// A nod of `mesh` for frame `k`, like a head pitch: a rigid rotation (cheap posing) that moves
/// every band of the sphere, so most pixels change.
fn turn(mesh: &Mesh, k: usize) -> PosedFrame {
    let q = Quat::from_rotation_x(k as f32 * 0.01);
    PosedFrame {
        positions: mesh.positions.iter().map(|&p| q * p).collect(),
        normals: mesh.normals.iter().map(|&n| q * n).collect(),
        creases: Vec::new(),
    }
}

/// A local deformation for frame `k` — a bump that grows and moves on the front, like a mouth
/// or brow — with normals recomputed, as the real poser does.
fn bump(mesh: &Mesh, k: usize) -> PosedFrame {
    let t = k as f32 / FRAMES as f32;
    let centre = Vec3::new(0.3 * (t * 6.0).sin(), -0.2 + 0.3 * t, 1.0).normalize();
    let positions: Vec<Vec3> = mesh
        .positions
        .iter()
        .map(|&p| {
            let d = p.distance(centre);
            p * (1.0 + 0.15 * (t * 3.0).sin().abs() * (-d * d / 0.03).exp())
        })
        .collect();
    let mut normals = Vec::new();
    compute_normals(&positions, &mesh.indices, &mut normals);
    PosedFrame {
        positions,
        normals,
        creases: Vec::new(),
    }
}

/// [`bump`] computed eight times: posing as costly as a DFFD pass over a dense head.
fn heavy_bump(mesh: &Mesh, k: usize) -> PosedFrame {
    for _ in 0..7 {
        std::hint::black_box(bump(mesh, k));
    }
    bump(mesh, k)
}

fn renderer(msaa: u32, frames_per_batch: u32, shadows: bool) -> Renderer {
    Renderer::new(RenderSettings {
        msaa,
        frames_per_batch,
        shadows,
        ..Default::default()
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

/// CPU time of this process, all threads (lavapipe rasterises on its own threads), in ms, from
/// `/proc/self/stat` (utime + stime, at the kernel's usual 100 ticks per second). On a shared
/// machine it measures our work, where wall time also measures everyone else's.
fn cpu_ms() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // After the parenthesised command name come fields 3…; utime is field 14, stime 15.
    let rest = stat.rsplit(')').next().unwrap_or("");
    let fields: Vec<f64> = rest
        .split_whitespace()
        .map(|f| f.parse().unwrap_or(0.0))
        .collect();
    match (fields.get(11), fields.get(12)) {
        (Some(u), Some(s)) => (u + s) * 10.0,
        _ => f64::NAN,
    }
}

/// (wall, CPU) milliseconds per frame rendering pre-posed frames (posing excluded): the best
/// of three runs, since the build machine is shared and slower runs measure other work.
fn ms_per_frame(
    r: &mut Renderer,
    mesh: &Mesh,
    camera: &Camera,
    posed: &[PosedFrame],
) -> (f64, f64) {
    // Warm-up: pipeline compilation in llvmpipe happens on first use.
    r.render_mesh(mesh, camera).unwrap();
    let mut run = || {
        let (start, cpu) = (Instant::now(), cpu_ms());
        let mut n = 0;
        for frame in r
            .render_sequence(mesh, camera, posed.iter().cloned())
            .unwrap()
        {
            std::hint::black_box(frame.unwrap());
            n += 1;
        }
        let n = n as f64;
        (
            start.elapsed().as_secs_f64() * 1e3 / n,
            (cpu_ms() - cpu) / n,
        )
    };
    let runs: Vec<(f64, f64)> = (0..3).map(|_| run()).collect();
    let best = |k: fn(&(f64, f64)) -> f64| runs.iter().map(k).fold(f64::INFINITY, f64::min);
    (best(|r| r.0), best(|r| r.1))
}

/// A posing function: mesh and frame index to posed vertices.
type Pose = fn(&Mesh, usize) -> PosedFrame;

fn render_all(r: &mut Renderer, mesh: &Mesh, camera: &Camera, pose: Pose) -> Vec<Frame> {
    r.render_sequence(mesh, camera, (0..FRAMES).map(|k| pose(mesh, k)))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap()
}

fn main() {
    let mesh = scenes::twenty_k_triangles();
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 3.4), Vec3::ZERO, 40.0);
    let posed: Vec<PosedFrame> = (0..FRAMES).map(|k| turn(&mesh, k)).collect();
    let mut r = renderer(4, 8, true);
    println!(
        "render bench: {} triangles, 256x256, {FRAMES} frames, {}",
        mesh.triangle_count(),
        r.adapter_description()
    );
    let mut json = Vec::new();

    println!("{:<34} {:>10} {:>10}", "case", "wall ms", "CPU ms");
    let cases = [
        (4, 1, true),
        (4, 4, true),
        (4, 8, true),
        (4, 16, true),
        (4, 8, false),
        (1, 1, true),
        (1, 8, true),
        (1, 8, false),
    ];
    for (msaa, batch, shadows) in cases {
        let mut r = renderer(msaa, batch, shadows);
        let (ms, cpu) = ms_per_frame(&mut r, &mesh, &camera, &posed[..24]);
        let shadow = if shadows { "" } else { "_noshadow" };
        let name = format!("msaa{msaa}_batch{batch}{shadow}");
        println!("{:<34} {:>10.2} {:>10.2}", name, ms, cpu);
        json.push(format!("\"{name}_ms\":{ms:.3}"));
        json.push(format!("\"{name}_cpu_ms\":{cpu:.3}"));
    }

    // Overlap: posing inside the stream's iterator runs while the GPU renders the previous
    // batch, versus posing a frame and waiting for its render, one at a time.
    let mut bumped = Vec::new();
    let poses: [(&str, Pose); 2] = [("bump", bump), ("heavy_bump", heavy_bump)];
    for (name, pose) in poses {
        let start = Instant::now();
        let vertices: usize = (0..FRAMES).map(|k| pose(&mesh, k).positions.len()).sum();
        assert!(vertices > 0);
        let pose_ms = start.elapsed().as_secs_f64() * 1e3 / FRAMES as f64;
        let start = Instant::now();
        for k in 0..FRAMES {
            let single = r
                .render_sequence(&mesh, &camera, [pose(&mesh, k)])
                .unwrap()
                .next();
            single.unwrap().unwrap();
        }
        let serial_ms = start.elapsed().as_secs_f64() * 1e3 / FRAMES as f64;
        let start = Instant::now();
        bumped = render_all(&mut r, &mesh, &camera, pose);
        let pipelined_ms = start.elapsed().as_secs_f64() * 1e3 / FRAMES as f64;
        println!("{:<34} {:>10.2}", format!("{name}: posing alone"), pose_ms);
        println!(
            "{:<34} {:>10.2}",
            format!("{name}: pose, render, wait"),
            serial_ms
        );
        println!(
            "{:<34} {:>10.2}",
            format!("{name}: pipelined, batch 8"),
            pipelined_ms
        );
        json.push(format!("\"{name}_pose_ms\":{pose_ms:.3}"));
        json.push(format!("\"{name}_serial_ms\":{serial_ms:.3}"));
        json.push(format!("\"{name}_pipelined_ms\":{pipelined_ms:.3}"));
    }

    println!(
        "{:<34} {:>10} {:>10}",
        "GIF (fps 20)", "bytes/frame", "encode ms"
    );
    let turned = render_all(&mut r, &mesh, &camera, turn);
    for (name, frames) in [("local bump", &bumped), ("whole-mesh nod", &turned)] {
        let start = Instant::now();
        let gif = gif_bytes(frames, &GifOptions::default()).unwrap();
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let per_frame = gif.len() / frames.len();
        println!("{:<34} {:>10} {:>10.1}", name, per_frame, ms);
        let key = name.replace([' ', '-'], "_");
        json.push(format!("\"gif_{key}_bytes_per_frame\":{per_frame}"));
    }
    println!("{{{}}}", json.join(","));
}

//! What a level of detail costs and saves (the tables in docs/performance.md): 54 frames of
//! four random individuals (seed 1) on the full mesh, then for each N on the command line the
//! same frames on the head simplified to N triangles (`auto`: the pixel rule at this size),
//! each followed by the full mesh again (same-minute pairs on a shared machine), with process
//! CPU ms/frame and the mean FLIP against the full mesh.
//!
//! `cargo run --release --example lod_probe -- [N|auto …]`. Environment: `PROBE_SIZE=128`
//! (frame size, default 256); `PROBE_MSAA=1` (samples, default 4); `PROBE_UNIFORM=1` (one
//! colour on every vertex: shape alone); `PROBE_NORMALS=1` (rest pose with own vs the full mesh's normals instead);
//! `PROBE_PNGS=DIR_A,DIR_B` (mean FLIP of same-named PNGs in two folders, e.g. goldens before
//! and after a re-bless).
use facevo::genome::Chromosome;
use facevo::pose::Poser;
use facevo::render::{Camera, PosedFrame, RenderSettings, Renderer};
use facevo::rig::Rig;
use facevo::timeline::{AnimationSettings, Easing};

fn cpu() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap();
    let after = stat.rsplit_once(')').unwrap().1;
    let f: Vec<&str> = after.split_whitespace().collect();
    (f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap()) / 100.0
}

/// The number in environment variable `name`, or `default` when it is unset or not a number.
fn env_u32(name: &str, default: u32) -> u32 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn flip(w: u32, h: u32, a: &[u8], b: &[u8]) -> f32 {
    let rgb = |x: &[u8]| {
        x.chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect::<Vec<u8>>()
    };
    let e = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, &rgb(a)),
        nv_flip::FlipImageRgb8::with_data(w, h, &rgb(b)),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    nv_flip::FlipPool::from_image(&e).mean()
}

fn posed_frames(rig: &Rig) -> (Poser, Vec<PosedFrame>) {
    let poser = Poser::new(rig).unwrap();
    let mut rng = facevo::rng::seeded(1);
    let mut posed = Vec::new();
    let mut mesh = poser.rest_mesh().clone();
    for _ in 0..4 {
        let c = Chromosome::random(&mut rng);
        let a = poser.animate(
            &c.decode(),
            &AnimationSettings::timing(10, Easing::default()),
        );
        for f in (0..a.frame_count()).step_by(4) {
            a.pose_into(f, &mut mesh);
            posed.push(PosedFrame::of_mesh(&mesh));
        }
    }
    (poser, posed)
}

fn main() {
    if let Ok(dirs) = std::env::var("PROBE_PNGS") {
        let (a, b) = dirs.split_once(',').unwrap();
        for e in std::fs::read_dir(a).unwrap() {
            let name = e.unwrap().file_name();
            let x = image::open(std::path::Path::new(a).join(&name))
                .unwrap()
                .to_rgba8();
            let y = image::open(std::path::Path::new(b).join(&name))
                .unwrap()
                .to_rgba8();
            println!(
                "{name:?}: mean FLIP {:.5}",
                flip(x.width(), x.height(), x.as_raw(), y.as_raw())
            );
        }
        return;
    }
    if std::env::var("PROBE_NORMALS").is_ok() {
        return normals_probe();
    }
    let mut rig = Rig::default_head();
    if std::env::var("PROBE_UNIFORM").is_ok() {
        for c in &mut rig.mesh.colors {
            *c = [0.6, 0.4, 0.3];
        }
    }
    let camera = Camera::from_hint(&rig.camera);
    let size = env_u32("PROBE_SIZE", 256);
    let settings = RenderSettings {
        width: size,
        height: size,
        msaa: env_u32("PROBE_MSAA", RenderSettings::default().msaa),
        ..Default::default()
    };
    let auto = facevo::render::auto_triangles(&rig.mesh, &camera, size, size);
    println!("{size}²: auto {auto}");
    let mut r = Renderer::new(settings).unwrap();
    let run = |r: &mut Renderer, rig: &Rig| {
        let (poser, posed) = posed_frames(rig);
        r.render_mesh(poser.rest_mesh(), &camera).unwrap();
        let t = cpu();
        let w = std::time::Instant::now();
        let fr: Vec<_> = r
            .render_sequence(poser.rest_mesh(), &camera, posed.iter().cloned())
            .unwrap()
            .map(|f| f.unwrap())
            .collect();
        let n = posed.len() as f64;
        (
            (cpu() - t) * 1e3 / n,
            w.elapsed().as_secs_f64() * 1e3 / n,
            fr,
        )
    };
    let targets: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| {
            if a == "auto" {
                auto
            } else {
                a.parse().unwrap()
            }
        })
        .collect();
    let (c0, w0, reference) = run(&mut r, &rig);
    println!(
        "full {} tris: {c0:.1} ms CPU/frame, {w0:.1} wall, {} frames",
        rig.mesh.triangle_count(),
        reference.len()
    );
    for t in targets {
        let lod = rig.level_of_detail(t);
        let (c, w, frames) = run(&mut r, &lod);
        let flips: Vec<f32> = frames
            .iter()
            .zip(&reference)
            .map(|(a, b)| flip(a.width, a.height, &a.rgba, &b.rgba))
            .collect();
        let mean = flips.iter().sum::<f32>() / flips.len() as f32;
        let max = flips.iter().cloned().fold(0.0, f32::max);
        let (c1, w1, _) = run(&mut r, &rig);
        println!("lod {t} ({} tris): {c:.1} ms CPU/frame {w:.1} wall | full again {c1:.1} {w1:.1} | FLIP mean {mean:.4} max {max:.4}", lod.mesh.triangle_count());
    }
}

/// Rest pose only: LOD with its own normals vs LOD with the full mesh's normals (what a normal
/// map would give), both against the full mesh.
fn normals_probe() {
    let rig = Rig::default_head();
    let camera = Camera::from_hint(&rig.camera);
    let mut r = Renderer::new(RenderSettings::default()).unwrap();
    let full = r.render_mesh(&rig.mesh, &camera).unwrap();
    for t in [20000usize, 12000, 8000] {
        let lod = facevo::render::simplify(&rig.mesh, t, &[]);
        let own = r
            .render_mesh(
                &{
                    let mut m = lod.mesh.clone();
                    m.recompute_normals();
                    m
                },
                &camera,
            )
            .unwrap();
        let borrowed = r.render_mesh(&lod.mesh, &camera).unwrap();
        println!(
            "rest {t}: own normals FLIP {:.4}, full-mesh normals FLIP {:.4}",
            flip(256, 256, &own.rgba, &full.rgba),
            flip(256, 256, &borrowed.rgba, &full.rgba)
        );
    }
}

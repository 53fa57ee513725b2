//! Per-frame posing cost (target: < 0.5 ms per frame on one core for a ~20k-triangle
//! head). Prints a table and, last, one JSON line.
//!
//! Run: `cargo bench --bench pose` (release), or on a busy machine
//! `CARGO_PROFILE_DEV_OPT_LEVEL=3 cargo bench --profile dev --bench pose`, which rebuilds only
//! facevo.

#[path = "../tests/common/synthetic_rig.rs"]
mod synthetic_rig;

use facevo::genome::Chromosome;
use facevo::mesh::compute_normals;
use facevo::pose::{PoseTargets, Poser};
use facevo::rig::Rig;
use std::time::{Duration, Instant};

/// Nanoseconds this thread has spent on a CPU (Linux `schedstat`), if the kernel says.
fn cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// Per-call timings over `rounds` rounds of `iters` calls: best and median wall clock, and
/// the median on-CPU time (wall time minus time spent descheduled, which on a shared machine
/// is most of the noise; equal to wall where the kernel gives no schedstat).
struct Timing {
    best: Duration,
    median: Duration,
    cpu: Duration,
}

fn time(rounds: usize, iters: usize, mut f: impl FnMut()) -> Timing {
    f();
    let mut wall = Vec::with_capacity(rounds);
    let mut cpu = Vec::with_capacity(rounds);
    for _ in 0..rounds {
        let (t, c) = (Instant::now(), cpu_ns());
        for _ in 0..iters {
            f();
        }
        let w = t.elapsed() / iters as u32;
        wall.push(w);
        cpu.push(match (c, cpu_ns()) {
            (Some(a), Some(b)) => Duration::from_nanos((b - a) / iters as u64),
            _ => w,
        });
    }
    wall.sort();
    cpu.sort();
    Timing {
        best: wall[0],
        median: wall[rounds / 2],
        cpu: cpu[rounds / 2],
    }
}

fn us(d: Duration) -> f64 {
    d.as_secs_f64() * 1e6
}

struct Row {
    rig: String,
    vertices: usize,
    triangles: usize,
    moving: usize,
    p2: usize,
    build_ms: f64,
    recomputed: usize,
    dffd_us: f64,
    full_normals_us: f64,
    frame_us: f64,
    frame_median_us: f64,
    frame_cpu_us: f64,
}

fn measure(name: &str, rig: &Rig) -> Row {
    let t = Instant::now();
    let poser = Poser::new(rig).expect("rig poses");
    let build_ms = t.elapsed().as_secs_f64() * 1e3;
    // A busy frame: every part moving, head rotating on all axes.
    let mut c = Chromosome::random(&mut facevo::rng::seeded(1));
    for n in [32, 33, 34] {
        c.set(n, 1.0).unwrap();
    }
    let targets = PoseTargets::of_expression(&c.decode().expressions[0]);
    let keys = poser.key_point_displacements(&targets);
    let mut positions = rig.mesh.positions.clone();
    let dffd = time(21, 50, || {
        positions.copy_from_slice(&rig.mesh.positions);
        poser.dffd().apply(&keys, &mut positions);
    });
    let mut normals = Vec::new();
    let normals_t = time(21, 50, || {
        compute_normals(&rig.mesh.positions, &rig.mesh.indices, &mut normals)
    });
    let mut mesh = poser.rest_mesh().clone();
    let frame = time(21, 50, || poser.pose_into(&targets, &mut mesh));
    Row {
        rig: name.into(),
        vertices: rig.mesh.positions.len(),
        triangles: rig.mesh.triangle_count(),
        moving: poser.dffd().moving_vertices().len(),
        p2: rig.controls.len() + rig.key_points.len(),
        build_ms,
        recomputed: poser.recomputed_normals(),
        dffd_us: us(dffd.cpu),
        full_normals_us: us(normals_t.cpu),
        frame_us: us(frame.best),
        frame_median_us: us(frame.median),
        frame_cpu_us: us(frame.cpu),
    }
}

fn main() {
    let rows = [
        measure("default head", &Rig::default_head()),
        measure(
            "synthetic 1.85 mm grid",
            &synthetic_rig::synthetic(1.85).rig,
        ),
        measure("synthetic 1.3 mm grid", &synthetic_rig::synthetic(1.3).rig),
    ];
    let header = [
        "rig",
        "vertices",
        "triangles",
        "moving",
        "P²",
        "recomputed",
        "build ms",
        "dffd µs",
        "all-nrm µs",
        "frame best µs",
        "median µs",
        "on-CPU µs",
    ];
    println!("{}", header.join(" | "));
    for r in &rows {
        println!(
            "{} | {} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1}",
            r.rig,
            r.vertices,
            r.triangles,
            r.moving,
            r.p2,
            r.recomputed,
            r.build_ms,
            r.dffd_us,
            r.full_normals_us,
            r.frame_us,
            r.frame_median_us,
            r.frame_cpu_us
        );
    }
    let json: Vec<String> = rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "rig": r.rig, "vertices": r.vertices, "triangles": r.triangles,
                "moving": r.moving, "p2": r.p2, "recomputed_normals": r.recomputed,
                "build_ms": r.build_ms, "dffd_us": r.dffd_us,
                "full_normals_us": r.full_normals_us, "frame_us": r.frame_us,
                "frame_median_us": r.frame_median_us, "frame_cpu_us": r.frame_cpu_us,
            })
            .to_string()
        })
        .collect();
    println!("{{\"bench\":\"pose\",\"rows\":[{}]}}", json.join(","));
}

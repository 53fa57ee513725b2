//! The batch pipeline on a fixed workload: `facevo random -n 10 --seed 1`, 256×256,
//! frame cap 10, the default head, GIF output into a temporary directory.
//!
//! Reports total frames; frames/s of the whole pipeline ([`run_batch`]: decode → pose → render
//! → readback → GIF encode → write); frames/s of render + readback alone on the same, pre-posed
//! frames (the floor lavapipe allows); posing µs/frame; GIF encoding ms/frame; peak RSS. Each
//! timed stage runs `FACEVO_BENCH_ROUNDS` times (default 2) and the best round counts: other
//! work on a shared machine only ever slows a round down. On-CPU times (schedstat, and the
//! process's user + system time) are printed beside wall times because on a shared machine
//! wall time is mostly waiting.
//!
//! Then `benches/baseline.sh` runs the same workload through the CLI with the baseline
//! renderer and this one, interleaved (`FACEVO_BENCH_BASELINE=0` skips it).
//!
//! `cargo bench --bench pipeline`. Prints a table, then one JSON line (and the script's).

use facevo::animation::{lod_triangles, AnimationRenderer};
use facevo::batch::{default_gpu_workers, run_batch, Formats, Job, Silent};
use facevo::batch::{BatchRequest, Summary};
use facevo::encode::{gif_bytes, GifOptions};
use facevo::frame::Frame;
use facevo::genome::Chromosome;
use facevo::pose::Poser;
use facevo::render::{Camera, PosedFrame, RenderSettings, Renderer};
use facevo::rig::Rig;
use facevo::timeline::{AnimationSettings, Easing};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

const INDIVIDUALS: usize = 10;
const SEED: u64 = 1;
const FRAME_CAP: u32 = 10;
const FPS: u32 = 20;

/// Nanoseconds the calling thread has spent on a CPU (Linux `/proc/thread-self/schedstat`).
fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

/// Seconds of user + system CPU time of the whole process (every thread, lavapipe's included).
fn process_cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name (which may hold spaces) start at field 3.
    let after = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
    let fields: Vec<&str> = after.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok());
    match (ticks(11), ticks(12)) {
        (Some(user), Some(system)) => (user + system) / 100.0, // USER_HZ is 100 on Linux
        _ => 0.0,
    }
}

/// Peak resident set size in MiB (`VmHWM`).
fn peak_rss_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(0.0, |kb| kb / 1024.0)
}

/// The population `facevo random -n 10 --seed 1` writes, as batch jobs.
fn population() -> Vec<Job> {
    let mut rng = facevo::rng::seeded(SEED);
    (1..=INDIVIDUALS)
        .map(|i| {
            let id = format!("ind-{i:03}");
            Job {
                source: PathBuf::from("bench"),
                line: i,
                name: id.clone(),
                id,
                chromosome: Chromosome::random(&mut rng),
            }
        })
        .collect()
}

/// Wall seconds and process CPU seconds of one call.
struct Timed<T> {
    value: T,
    wall: f64,
    cpu: f64,
}

fn timed<T>(f: impl FnOnce() -> T) -> Timed<T> {
    let (wall, cpu) = (Instant::now(), process_cpu_s());
    let value = f();
    Timed {
        value,
        wall: wall.elapsed().as_secs_f64(),
        cpu: process_cpu_s() - cpu,
    }
}

/// The best (fastest wall) of `rounds` runs.
fn best_of<T>(rounds: usize, mut f: impl FnMut() -> T) -> Timed<T> {
    (0..rounds)
        .map(|_| timed(&mut f))
        .min_by(|a, b| a.wall.total_cmp(&b.wall))
        .expect("at least one round")
}

fn main() {
    let rounds: usize = std::env::var("FACEVO_BENCH_ROUNDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2)
        .max(1);
    let rig = Rig::default_head();
    let settings = RenderSettings::default();
    let jobs = population();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());

    // Posing alone: every frame of every individual, as the pipeline poses them (on the mesh
    // `settings.lod` picks, as the pipeline does).
    let lod = lod_triangles(&rig, &settings);
    let render_rig = lod.map_or_else(|| rig.clone(), |n| rig.level_of_detail(n));
    let poser = Poser::new(&render_rig).expect("default head");
    let pose_all = || {
        let mut posed: Vec<Vec<PosedFrame>> = Vec::new();
        let mut mesh = poser.rest_mesh().clone();
        for job in &jobs {
            let animation = poser.animate(
                &job.chromosome.decode(),
                &AnimationSettings::timing(FRAME_CAP, Easing::default()),
            );
            posed.push(
                (0..animation.frame_count())
                    .map(|f| {
                        animation.pose_into(f, &mut mesh);
                        PosedFrame::of_mesh(&mesh)
                    })
                    .collect(),
            );
        }
        posed
    };
    let mut pose_cpu_ns = u64::MAX;
    let mut posed = Vec::new();
    for _ in 0..rounds {
        let start = thread_cpu_ns();
        posed = pose_all();
        pose_cpu_ns = pose_cpu_ns.min(thread_cpu_ns() - start);
    }
    let frames: usize = posed.iter().map(Vec::len).sum();
    let pose_us = pose_cpu_ns as f64 / 1e3 / frames as f64;

    // Render + readback alone, on the same frames, with as many renderers (one per thread) as
    // the pipeline has GPU workers.
    let workers: usize = std::env::var("FACEVO_BENCH_GPU_WORKERS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(default_gpu_workers)
        .max(1);
    let camera = Camera::from_hint(&rig.camera);
    let topology = poser.rest_mesh();
    let mut renderers: Vec<Renderer> = (0..workers)
        .map(|_| Renderer::new(settings.clone()).unwrap_or_else(|e| panic!("{e}")))
        .collect();
    let adapter = renderers[0].adapter_description();
    for r in &mut renderers {
        // Warm-up: llvmpipe compiles shaders on first use.
        r.render_mesh(topology, &camera).expect("warm-up");
    }
    let rendered = best_of(rounds, || {
        let next = AtomicUsize::new(0);
        let mut done: Vec<(usize, Vec<Frame>)> = std::thread::scope(|s| {
            let handles: Vec<_> = renderers
                .iter_mut()
                .map(|r| {
                    let (next, posed, camera) = (&next, &posed, &camera);
                    s.spawn(move || {
                        let mut mine = Vec::new();
                        loop {
                            let i = next.fetch_add(1, Ordering::Relaxed);
                            let Some(animation) = posed.get(i) else { break };
                            let frames = r
                                .render_sequence(topology, camera, animation.iter().cloned())
                                .expect("render")
                                .collect::<Result<Vec<Frame>, _>>()
                                .expect("frames");
                            mine.push((i, frames));
                        }
                        mine
                    })
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().expect("render thread"))
                .collect()
        });
        done.sort_by_key(|(i, _)| *i);
        done.into_iter().map(|(_, f)| f).collect::<Vec<_>>()
    });
    drop(renderers);
    let render_fps = frames as f64 / rendered.wall;

    // What the render settings cost, on the first individuals' frames: process CPU ms/frame.
    let sample: Vec<PosedFrame> = posed.iter().take(2).flatten().cloned().collect();
    let variants = [
        ("default (MSAA 4, shadows, 8/batch)", settings.clone()),
        (
            "MSAA off",
            RenderSettings {
                msaa: 1,
                ..settings.clone()
            },
        ),
        (
            "no shadow pass",
            RenderSettings {
                shadows: false,
                ..settings.clone()
            },
        ),
        (
            "16 frames per batch",
            RenderSettings {
                frames_per_batch: 16,
                ..settings.clone()
            },
        ),
    ];
    let variant_ms: Vec<(&str, f64)> = variants
        .into_iter()
        .map(|(name, s)| {
            let mut r = Renderer::new(s).unwrap_or_else(|e| panic!("{e}"));
            r.render_mesh(topology, &camera).expect("warm-up");
            let t = timed(|| {
                r.render_sequence(topology, &camera, sample.iter().cloned())
                    .expect("render")
                    .count()
            });
            (name, t.cpu * 1e3 / t.value as f64)
        })
        .collect();

    // GIF encoding alone (one thread), on the rendered frames.
    let options = GifOptions::at_fps(FPS as f32);
    let mut gif_cpu_ns = u64::MAX;
    let mut gif_bytes_total = 0usize;
    for _ in 0..rounds {
        let start = thread_cpu_ns();
        gif_bytes_total = rendered
            .value
            .iter()
            .map(|f| gif_bytes(f, &options).expect("GIF").len())
            .sum();
        gif_cpu_ns = gif_cpu_ns.min(thread_cpu_ns() - start);
    }
    let gif_ms = gif_cpu_ns as f64 / 1e6 / frames as f64;
    drop(rendered.value);

    // The whole pipeline, as `facevo render pop.tsv -o DIR` runs it.
    let mut studios =
        AnimationRenderer::open_many(&rig, &settings, workers).unwrap_or_else(|e| panic!("{e}"));
    let out = std::env::temp_dir().join(format!("facevo-bench-pipeline-{}", std::process::id()));
    let animation = AnimationSettings {
        frame_cap: FRAME_CAP,
        easing: Easing::default(),
        fps: FPS,
    };
    let gif = Formats::parse("gif").expect("gif");
    let mut config = BatchRequest::new(&out, gif, animation, settings.clone(), &rig, "default")
        .expect("valid settings");
    config.force = true;
    config.jobs = threads;
    for studio in &mut studios {
        studio
            .render(
                &jobs[0].chromosome,
                &AnimationSettings::timing(1, Easing::default()),
            )
            .expect("warm-up");
    }
    let pipeline = best_of(rounds, || -> Summary {
        run_batch(&jobs, &mut studios, &config, &mut Silent).expect("batch")
    });
    let summary = &pipeline.value;
    assert_eq!(
        summary.rendered, INDIVIDUALS,
        "failed: {:?}",
        summary.failed
    );
    assert_eq!(
        summary.frames as usize, frames,
        "pipeline and bench frame counts"
    );
    let written: u64 = std::fs::read_dir(&out)
        .expect("output directory")
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "gif"))
        .filter_map(|e| e.metadata().ok().map(|m| m.len()))
        .sum();
    let _ = std::fs::remove_dir_all(&out);
    let pipeline_fps = frames as f64 / pipeline.wall;
    let rss = peak_rss_mb();

    println!(
        "pipeline bench: {INDIVIDUALS} individuals (seed {SEED}), {}x{}, frame cap {FRAME_CAP}, \
         MSAA {}, LOD {} ({} triangles), {frames} frames, {threads} threads, {workers} GPU \
         workers, best of {rounds}, {adapter}",
        settings.width,
        settings.height,
        settings.msaa,
        settings.lod,
        topology.triangle_count()
    );
    println!("{:<40} {:>12} {:>12}", "stage", "wall", "process CPU");
    let row = |name: &str, t_wall: f64, t_cpu: f64| {
        println!("{name:<40} {:>10.2} s {:>10.2} s", t_wall, t_cpu);
    };
    row("pipeline (run_batch)", pipeline.wall, pipeline.cpu);
    row("render + readback (pre-posed)", rendered.wall, rendered.cpu);
    println!("{:<40} {:>12.2}", "pipeline frames/s", pipeline_fps);
    println!("{:<40} {:>12.2}", "render-only frames/s", render_fps);
    println!(
        "{:<40} {:>12.2}",
        "pipeline / render-only",
        pipeline_fps / render_fps
    );
    println!(
        "{:<40} {:>12.2}",
        "render CPU ms/frame",
        rendered.cpu * 1e3 / frames as f64
    );
    println!("{:<40} {:>12.1}", "posing µs/frame (on-CPU)", pose_us);
    println!("{:<40} {:>12.2}", "GIF encoding ms/frame (on-CPU)", gif_ms);
    println!(
        "{:<40} {:>12.0}",
        "GIF bytes/frame",
        gif_bytes_total as f64 / frames as f64
    );
    println!(
        "{:<40} {:>12.0}",
        "GIF bytes/frame written by the pipeline",
        written as f64 / frames as f64
    );
    println!("{:<40} {:>12.1}", "peak RSS MiB", rss);
    println!(
        "{:<40} {:>12.2}",
        "pipeline / render-only, by process CPU",
        rendered.cpu / pipeline.cpu
    );
    println!(
        "render cost by setting, {} frames of 2 individuals:",
        sample.len()
    );
    for (name, ms) in &variant_ms {
        println!("{:<40} {:>9.1} ms CPU/frame", name, ms);
    }
    println!(
        "{{\"frames\":{frames},\"pipeline_fps\":{pipeline_fps:.3},\"render_only_fps\":{render_fps:.3},\
         \"pose_us_per_frame\":{pose_us:.1},\"gif_ms_per_frame\":{gif_ms:.3},\"peak_rss_mb\":{rss:.1},\
         \"pipeline_cpu_s\":{:.2},\"render_only_cpu_s\":{:.2},\"gpu_workers\":{workers}}}",
        pipeline.cpu, rendered.cpu
    );

    // The same workload through the CLI, the baseline renderer's binary against this tree's,
    // interleaved (benches/baseline.sh builds the baseline once).
    if std::env::var("FACEVO_BENCH_BASELINE").as_deref() != Ok("0") {
        let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/baseline.sh");
        let status = std::process::Command::new(script)
            .status()
            .unwrap_or_else(|e| panic!("{script}: {e}"));
        assert!(status.success(), "{script} failed: {status}");
    }
}

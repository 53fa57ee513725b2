//! Render goldens on procedural meshes (`golden/render/`), plus GPU checks of batching, depth
//! readback and errors. Face cases live beside the poser's tests and use the same harness.

#[macro_use]
mod common;

use common::scenes::{self, cube, merge, turned};
use common::{renderer, Scene};
use facevo::mesh::Mesh;
use facevo::render::{Camera, PosedFrame, RenderError, RenderSettings};
use glam::Vec3;

fn framed(mesh: Mesh, settings: RenderSettings) -> Scene {
    let (min, max) = mesh.bounds().unwrap();
    Scene {
        camera: Camera::framing(min, max, 30.0),
        mesh,
        settings,
    }
}

fn turned_mesh(mut mesh: Mesh, yaw_deg: f32, pitch_deg: f32) -> Mesh {
    let q = glam::Quat::from_rotation_y(yaw_deg.to_radians())
        * glam::Quat::from_rotation_x(pitch_deg.to_radians());
    for p in &mut mesh.positions {
        *p = q * *p;
    }
    for n in &mut mesh.normals {
        *n = q * *n;
    }
    mesh
}

fn banded_sphere_scene() -> Scene {
    framed(
        scenes::banded_sphere(Vec3::ZERO, 1.0, 48, 64, 0.2),
        Default::default(),
    )
}

/// Gloss 0, 0.5, 1 left to right: the highlight tightens and brightens.
fn gloss_ramp_scene() -> Scene {
    let spheres: Vec<Mesh> = [0.0, 0.5, 1.0]
        .iter()
        .enumerate()
        .map(|(i, &g)| {
            scenes::banded_sphere(Vec3::new(i as f32 * 2.2 - 2.2, 0.0, 0.0), 1.0, 32, 48, g)
        })
        .collect();
    framed(merge(&spheres), Default::default())
}

fn cube_turned_scene() -> Scene {
    framed(
        turned_mesh(cube(Vec3::ZERO, 1.0, 0.3), 35.0, 25.0),
        Default::default(),
    )
}

/// Same cube without MSAA: stair-stepped edges.
fn cube_no_msaa_scene() -> Scene {
    let settings = RenderSettings {
        msaa: 1,
        ..Default::default()
    };
    framed(
        turned_mesh(cube(Vec3::ZERO, 1.0, 0.3), 35.0, 25.0),
        settings,
    )
}

/// A sphere pushed half into a cube: the intersection curve shows the depth test.
fn sphere_in_cube_scene() -> Scene {
    let mesh = merge(&[
        turned_mesh(cube(Vec3::ZERO, 1.0, 0.1), 20.0, 15.0),
        scenes::banded_sphere(Vec3::new(0.6, 0.5, 0.6), 0.8, 32, 48, 0.6),
    ]);
    framed(mesh, Default::default())
}

/// A dark background at a non-square size.
fn dark_background_wide_scene() -> Scene {
    let settings = RenderSettings {
        width: 320,
        height: 200,
        background: [20, 24, 40, 255],
        ..Default::default()
    };
    framed(
        scenes::banded_sphere(Vec3::ZERO, 1.0, 48, 64, 0.4),
        settings,
    )
}

// Thresholds set on llvmpipe (LLVM 15.0.6, 256 bits), Mesa 22.3.6, where the goldens were
// made: reruns there give 0; the margin absorbs other LLVM vector widths and Mesa versions.
golden_cases! { "render";
    banded_sphere => banded_sphere_scene(), max_mean_flip 0.01;
    gloss_ramp => gloss_ramp_scene(), max_mean_flip 0.01;
    cube_turned => cube_turned_scene(), max_mean_flip 0.01;
    cube_no_msaa => cube_no_msaa_scene(), max_mean_flip 0.01;
    sphere_in_cube => sphere_in_cube_scene(), max_mean_flip 0.01;
    dark_background_wide => dark_background_wide_scene(), max_mean_flip 0.01;
}

/// Frame 5 of a 10-frame cube turntable rendered in batches of 4 (the second batch, its second
/// frame): goldens also cover the batched, pipelined path.
fn render_cube_turntable_frame_5() -> Option<(facevo::frame::Frame, String)> {
    let mut r = renderer(RenderSettings {
        frames_per_batch: 4,
        ..Default::default()
    })?;
    let mesh = turned_mesh(cube(Vec3::ZERO, 1.0, 0.3), 0.0, 25.0);
    let camera = Camera::framing(Vec3::splat(-1.5), Vec3::splat(1.5), 30.0);
    let frame = r
        .render_sequence(&mesh, &camera, turntable(&mesh, 10))
        .unwrap()
        .nth(5)
        .unwrap()
        .unwrap();
    Some((frame, r.adapter_description()))
}

golden_frame_cases! { "render";
    cube_turntable_frame_5 => render_cube_turntable_frame_5(), max_mean_flip 0.01;
}

fn turntable(mesh: &Mesh, frames: usize) -> impl Iterator<Item = PosedFrame> + '_ {
    (0..frames).map(move |k| {
        let (positions, normals) = turned(mesh, Vec3::ZERO, k as f32 * 360.0 / frames as f32);
        PosedFrame {
            positions,
            normals,
            creases: Vec::new(),
        }
    })
}

#[test]
fn batched_frames_equal_frames_rendered_one_by_one() {
    let settings = RenderSettings {
        width: 96,
        height: 80,
        frames_per_batch: 4,
        ..Default::default()
    };
    let Some(mut r) = renderer(settings) else {
        return;
    };
    let mesh = cube(Vec3::ZERO, 1.0, 0.3);
    let camera = Camera::framing(Vec3::splat(-1.5), Vec3::splat(1.5), 30.0);
    // 10 frames in batches of 4: two full batches and a partial one, two in flight.
    let batched: Vec<_> = r
        .render_sequence(&mesh, &camera, turntable(&mesh, 10))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(batched.len(), 10);
    for (k, posed) in turntable(&mesh, 10).enumerate() {
        let single = r
            .render_sequence(&mesh, &camera, [posed])
            .unwrap()
            .next()
            .unwrap()
            .unwrap();
        let differing = single
            .rgba
            .iter()
            .zip(&batched[k].rgba)
            .filter(|(a, b)| a != b)
            .count();
        if differing != 0 {
            let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/golden-diff");
            std::fs::create_dir_all(&dir).unwrap();
            for (name, f) in [("single", &single), ("batched", &batched[k])] {
                let path = dir.join(format!("batch-frame{k}-{name}.png"));
                std::fs::write(&path, facevo::encode::png_bytes(f).unwrap()).unwrap();
            }
            panic!(
                "frame {k}: {differing} bytes differ; both written to {}",
                dir.display()
            );
        }
        assert_eq!(single.rgba.len(), 96 * 80 * 4);
    }
    assert_ne!(batched[0], batched[1], "the turntable should move");
}

#[test]
fn depth_is_view_distance_and_infinite_on_background() {
    let settings = RenderSettings {
        width: 64,
        height: 64,
        depth: true,
        ..Default::default()
    };
    let Some(mut r) = renderer(settings) else {
        return;
    };
    let mesh = scenes::banded_sphere(Vec3::ZERO, 1.0, 32, 48, 0.2);
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 40.0);
    let frame = r.render_mesh(&mesh, &camera).unwrap();
    let depth = frame.depth.as_ref().expect("depth was requested");
    assert_eq!(depth.len(), 64 * 64);
    let centre = depth[32 * 64 + 32];
    // The sphere's front is 4 units away; the tessellation sits slightly inside the sphere.
    assert!((centre - 4.0).abs() < 0.02, "centre depth {centre}");
    assert!(depth[0].is_infinite(), "corner depth {}", depth[0]);
    assert_eq!(frame.pixel(0, 0), [232, 234, 238, 255]);
}

#[test]
fn a_posed_frame_of_the_wrong_size_is_an_error_item() {
    let Some(mut r) = renderer(RenderSettings {
        width: 32,
        height: 32,
        ..Default::default()
    }) else {
        return;
    };
    let mesh = cube(Vec3::ZERO, 1.0, 0.3);
    let camera = Camera::framing(Vec3::splat(-1.0), Vec3::splat(1.0), 30.0);
    let bad = PosedFrame {
        positions: vec![Vec3::ZERO; 3],
        normals: vec![Vec3::Z; 3],
        creases: Vec::new(),
    };
    let items: Vec<_> = r
        .render_sequence(&mesh, &camera, [PosedFrame::of_mesh(&mesh), bad])
        .unwrap()
        .collect();
    assert!(items.len() <= 2);
    let err = items
        .into_iter()
        .find_map(Result::err)
        .expect("an error item");
    assert!(
        matches!(err, RenderError::PosedFrame { frame: 1, .. }),
        "{err}"
    );
    let bad_camera = Camera::look_at(Vec3::ZERO, Vec3::ZERO, 30.0);
    assert!(matches!(
        r.render_mesh(&mesh, &bad_camera),
        Err(RenderError::Camera(_))
    ));
}

#[test]
fn shadows_only_darken_and_do_darken_an_occluded_surface() {
    let scene = sphere_in_cube_scene();
    let render = |shadows| {
        let mut r = renderer(RenderSettings {
            shadows,
            ..Default::default()
        })?;
        Some(r.render_mesh(&scene.mesh, &scene.camera).unwrap())
    };
    let (Some(lit), Some(shadowed)) = (render(false), render(true)) else {
        return;
    };
    let (mut darker, mut brighter) = (0, 0);
    for (a, b) in lit.rgba.chunks_exact(4).zip(shadowed.rgba.chunks_exact(4)) {
        let sum = |p: &[u8]| p[..3].iter().map(|&c| c as i32).sum::<i32>();
        match sum(b) - sum(a) {
            d if d < -30 => darker += 1,
            d if d > 3 => brighter += 1,
            _ => {}
        }
    }
    // The sphere's shadow on the cube covers hundreds of pixels; nothing may brighten.
    assert!(darker > 300, "only {darker} pixels darkened by shadows");
    assert_eq!(brighter, 0, "{brighter} pixels brightened by shadows");
}

//! The light rig and the uniform block the shaders read.
//!
//! Three lights fixed to the camera, like a portrait studio, so a turning head is lit the same
//! way: a warm key from the upper left that casts shadows (lids onto eyes, nose onto cheek), a
//! cool soft fill from the right, and a rim light from behind that only adds at grazing angles.

use super::camera::Camera;
use glam::{Mat4, Vec3};

/// Side of the key light's shadow map in texels.
pub(super) const SHADOW_MAP_SIZE: u32 = 512;

/// A light in the uniform block: direction toward the light and colour, `color[3]` = wrap.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct LightBlock {
    dir: [f32; 4],
    color: [f32; 4],
}

/// Mirrors `struct Globals` in every shader (each member 16-byte aligned).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct Globals {
    view_proj: [[f32; 4]; 4],
    view: [[f32; 4]; 4],
    /// World → key-light clip space (orthographic), for the shadow map.
    light_view_proj: [[f32; 4]; 4],
    camera_pos: [f32; 4],
    key: LightBlock,
    fill: LightBlock,
    rim: LightBlock,
    sky: [f32; 4],
    ground: [f32; 4],
    /// x: normal offset (world units), y: shadow-map texel size (uv), z: depth bias, w: 1 when
    /// shadows are on.
    shadow: [f32; 4],
}

/// `dir` points from the subject toward the light in view space (+x right, +y up, +z toward
/// the camera).
struct StudioLight {
    dir: Vec3,
    color: [f32; 3],
    wrap: f32,
}

/// Wrapped diffuse softens the terminator the way light scattering under skin does.
const KEY: StudioLight = StudioLight {
    dir: Vec3::new(-0.55, 0.55, 0.63),
    color: [1.5, 1.38, 1.25],
    wrap: 0.15,
};
/// The fill keeps the far side of a turned face readable (key : fill ≈ 4.5 : 1).
const FILL: StudioLight = StudioLight {
    dir: Vec3::new(0.75, 0.05, 0.66),
    color: [0.32, 0.34, 0.40],
    wrap: 0.5,
};
const RIM: StudioLight = StudioLight {
    dir: Vec3::new(0.35, 0.45, -0.82),
    color: [0.75, 0.75, 0.8],
    wrap: 0.3,
};
const SKY: [f32; 4] = [0.06, 0.065, 0.08, 0.0];
const GROUND: [f32; 4] = [0.03, 0.026, 0.022, 0.0];

/// The sphere the key light's shadow map covers: the mesh's rest bounds with a margin for
/// poses (head turns, an open jaw) that leave them.
#[derive(Clone, Copy, Debug)]
pub(super) struct ShadowBounds {
    pub center: Vec3,
    pub radius: f32,
}

impl ShadowBounds {
    pub fn of_box(min: Vec3, max: Vec3) -> Self {
        ShadowBounds {
            center: (min + max) * 0.5,
            radius: ((max - min).length() * 0.5 * 1.2).max(f32::MIN_POSITIVE),
        }
    }
}

impl Globals {
    pub fn new(camera: &Camera, aspect: f32, bounds: ShadowBounds, shadows: bool) -> Self {
        let view = camera.view();
        let to_world = view.inverse();
        let world_dir = |l: &StudioLight| to_world.transform_vector3(l.dir).normalize();
        let light = |l: &StudioLight| LightBlock {
            dir: world_dir(l).extend(0.0).into(),
            color: [l.color[0], l.color[1], l.color[2], l.wrap],
        };
        let key_dir = world_dir(&KEY);
        let up = if key_dir.cross(camera.up).length() > 1e-3 {
            camera.up
        } else {
            Vec3::Z
        };
        let r = bounds.radius;
        let light_view = Mat4::look_at_rh(bounds.center + key_dir * 2.0 * r, bounds.center, up);
        let light_proj = Mat4::orthographic_rh(-r, r, -r, r, 0.0, 4.0 * r);
        let texel_world = 2.0 * r / SHADOW_MAP_SIZE as f32;
        Globals {
            view_proj: (camera.projection(aspect) * view).to_cols_array_2d(),
            view: view.to_cols_array_2d(),
            light_view_proj: (light_proj * light_view).to_cols_array_2d(),
            camera_pos: camera.eye.extend(1.0).into(),
            key: light(&KEY),
            fill: light(&FILL),
            rim: light(&RIM),
            sky: SKY,
            ground: GROUND,
            // Offsetting along the normal by ~1.5 texels and biasing depth by ~1 texel's depth
            // removes self-shadowing acne without visibly detaching shadows.
            shadow: [
                1.5 * texel_world,
                1.0 / SHADOW_MAP_SIZE as f32,
                texel_world / (4.0 * r),
                if shadows { 1.0 } else { 0.0 },
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_block_matches_the_wgsl_struct_size() {
        // 3 mat4 (192) + camera (16) + 3 lights (96) + sky, ground, shadow (48).
        assert_eq!(std::mem::size_of::<Globals>(), 352);
    }

    #[test]
    fn key_light_comes_from_the_upper_left_and_its_map_holds_the_bounds() {
        let camera = Camera::look_at(Vec3::Z * 5.0, Vec3::ZERO, 30.0);
        let bounds = ShadowBounds::of_box(Vec3::splat(-1.0), Vec3::splat(1.0));
        let g = Globals::new(&camera, 1.0, bounds, true);
        let clip = Mat4::from_cols_array_2d(&g.view_proj) * Vec3::ZERO.extend(1.0);
        assert!((clip.x / clip.w).abs() < 1e-6);
        assert!(g.key.dir[2] > 0.0 && g.key.dir[1] > 0.0 && g.key.dir[0] < 0.0);
        let light = Mat4::from_cols_array_2d(&g.light_view_proj);
        for corner in [
            Vec3::splat(-1.0),
            Vec3::splat(1.0),
            Vec3::new(1.0, -1.0, 1.0),
        ] {
            let p = light * corner.extend(1.0);
            assert!(p.x.abs() <= 1.0 && p.y.abs() <= 1.0, "{corner} → {p}");
            assert!(p.z > 0.0 && p.z < 1.0, "{corner} → {p}");
        }
        assert_eq!(g.shadow[3], 1.0);
    }
}

// Shadow-map pass: depth of the posed mesh as seen from the key light (orthographic), no
// fragment stage. The lit pass compares against it so lids shade the eyes and the nose the cheek.

struct Light {
    // Unit direction from the surface toward the light, world space (w unused).
    dir: vec4<f32>,
    // Linear RGB radiance scale (w: diffuse wrap, 0 = Lambert, 0.5 = very soft).
    color: vec4<f32>,
};

// Mirrors `Globals` in src/render/lights.rs; identical in every shader (a unit test checks).
struct Globals {
    view_proj: mat4x4<f32>,
    view: mat4x4<f32>,
    light_view_proj: mat4x4<f32>,
    camera_pos: vec4<f32>,
    key: Light,
    fill: Light,
    rim: Light,
    sky: vec4<f32>,
    ground: vec4<f32>,
    // x: normal offset, y: shadow-map texel (uv), z: depth bias, w: 1 when shadows are on.
    shadow: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

@vertex
fn vs_main(@location(0) position: vec3<f32>) -> @builtin(position) vec4<f32> {
    return globals.light_view_proj * vec4<f32>(position, 1.0);
}

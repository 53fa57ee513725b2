// Shared by every facevo shader (prepended at build time by src/render/pipeline.rs): the
// uniform block. Mirrors `Globals` in src/render/lights.rs.

struct Light {
    // Unit direction from the surface toward the light, world space (w unused).
    dir: vec4<f32>,
    // Linear RGB radiance scale (w: diffuse wrap, 0 = Lambert, 0.5 = very soft).
    color: vec4<f32>,
};

// Mirrors `Globals` in src/render/lights.rs (same field order and sizes).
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

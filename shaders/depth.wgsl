// Depth pass: view-space distance along the camera axis, one f32 per pixel, no MSAA
// (depth must not be averaged across an edge). Shares the lit pass's uniform layout.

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

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) view_depth: f32,
};

@vertex
fn vs_main(@location(0) position: vec3<f32>) -> VertexOut {
    var out: VertexOut;
    out.clip = globals.view_proj * vec4<f32>(position, 1.0);
    // Right-handed view space looks down -z.
    out.view_depth = -(globals.view * vec4<f32>(position, 1.0)).z;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.view_depth, 0.0, 0.0, 0.0);
}

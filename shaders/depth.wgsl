// Depth pass: view-space distance along the camera axis, one f32 per pixel, no MSAA
// (depth must not be averaged across an edge). Shares the lit pass's uniform layout.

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

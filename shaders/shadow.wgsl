// Shadow-map pass: depth of the posed mesh as seen from the key light (orthographic), no
// fragment stage. The lit pass compares against it so lids shade the eyes and the nose the cheek.

@vertex
fn vs_main(@location(0) position: vec3<f32>) -> @builtin(position) vec4<f32> {
    return globals.light_view_proj * vec4<f32>(position, 1.0);
}

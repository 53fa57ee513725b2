// Lit mesh pass: key/fill/rim lights with wrapped diffuse for skin and gloss-driven specular.
// Everything here is linear light; the Rgba8UnormSrgb target does the sRGB encoding.

@group(1) @binding(0) var shadow_map: texture_depth_2d;
@group(1) @binding(1) var shadow_sampler: sampler_comparison;
// Textured parts only (`vs_textured` / `fs_textured`): the part's albedo image, sRGB, mip-mapped.
@group(2) @binding(0) var albedo_map: texture_2d<f32>;
@group(2) @binding(1) var albedo_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // rgb: linear albedo, a: gloss 0 (matte skin) … 1 (wet eyes, lips).
    @location(2) albedo_gloss: vec4<f32>,
    // Fold depth of this pose, 0 smooth … 1 deepest (compressed skin along a wrinkle line).
    @location(3) crease: f32,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) albedo_gloss: vec4<f32>,
};

// A textured part's vertex: the same, with its image coordinates.
struct TexturedOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) albedo_gloss: vec4<f32>,
    @location(3) uv: vec2<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    return vertex(v);
}

@vertex
fn vs_textured(v: VertexIn, @location(4) uv: vec2<f32>) -> TexturedOut {
    let plain = vertex(v);
    return TexturedOut(plain.clip, plain.world, plain.normal, plain.albedo_gloss, uv);
}

fn vertex(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = globals.view_proj * vec4<f32>(v.position, 1.0);
    out.world = v.position;
    out.normal = v.normal;
    // A fold is darker (the skin in it faces away and shadows itself) and less glossy.
    let fold = 1.0 - 0.55 * clamp(v.crease, 0.0, 1.0);
    out.albedo_gloss = vec4<f32>(v.albedo_gloss.rgb * fold, v.albedo_gloss.a * fold);
    return out;
}

fn wrapped_diffuse(n: vec3<f32>, l: vec3<f32>, wrap: f32) -> f32 {
    return max((dot(n, l) + wrap) / (1.0 + wrap), 0.0);
}

// x⁵ by multiplication: `pow` is exp2(5·log2 x), two polynomial approximations per call on
// lavapipe, whose fragment shader runs on a whole 4×4 block for every tiny triangle.
fn fifth(x: f32) -> f32 {
    let x2 = x * x;
    return x2 * x2 * x;
}

// Energy-normalised Blinn-Phong with Schlick Fresnel: broad and faint on matte skin, tight and
// bright on glossy eyes and lips.
fn specular(n: vec3<f32>, l: vec3<f32>, v: vec3<f32>, gloss: f32) -> f32 {
    let h = normalize(l + v);
    let exponent = mix(12.0, 400.0, gloss * gloss);
    let norm = (exponent + 8.0) / (8.0 * 3.14159265);
    let f0 = mix(0.02, 0.06, gloss);
    let fresnel = f0 + (1.0 - f0) * fifth(1.0 - max(dot(h, v), 0.0));
    let strength = mix(0.15, 1.0, gloss);
    return strength * fresnel * norm * pow(max(dot(n, h), 0.0), exponent) * max(dot(n, l), 0.0);
}

fn light_contribution(light: Light, n: vec3<f32>, v: vec3<f32>, albedo: vec3<f32>, gloss: f32) -> vec3<f32> {
    let l = light.dir.xyz;
    let diffuse = albedo * wrapped_diffuse(n, l, light.color.w);
    return light.color.rgb * (diffuse + vec3<f32>(specular(n, l, v, gloss)));
}

// Fraction of the key light reaching `world` (0 in shadow … 1 lit): 3×3 percentage-closer
// filtering of the shadow map with bilinear compares, for soft edges at 256 px. Points outside
// the map are lit.
//
// Nine bilinear compares one texel apart weigh the 4×4 texels around `uv` by [1 − f, 1, 1, f]
// per axis (f: the sample's fraction between texel centres), divided by 9. Each pair of those
// texels is one bilinear compare with its position moved between them and its result scaled:
// (1 − f, 1) = (2 − f)·bilinear at 1/(2 − f), (1, f) = (1 + f)·bilinear at f/(1 + f). So four
// compares give the same filter as nine (same pixels within rounding; with x⁵ below, 6 % less
// CPU per frame, docs/performance.md).
fn key_visibility(world: vec3<f32>, n: vec3<f32>) -> f32 {
    if (globals.shadow.w == 0.0) {
        return 1.0;
    }
    // Offset toward the light's side of the surface: no self-shadowing acne.
    let towards = select(-n, n, dot(n, globals.key.dir.xyz) >= 0.0);
    let p = globals.light_view_proj * vec4<f32>(world + towards * globals.shadow.x, 1.0);
    let ndc = p.xyz / p.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if (any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) || ndc.z > 1.0) {
        return 1.0;
    }
    let reference = ndc.z - globals.shadow.z;
    let size = 1.0 / globals.shadow.y;
    let x = uv * size - vec2<f32>(0.5);
    let i = floor(x);
    let f = x - i;
    let wa = vec2<f32>(2.0) - f;
    let wb = vec2<f32>(1.0) + f;
    // Texel k's centre is at uv (k + 0.5) / size.
    let pa = (i - vec2<f32>(0.5) + vec2<f32>(1.0) / wa) * globals.shadow.y;
    let pb = (i + vec2<f32>(1.5) + f / wb) * globals.shadow.y;
    let lit = wa.x * wa.y * textureSampleCompareLevel(shadow_map, shadow_sampler, pa, reference)
        + wb.x * wa.y * textureSampleCompareLevel(shadow_map, shadow_sampler, vec2<f32>(pb.x, pa.y), reference)
        + wa.x * wb.y * textureSampleCompareLevel(shadow_map, shadow_sampler, vec2<f32>(pa.x, pb.y), reference)
        + wb.x * wb.y * textureSampleCompareLevel(shadow_map, shadow_sampler, pb, reference);
    return lit / 9.0;
}

// Keeps values up to 0.8 as they are and rolls brighter ones off smoothly toward 1, so a
// brightly lit cheek keeps its shape instead of clipping flat.
fn highlight_shoulder(c: vec3<f32>) -> vec3<f32> {
    let knee = 0.8;
    let over = max(c - vec3<f32>(knee), vec3<f32>(0.0));
    let rolled = vec3<f32>(knee) + (1.0 - knee) * (vec3<f32>(1.0) - exp(-over / (1.0 - knee)));
    return select(c, rolled, c > vec3<f32>(knee));
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    return lit(in.world, in.normal, in.albedo_gloss.rgb, in.albedo_gloss.a, front);
}

// The vertex colour times the image: a part's own colours tint its texture (white: the
// image as it is).
@fragment
fn fs_textured(in: TexturedOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let image = textureSample(albedo_map, albedo_sampler, in.uv).rgb;
    return lit(in.world, in.normal, in.albedo_gloss.rgb * image, in.albedo_gloss.a, front);
}

// The shaded colour of a surface point (linear light, before the sRGB target's encoding).
fn lit(world: vec3<f32>, normal: vec3<f32>, albedo: vec3<f32>, gloss_in: f32, front: bool) -> vec4<f32> {
    var n = normalize(normal);
    // Open meshes (mouth cavity, single-sided test shapes) are lit from whichever side shows.
    if (!front) {
        n = -n;
    }
    let v = normalize(globals.camera_pos.xyz - world);
    let gloss = clamp(gloss_in, 0.0, 1.0);

    let hemisphere = mix(globals.ground.rgb, globals.sky.rgb, n.y * 0.5 + 0.5);
    var color = albedo * hemisphere;
    // Cast shadows only where the surface faces the key light: near the terminator the wrapped
    // diffuse stays soft instead of being cut off by the surface's own shadow.
    let facing = smoothstep(0.0, 0.25, dot(n, globals.key.dir.xyz));
    let visibility = mix(1.0, key_visibility(world, n), facing);
    color += visibility * light_contribution(globals.key, n, v, albedo, gloss);
    color += light_contribution(globals.fill, n, v, albedo, gloss);
    // The rim light sits behind the head: keep only its grazing part so it outlines the silhouette.
    let g = 1.0 - max(dot(n, v), 0.0);
    let grazing = g * g;
    color += grazing * light_contribution(globals.rim, n, v, albedo, gloss);
    return vec4<f32>(highlight_shoulder(color), 1.0);
}

// Particles as instanced quads drawn as discs. Colour from the colour maps' lookup tables
// (viridis, or blue-white-red for signed fields); walls grey, open-boundary buffers faded. Twin structs: src/render/mod.rs (Uniforms, Instance).

struct Uniforms {
    // NDC = (pos - center) * scale
    center: vec2<f32>,
    scale: vec2<f32>,
    // smallest disc radius in NDC (keeps sub-pixel particles visible)
    min_radius: vec2<f32>,
    // value range mapped to [0, 1]
    range: vec2<f32>,
    colormap: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
};

struct Instance {
    @location(0) pos: vec2<f32>,
    @location(1) radius: f32,
    @location(2) value: f32,
    @location(3) kind: u32,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) local: vec2<f32>,
    @location(1) value: f32,
    @location(2) @interpolate(flat) kind: u32,
};

@group(0) @binding(0) var<uniform> u: Uniforms;

// The colour maps' lookup tables, 256 entries per map, map k at [256 k, 256 k + 255]
// (src/colormap.rs, ColorMap::shader_lut), interpolated as ColorMap::rgb does.
@group(0) @binding(1) var<uniform> lut: array<vec4<f32>, 512>;

fn colour(map: u32, t: f32) -> vec3<f32> {
    let x = clamp(t, 0.0, 1.0) * 255.0;
    let i = min(u32(floor(x)), 255u);
    let j = min(i + 1u, 255u);
    let base = min(map, 1u) * 256u;
    return mix(lut[base + i].rgb, lut[base + j].rgb, x - f32(i));
}

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, inst: Instance) -> VsOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let c = corners[vi];
    let r_ndc = max(inst.radius * u.scale, u.min_radius);
    let p = (inst.pos - u.center) * u.scale + c * r_ndc;
    var out: VsOut;
    out.clip = vec4<f32>(p, 0.0, 1.0);
    out.local = c;
    out.value = inst.value;
    out.kind = inst.kind;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    if (dot(in.local, in.local) > 1.0) {
        discard;
    }
    if (in.kind == 1u) {
        return vec4<f32>(0.45, 0.45, 0.48, 1.0);
    }
    let span = max(u.range.y - u.range.x, 1e-30);
    let t = clamp((in.value - u.range.x) / span, 0.0, 1.0);
    if (in.kind == 2u) {
        // Open-boundary buffer: the field's colour, faded towards the background.
        return vec4<f32>(mix(colour(u.colormap, t), vec3<f32>(0.07, 0.07, 0.09), 0.55), 1.0);
    }
    return vec4<f32>(colour(u.colormap, t), 1.0);
}

// Particles as instanced quads drawn as discs. Colour from a colour-map polynomial (viridis) or
// a blue-white-red diverging map; walls grey. Twin structs: src/render/mod.rs (Uniforms, Instance).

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

fn viridis(t: f32) -> vec3<f32> {
    let c0 = vec3<f32>(0.2777273, 0.0054073, 0.3340998);
    let c1 = vec3<f32>(0.1050930, 1.4046135, 1.3845902);
    let c2 = vec3<f32>(-0.3308618, 0.2148476, 0.0950952);
    let c3 = vec3<f32>(-4.6342305, -5.7991010, -19.3324410);
    let c4 = vec3<f32>(6.2282699, 14.1799334, 56.6905526);
    let c5 = vec3<f32>(4.7763850, -13.7451454, -65.3530326);
    let c6 = vec3<f32>(-5.4354559, 4.6458526, 26.3124352);
    return clamp(c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * (c5 + t * c6))))), vec3<f32>(0.0), vec3<f32>(1.0));
}

fn diverging(t: f32) -> vec3<f32> {
    let blue = vec3<f32>(0.230, 0.299, 0.754);
    let white = vec3<f32>(0.865, 0.865, 0.865);
    let red = vec3<f32>(0.706, 0.016, 0.150);
    if (t < 0.5) {
        return mix(blue, white, t * 2.0);
    }
    return mix(white, red, (t - 0.5) * 2.0);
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
    var rgb: vec3<f32>;
    if (u.colormap == 1u) {
        rgb = diverging(t);
    } else {
        rgb = viridis(t);
    }
    return vec4<f32>(rgb, 1.0);
}

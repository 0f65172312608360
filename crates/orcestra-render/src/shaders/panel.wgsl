// World-space panel quads: a texture (an egui painter's output, premultiplied alpha,
// sRGB-encoded storage) on a rectangle in the world, unlit, double-sided.

struct PanelIn {
    @location(0) position: vec3<f32>,
    @location(1) uv: vec2<f32>,
};

struct PanelOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@group(1) @binding(0) var panel_texture: texture_2d<f32>;
@group(1) @binding(1) var panel_sampler: sampler;

@vertex
fn vs_panel(v: PanelIn, @builtin(view_index) view_index: u32) -> PanelOut {
    var out: PanelOut;
    out.clip = globals.clip_from_world[view_index] * vec4<f32>(v.position, 1.0);
    out.uv = v.uv;
    return out;
}

@fragment
fn fs_panel(in: PanelOut) -> @location(0) vec4<f32> {
    let c = textureSample(panel_texture, panel_sampler, in.uv);
    // Fully transparent texels neither colour nor occlude (the pass writes depth).
    if (c.a < 1.0 / 512.0) {
        discard;
    }
    // Premultiplied in, premultiplied out; the encoding applies to the straight colour.
    let straight = c.rgb / c.a;
    return vec4<f32>(encode(straight) * c.a, c.a);
}

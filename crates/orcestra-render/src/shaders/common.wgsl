// Shared by every orcestra shader: the per-frame globals and the colour output.
//
// Vertex shaders take the view-index builtin as their last parameter, written exactly
// `, @builtin(view_index) view_index: u32`, and index the per-view arrays with it. One source serves both renderers: the multiview (stereo) one compiles it as is;
// the mono one has that parameter removed and `const view_index: u32 = 0u;` prepended
// (pipelines.rs, `shader_source`), so it needs no MULTIVIEW feature.

struct Globals {
    // Per view (0: left eye or the only view, 1: right eye): clip space from world
    // (projection · view_from_world; the world is z up).
    clip_from_world: array<mat4x4<f32>, 2>,
    // Per view: eye position, world (w unused).
    eye_world: array<vec4<f32>, 2>,
    // Unit direction towards the sun, world (w unused).
    light_dir: vec4<f32>,
    // x: ambient, y: diffuse, z: specular strength, w: 1 when the target is not sRGB
    // (the shader then encodes sRGB itself).
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let lo = x * 12.92;
    let hi = 1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, x <= vec3<f32>(0.0031308));
}

// Linear colour → what the target stores.
fn encode(rgb: vec3<f32>) -> vec3<f32> {
    if (globals.params.w > 0.5) {
        return linear_to_srgb(rgb);
    }
    return rgb;
}

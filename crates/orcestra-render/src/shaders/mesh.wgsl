// Instanced, lit meshes (opaque and translucent passes share this shader).

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct InstanceIn {
    // World from mesh, by columns (scale included).
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    // Normal matrix (inverse transpose of the 3×3 part), by columns.
    @location(6) n0: vec4<f32>,
    @location(7) n1: vec4<f32>,
    @location(8) n2: vec4<f32>,
    // Linear colour, straight alpha.
    @location(9) color: vec4<f32>,
    // x: how much the light shades it (1 lit, 0 flat).
    @location(10) extra: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) shading: f32,
    // Eye position of this view, world (the same for every vertex).
    @location(4) @interpolate(flat) eye: vec3<f32>,
};

@vertex
fn vs_main(v: VertexIn, i: InstanceIn, @builtin(view_index) view_index: u32) -> VertexOut {
    let model = mat4x4<f32>(i.m0, i.m1, i.m2, i.m3);
    let nmat = mat3x3<f32>(i.n0.xyz, i.n1.xyz, i.n2.xyz);
    let world = model * vec4<f32>(v.position, 1.0);
    var out: VertexOut;
    out.clip = globals.clip_from_world[view_index] * world;
    out.world_pos = world.xyz;
    out.normal = nmat * v.normal;
    out.color = i.color;
    out.shading = i.extra.x;
    out.eye = globals.eye_world[view_index].xyz;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let to_eye = normalize(in.eye - in.world_pos);
    var n = in.normal;
    let len = length(n);
    if (len > 1e-12) {
        n = n / len;
    } else {
        n = to_eye;
    }
    // Two-sided: light the side that faces the viewer (vendor meshes are not always
    // consistently wound, mirrored links flip their winding).
    if (dot(n, to_eye) < 0.0) {
        n = -n;
    }
    let l = globals.light_dir.xyz;
    let diffuse = max(dot(n, l), 0.0);
    // Sky above, darker ground below (world z up).
    let hemi = mix(0.6, 1.0, 0.5 * n.z + 0.5);
    let h = normalize(l + to_eye);
    let spec = pow(max(dot(n, h), 0.0), 48.0) * globals.params.z;
    let lit = in.color.rgb * (globals.params.x * hemi + globals.params.y * diffuse) + vec3<f32>(spec);
    let rgb = mix(in.color.rgb, lit, in.shading);
    return vec4<f32>(encode(rgb), in.color.a);
}

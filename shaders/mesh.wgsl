// mesh.wgsl — vertex and fragment entry points of the three shading modes. Composed after
// lighting.wgsl (src/gpu/shader.rs), whose structs and functions it uses.
//
// Symbols                 | meaning                                          | space
// ------------------------|--------------------------------------------------|----------------------
// frame    @group(0) @b(0)| Frame uniform                                    | camera-relative world
// lights   @group(0) @b(1)| uniform array<Light, 256>: directional, point,  | camera-relative world
//                         | spot (sorted)                                    |
// light_table @g(0) @b(2) | storage: counts per kind, then the lights past   | camera-relative world
//                         | the uniform array                                |
// light_counts()          | (directional, point, spot) light counts          | —
// light_at(i)             | light i of the sorted list, from either array    | —
// object   @group(1) @b(0)| Object uniform (dynamic offset per object)       | model → cam-rel world
// illuminate(p, n, tint)  | ambient + Σ lights, tone mapped; tint × k_a, k_d  | camera-relative world
// tone_map(c)             | clamp / Reinhard / nothing, as frame.tone_map says| —
// vs_flat / fs_flat       | flat: model once per polygon, at its centroid     | inputs: model space
//                         | with its plane's normal; @interpolate(flat)      |
// vs_gouraud / fs_gouraud | Gouraud: model per vertex, colours interpolated;  | inputs: model space
//                         | front and back colours, chosen by front_facing   |
// vs_phong / fs_phong     | Phong: normal interpolated, model per pixel       | inputs: model space
// phong_normal(w, n, ff)  | interpolated normal, or the geometric one if zero | camera-relative world
// target_value(c)         | what a fragment writes: c (and alpha 1), within   | —
//                         | half's range on a half-float target (target_half) |
// target_bits(c)          | the f32 bit pattern of target_value(c), for a     | —
//                         | Rgba32Uint target (fs_*_bits, target_bits)        |
//
// Vertex inputs: smooth meshes (Gouraud, Phong) give @location(0) position, @location(1) averaged
// normal; faceted meshes (flat) give @location(0) position, @location(1) polygon normal,
// @location(2) polygon centroid — each polygon's vertices carry the same normal and centroid.
// With vertex colours, a second buffer gives @location(3) colour (flat: the polygon's mean).
//
// Fragment entry points come in two forms: `fs_*` writes the colour, `fs_*_bits` (target_bits)
// its f32 bit pattern into a Rgba32Uint target. That is the float target where the adapter cannot
// render to Rgba32Float (wgpu's GL backend): the bits are read back as f32, exactly.
//
// Specialisation features used here (see lighting.wgsl): lights_overflow, ambient,
// directional(_single, _many), point(_single, _many), spot(_single, _many), two_sided, vertex_color, tone_clamp, tone_reinhard, mode_flat, mode_gouraud, mode_phong, target_half, target_bits.

@group(0) @binding(0) var<uniform> frame: Frame;
//#if directional || point || spot
// Lights sorted directional, point, spot (src/gpu/uniforms.rs). A uniform array, not a storage
// one: lavapipe reads an element of a uniform array with one load per component for the whole
// SIMD group, where a storage array costs a gather per lane (16 lights at 720p: 30 % faster).
@group(0) @binding(1) var<uniform> lights: array<Light, UNIFORM_LIGHTS>;

// Uniform values never decide a branch. lavapipe (Mesa 22.3) "inlines" a uniform that decides an
// `if` or a loop: on every draw it compiles the stage again with the value as a constant, and it
// never frees the copy. Measured with a vertex-lit (Gouraud or flat) cube: 145 KB leaked a draw,
// 0.75 MB a frame for the demo scene, for as long as the scene is drawn. Values in a storage
// buffer are never inlined, so the light counts live here, and the other uniform choices
// (tone map, specular form, spot or point) are selects. tests/soak.rs holds memory to this.
struct LightTable {
    counts: vec4<u32>,        // x: directional, y: point, z: spot lights; w: unused (0)
    more: array<Light>,       // lights UNIFORM_LIGHTS.. of the sorted list (lights_overflow)
}
@group(0) @binding(2) var<storage, read> light_table: LightTable;

// How many lights of each kind: directional (first in the sorted list), point, spot.
fn light_counts() -> vec3<u32> {
    return light_table.counts.xyz;
}

// Light `i` of the sorted list.
fn light_at(i: u32) -> Light {
    //#if lights_overflow
    if (i >= UNIFORM_LIGHTS) {
        return light_table.more[i - UNIFORM_LIGHTS];
    }
    //#endif
    return lights[i];
}
//#endif
@group(1) @binding(0) var<uniform> object: Object;

fn to_world(p: vec3<f32>) -> vec3<f32> {
    return (object.model * vec4<f32>(p, 1.0)).xyz;
}

fn normal_to_world(n: vec3<f32>) -> vec3<f32> {
    return safe_normalize((object.normal_matrix * vec4<f32>(n, 0.0)).xyz);
}

// The whole equation at `p` with unit normal `n`; `tint` (the vertex colour, or 1) multiplies the
// material's k_a and k_d.
fn illuminate(p: vec3<f32>, n: vec3<f32>, tint: vec3<f32>) -> vec3<f32> {
    let v = safe_normalize(-p);
    let form = frame.specular_form;
    var obj = object;
    obj.ka = vec4<f32>(obj.ka.rgb * tint, obj.ka.a);
    obj.kd = vec4<f32>(obj.kd.rgb * tint, obj.kd.a);
    var color = vec3<f32>(0.0);
    //#if directional || point || spot
    let counts = light_counts();
    //#endif
    //#if ambient
    color = frame.ambient.rgb * obj.ka.rgb;
    //#endif
    // Each kind's first light is peeled off its loop (`*_single`); a variant for exactly one light
    // of a kind keeps only that, one for several only the loop (`*_many`), and the general shader
    // both, the loop starting after the peeled light. On lavapipe a loop over the storage array
    // costs about a sixth of a one-light Phong frame that the straight-line code does not.
    //#if directional
    var next_directional = 0u;
    //#if directional_single
    if (counts.x > 0u) {
        color = color + directional_contribution(light_at(0u), obj, form, n, v);
        next_directional = 1u;
    }
    //#endif
    //#if directional_many
    for (var i = next_directional; i < counts.x; i = i + 1u) {
        color = color + directional_contribution(light_at(i), obj, form, n, v);
    }
    //#endif
    //#endif
    //#if point
    let first_point = counts.x;
    var next_point = 0u;
    //#if point_single
    if (counts.y > 0u) {
        color = color + positional_contribution(light_at(first_point), obj, form, p, n, v);
        next_point = 1u;
    }
    //#endif
    //#if point_many
    for (var i = next_point; i < counts.y; i = i + 1u) {
        color = color + positional_contribution(light_at(first_point + i), obj, form, p, n, v);
    }
    //#endif
    //#endif
    //#if spot
    let first_spot = counts.x + counts.y;
    var next_spot = 0u;
    //#if spot_single
    if (counts.z > 0u) {
        color = color + positional_contribution(light_at(first_spot), obj, form, p, n, v);
        next_spot = 1u;
    }
    //#endif
    //#if spot_many
    for (var i = next_spot; i < counts.z; i = i + 1u) {
        color = color + positional_contribution(light_at(first_spot + i), obj, form, p, n, v);
    }
    //#endif
    //#endif
    return tone_map(color);
}

// Brings a lit value into the output range: clamp (the model's rule), Reinhard, or nothing (HDR).
fn tone_map(c: vec3<f32>) -> vec3<f32> {
    var out = c;
    //#if tone_reinhard
    out = select(out, c / (vec3<f32>(1.0) + c), frame.tone_map == TONE_REINHARD);
    //#endif
    //#if tone_clamp
    out = select(out, clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)), frame.tone_map == TONE_CLAMP);
    //#endif
    return out;
}

// The value a fragment writes for colour `c`. A half-float target holds at most 65504: larger
// values (HDR with tone_map = "none") are clamped to it instead of becoming infinity.
fn target_value(c: vec3<f32>) -> vec4<f32> {
    var v = c;
    //#if target_half
    v = clamp(v, vec3<f32>(-65504.0), vec3<f32>(65504.0));
    //#endif
    return vec4<f32>(v, 1.0);
}

//#if target_bits
// target_value(c) as its f32 bit pattern, for a Rgba32Uint target.
fn target_bits(c: vec3<f32>) -> vec4<u32> {
    return bitcast<vec4<u32>>(target_value(c));
}
//#endif

// Whether the fragment shows the side the normals point to (the model matrix may flip winding).
fn shows_front(front_facing: bool) -> bool {
    return front_facing == (object.facing.x > 0.0);
}

//#if mode_flat
struct FlatOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) color: vec3<f32>,
}

@vertex
fn vs_flat(
    @location(0) position: vec3<f32>,
    @location(1) face_normal: vec3<f32>,
    @location(2) face_center: vec3<f32>,
    //#if vertex_color
    @location(3) color: vec3<f32>,
    //#endif
) -> FlatOut {
    var tint = vec3<f32>(1.0);
    //#if vertex_color
    tint = color;
    //#endif
    let p = to_world(position);
    let c = to_world(face_center);
    var n = normal_to_world(face_normal);
    // A plane is seen from one side only: light the side that faces the eye.
    if (dot(n, -c) < 0.0) {
        n = -n;
    }
    var out: FlatOut;
    out.clip = frame.view_proj * vec4<f32>(p, 1.0);
    out.color = illuminate(c, n, tint);
    return out;
}

@fragment
fn fs_flat(in: FlatOut) -> @location(0) vec4<f32> {
    return target_value(in.color);
}

//#if target_bits
@fragment
fn fs_flat_bits(in: FlatOut) -> @location(0) vec4<u32> {
    return target_bits(in.color);
}
//#endif
//#endif

//#if mode_gouraud
struct GouraudOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) front: vec3<f32>,
    @location(1) back: vec3<f32>,
}

@vertex
fn vs_gouraud(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    //#if vertex_color
    @location(3) color: vec3<f32>,
    //#endif
) -> GouraudOut {
    var tint = vec3<f32>(1.0);
    //#if vertex_color
    tint = color;
    //#endif
    let p = to_world(position);
    let n = normal_to_world(normal);
    var out: GouraudOut;
    out.clip = frame.view_proj * vec4<f32>(p, 1.0);
    out.front = illuminate(p, n, tint);
    out.back = out.front;
    //#if two_sided
    out.back = illuminate(p, -n, tint);
    //#endif
    return out;
}

fn gouraud_color(in: GouraudOut, front_facing: bool) -> vec3<f32> {
    return select(in.back, in.front, shows_front(front_facing));
}

@fragment
fn fs_gouraud(in: GouraudOut, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    return target_value(gouraud_color(in, front_facing));
}

//#if target_bits
@fragment
fn fs_gouraud_bits(in: GouraudOut, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<u32> {
    return target_bits(gouraud_color(in, front_facing));
}
//#endif
//#endif

//#if mode_phong
struct PhongOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    //#if vertex_color
    @location(2) tint: vec3<f32>,
    //#endif
}

@vertex
fn vs_phong(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    //#if vertex_color
    @location(3) color: vec3<f32>,
    //#endif
) -> PhongOut {
    let p = to_world(position);
    var out: PhongOut;
    //#if vertex_color
    out.tint = color;
    //#endif
    out.clip = frame.view_proj * vec4<f32>(p, 1.0);
    out.world = p;
    out.normal = normal_to_world(normal);
    return out;
}

// The unit normal to light a Phong fragment with: the interpolated normal, flipped on back faces,
// or the geometric normal facing the eye where the interpolated one vanishes.
// Without `geometric_normal` (a closed mesh seen from outside whose vertex normals all agree
// with their faces, src/gpu/mesh_buffers.rs) only front faces are drawn and the interpolated
// normal can neither vanish nor turn away from them: the fallback is left out.
fn phong_normal(world: vec3<f32>, normal: vec3<f32>, front_facing: bool) -> vec3<f32> {
    let len = length(normal);
    var n = normal / max(len, 1e-30);
    //#if geometric_normal
    var geometric = safe_normalize(cross(dpdx(world), dpdy(world)));
    if (dot(geometric, -world) < 0.0) {
        geometric = -geometric;
    }
    if (len <= 1e-6) {
        return geometric;
    }
    n = select(-n, n, shows_front(front_facing));
    // An interpolated normal turned away from the visible side (bad input normals, or a sliver at
    // a silhouette) would light the surface from behind: use the geometric normal instead.
    if (dot(n, geometric) < 0.0) {
        return geometric;
    }
    //#endif
    return n;
}

fn phong_color(in: PhongOut, front_facing: bool) -> vec3<f32> {
    var tint = vec3<f32>(1.0);
    //#if vertex_color
    tint = in.tint;
    //#endif
    return illuminate(in.world, phong_normal(in.world, in.normal, front_facing), tint);
}

@fragment
fn fs_phong(in: PhongOut, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    return target_value(phong_color(in, front_facing));
}

//#if target_bits
@fragment
fn fs_phong_bits(in: PhongOut, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<u32> {
    return target_bits(phong_color(in, front_facing));
}
//#endif
//#endif

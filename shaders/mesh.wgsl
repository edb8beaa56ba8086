// mesh.wgsl — vertex and fragment entry points of the three shading modes. Composed after
// lighting.wgsl and shadow_maps.wgsl, and before maps.wgsl (src/gpu/variants/sources.rs), whose
// structs and functions it uses (the texture maps, emission and alpha are in maps.wgsl).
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
// shadowed(light,i,p,n,c) | term c × V where light i has a map and c ≠ 0      | camera-relative world
//                         | (term_visibility: V itself, 1 without a map)     |
// tinted(tint)            | the object's material, tint × k_a, k_d            | —
// illuminate(p, n, tint)  | ambient + Σ lights, tone mapped; tint × k_a, k_d  | camera-relative world
// light_sum(p, n, obj)    | ambient + Σ lights for material obj, not tone     | camera-relative world
//                         | mapped                                            |
// tone_map(c)             | clamp / Reinhard / nothing, as frame.tone_map says| —
// vs_flat / fs_flat       | flat: model once per polygon, at its centroid     | inputs: model space
//                         | with its plane's normal; @interpolate(flat)      |
// vs_gouraud / fs_gouraud | Gouraud: model per vertex, colours interpolated;  | inputs: model space
//                         | front and back colours, chosen by front_facing   |
// vs_phong / fs_phong     | Phong: normal interpolated, model per pixel       | inputs: model space
// phong_normal(w, n, ff)  | interpolated normal, or the geometric one if zero | camera-relative world
// screen_w                | screen: clip w, beside varyings multiplied by it  | clip space w
//                         | (screen_space.wgsl)                               |
// target_value(c)         | what a fragment writes: c (and alpha 1), within   | —
//                         | half's range on a half-float target (target_half) |
// target_bits(c)          | the f32 bit pattern of target_value(c), for a     | —
//                         | Rgba32Uint target (fs_*_bits, target_bits)        |
//
// Vertex inputs: smooth meshes (Gouraud, Phong) give @location(0) position, @location(1) averaged
// normal; faceted meshes (flat) give @location(0) position, @location(1) polygon normal,
// @location(2) polygon centroid — each polygon's vertices carry the same normal and centroid.
// With vertex colours, a second buffer gives @location(3) colour (flat: the polygon's mean).
// With texture maps (`textured`), the next buffer gives @location(4) texture coordinates (per
// corner for flat; the smooth vertices are split where coordinates differ across a seam). With a
// normal map (`normal_map`, Phong only), the next gives @location(5) the MikkTSpace tangent
// (xyz, and w the bitangent's sign).
// Interpolated values are declared @interpolate(perspective) (perspective-correct). A variant for
// `interpolation = "screen"` (`screen`) interpolates them linearly in screen space without
// @interpolate(linear), which GLES lacks: the vertex stage sends each value multiplied by its clip
// w, and w itself (screen_w); the ratio of the two perspective-correct interpolants is the
// screen-linear one, exactly up to rounding where the near plane clips nothing (*_to_screen,
// *_from_screen in screen_space.wgsl).
//
// Fragment entry points come in two forms: `fs_*` writes the colour, `fs_*_bits` (target_bits)
// its f32 bit pattern into a Rgba32Uint target. That is the float target where the adapter cannot
// render to Rgba32Float (wgpu's GL backend): the bits are read back as f32, exactly.
//
// Shadows (`shadows`): every light's term is multiplied by its visibility V, evaluated where the
// mode evaluates the model: per polygon (flat, at the centroid), per vertex (Gouraud), per pixel
// (Phong). Maps are read by level-0 depth comparisons (`visibility`), valid in the vertex stage
// and in non-uniform control flow (the light loops). A variant without `shadows` has none.
// The visibility term (`term_visibility`, src/gpu/terms.rs): each light's term is V itself,
// where the mode evaluates the model (1 for a light without a map), not multiplied by any map;
// drawn for one light without ambient light or emission, the image is that light's V.
//
// Emission (`emissive`): k_e is added to the sum before the tone map in every mode, times its
// map (`map_ke`) per pixel. A mask (`alpha_mask`): each fragment's alpha, opacity × the k_d
// map's alpha at the pixel, is compared with the cutoff in every mode, and below it the
// fragment is discarded. A blend (`alpha_blend`) writes the alpha with the colour, and the
// pipeline blends it over the target (src α + dst (1 − α)).
//
// Specialisation features used here (see lighting.wgsl): shadows, lights_overflow, ambient,
// directional(_single, _many), point(_single, _many), spot(_single, _many), two_sided, vertex_color, screen, map_ka, map_kd, map_ks, map_ke, textured, emissive, alpha_mask, alpha_blend, normal_map, tone_clamp, tone_reinhard, mode_flat, mode_gouraud, mode_phong, target_half, target_bits, term_visibility.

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
// Light `i`'s term `c` at p, n times its visibility: only where it has a map and lights the
// point at all (outside a spot's cone, behind the surface, the map is never read; within the
// noise on shadows-720p, where most lit pixels need it). Unchanged in a variant without shadows.
// The visibility term (`term_visibility`): V itself, on every surface, 1 where the light has no
// map, and `c` is not used.
fn shadowed(light: Light, i: u32, p: vec3<f32>, n: vec3<f32>, c: vec3<f32>) -> vec3<f32> {
    var out = c;
    //#if term_visibility
    out = vec3<f32>(1.0);
    //#endif
    //#if shadows
    let code = shadow_of[i];
    //#if term_visibility
    if (code != 0u) {
        out = vec3<f32>(visibility(light, code == SHADOW_CUBE_CODE, p, n));
    }
    //#else
    if (code != 0u && any(c > vec3<f32>(0.0))) {
        out = c * visibility(light, code == SHADOW_CUBE_CODE, p, n);
    }
    //#endif
    //#endif
    return out;
}

fn to_world(p: vec3<f32>) -> vec3<f32> {
    return (object.model * vec4<f32>(p, 1.0)).xyz;
}

fn normal_to_world(n: vec3<f32>) -> vec3<f32> {
    return safe_normalize((object.normal_matrix * vec4<f32>(n, 0.0)).xyz);
}

// The object's material with `tint` (the vertex colour, or 1) multiplying k_a and k_d.
fn tinted(tint: vec3<f32>) -> Object {
    var obj = object;
    obj.ka = vec4<f32>(obj.ka.rgb * tint, obj.ka.a);
    obj.kd = vec4<f32>(obj.kd.rgb * tint, obj.kd.a);
    return obj;
}

// The whole equation at `p` with unit normal `n`, `tint` multiplying k_a and k_d, tone mapped.
fn illuminate(p: vec3<f32>, n: vec3<f32>, tint: vec3<f32>) -> vec3<f32> {
    return tone_map(light_sum(p, n, tinted(tint)));
}

// The whole equation at `p` with unit normal `n` for the material `obj`, before the tone map.
fn light_sum(p: vec3<f32>, n: vec3<f32>, obj: Object) -> vec3<f32> {
    let v = safe_normalize(-p);
    let form = frame.specular_form;
    var color = vec3<f32>(0.0);
    //#if directional || point || spot
    let counts = light_counts();
    //#endif
    //#if ambient
    color = frame.ambient.rgb * obj.ka.rgb;
    //#endif
    //#if emissive
    color = color + obj.ke.rgb;
    //#endif
    // First lights peeled off loops (`*_single`; `*_many`; general: both; a loop: 1/6 of a frame).
    // One light of a kind: no count test, constant index (sphere-720p 1.70-1.85 → 1.45-1.57× floor).
    //#if directional
    var next_directional = 0u;
    //#if directional_single
    var has_directional = true;
    //#if directional_many
    has_directional = counts.x > 0u;
    //#endif
    if (has_directional) {
        let light = light_at(0u);
        color = color + shadowed(light, 0u, p, n, directional_contribution(light, obj, form, n, v));
        next_directional = 1u;
    }
    //#endif
    //#if directional_many
    for (var i = next_directional; i < counts.x; i = i + 1u) {
        let light = light_at(i);
        color = color + shadowed(light, i, p, n, directional_contribution(light, obj, form, n, v));
    }
    //#endif
    //#endif
    //#if point
    // The first point light (and below, spotlight): after the kinds before it, a constant where
    // their counts are known.
    var first_point = 0u;
    //#if directional_many
    first_point = counts.x;
    //#else
    //#if directional_single
    first_point = 1u;
    //#endif
    //#endif
    var next_point = 0u;
    //#if point_single
    var has_point = true;
    //#if point_many
    has_point = counts.y > 0u;
    //#endif
    if (has_point) {
        let light = light_at(first_point);
        color = color + shadowed(light, first_point, p, n, positional_contribution(light, obj, form, p, n, v));
        next_point = 1u;
    }
    //#endif
    //#if point_many
    for (var i = next_point; i < counts.y; i = i + 1u) {
        let light = light_at(first_point + i);
        color = color + shadowed(light, first_point + i, p, n, positional_contribution(light, obj, form, p, n, v));
    }
    //#endif
    //#endif
    //#if spot
    var first_spot = 0u;
    //#if directional_many
    first_spot = counts.x;
    //#else
    //#if directional_single
    first_spot = 1u;
    //#endif
    //#endif
    //#if point_many
    first_spot = first_spot + counts.y;
    //#else
    //#if point_single
    first_spot = first_spot + 1u;
    //#endif
    //#endif
    var next_spot = 0u;
    //#if spot_single
    var has_spot = true;
    //#if spot_many
    has_spot = counts.z > 0u;
    //#endif
    if (has_spot) {
        let light = light_at(first_spot);
        color = color + shadowed(light, first_spot, p, n, positional_contribution(light, obj, form, p, n, v));
        next_spot = 1u;
    }
    //#endif
    //#if spot_many
    for (var i = next_spot; i < counts.z; i = i + 1u) {
        let light = light_at(first_spot + i);
        color = color + shadowed(light, first_spot + i, p, n, positional_contribution(light, obj, form, p, n, v));
    }
    //#endif
    //#endif
    return color;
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
    @location(0) @interpolate(flat) color: vec3<f32>,   // textured: the ambient part
    //#if textured
    @location(1) @interpolate(flat) diffuse: vec3<f32>,
    @location(2) @interpolate(flat) specular: vec3<f32>,
    @location(3) @interpolate(perspective) uv: vec2<f32>,
    //#endif
    //#if screen
    @location(4) @interpolate(perspective) screen_w: f32,
    //#endif
}

@vertex
fn vs_flat(
    @location(0) position: vec3<f32>,
    @location(1) face_normal: vec3<f32>,
    @location(2) face_center: vec3<f32>,
    //#if vertex_color
    @location(3) color: vec3<f32>,
    //#endif
    //#if textured
    @location(4) uv: vec2<f32>,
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
    //#if textured
    let parts = light_parts(c, n, tint);
    out.color = parts.ambient;
    out.diffuse = parts.diffuse;
    out.specular = parts.specular;
    out.uv = uv;
    //#else
    out.color = illuminate(c, n, tint);
    //#endif
    //#if screen
    out = flat_to_screen(out);
    //#endif
    return out;
}

fn flat_color(interpolated: FlatOut) -> vec3<f32> {
    var in = interpolated;
    //#if screen
    in = flat_from_screen(interpolated);
    //#endif
    //#if textured
    let m = map_values(in.uv);
    //#if alpha_mask || alpha_blend
    use_alpha(m.alpha);
    //#endif
    return combine(Parts(in.color, in.diffuse, in.specular), m);
    //#else
    //#if alpha_mask || alpha_blend
    use_alpha(1.0);
    //#endif
    return in.color;
    //#endif
}

@fragment
fn fs_flat(in: FlatOut) -> @location(0) vec4<f32> {
    return with_alpha(target_value(flat_color(in)));
}

//#if target_bits
@fragment
fn fs_flat_bits(in: FlatOut) -> @location(0) vec4<u32> {
    return target_bits(flat_color(in));
}
//#endif
//#endif

//#if mode_gouraud
// Textured: front and back hold the ambient part, the other parts have their own varyings.
struct GouraudOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(perspective) front: vec3<f32>,
    @location(1) @interpolate(perspective) back: vec3<f32>,
    //#if textured
    @location(2) @interpolate(perspective) front_diffuse: vec3<f32>,
    @location(3) @interpolate(perspective) front_specular: vec3<f32>,
    @location(4) @interpolate(perspective) back_diffuse: vec3<f32>,
    @location(5) @interpolate(perspective) back_specular: vec3<f32>,
    @location(6) @interpolate(perspective) uv: vec2<f32>,
    //#endif
    //#if screen
    @location(7) @interpolate(perspective) screen_w: f32,
    //#endif
}

@vertex
fn vs_gouraud(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    //#if vertex_color
    @location(3) color: vec3<f32>,
    //#endif
    //#if textured
    @location(4) uv: vec2<f32>,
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
    //#if textured
    let front = light_parts(p, n, tint);
    out.front = front.ambient;
    out.back = front.ambient;
    out.front_diffuse = front.diffuse;
    out.front_specular = front.specular;
    out.back_diffuse = front.diffuse;
    out.back_specular = front.specular;
    //#if two_sided
    let back = light_parts(p, -n, tint);
    out.back_diffuse = back.diffuse;
    out.back_specular = back.specular;
    //#endif
    out.uv = uv;
    //#else
    out.front = illuminate(p, n, tint);
    out.back = out.front;
    //#if two_sided
    out.back = illuminate(p, -n, tint);
    //#endif
    //#endif
    //#if screen
    out = gouraud_to_screen(out);
    //#endif
    return out;
}

fn gouraud_color(interpolated: GouraudOut, front_facing: bool) -> vec3<f32> {
    var in = interpolated;
    //#if screen
    in = gouraud_from_screen(interpolated);
    //#endif
    //#if textured
    let front = shows_front(front_facing);
    let diffuse = select(in.back_diffuse, in.front_diffuse, front);
    let specular = select(in.back_specular, in.front_specular, front);
    let m = map_values(in.uv);
    //#if alpha_mask || alpha_blend
    use_alpha(m.alpha);
    //#endif
    return combine(Parts(in.front, diffuse, specular), m);
    //#else
    //#if alpha_mask || alpha_blend
    use_alpha(1.0);
    //#endif
    return select(in.back, in.front, shows_front(front_facing));
    //#endif
}

@fragment
fn fs_gouraud(in: GouraudOut, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    return with_alpha(target_value(gouraud_color(in, front_facing)));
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
    @location(0) @interpolate(perspective) world: vec3<f32>,
    @location(1) @interpolate(perspective) normal: vec3<f32>,
    //#if vertex_color
    @location(2) @interpolate(perspective) tint: vec3<f32>,
    //#endif
    //#if textured
    @location(3) @interpolate(perspective) uv: vec2<f32>,
    //#endif
    //#if screen
    @location(4) @interpolate(perspective) screen_w: f32,
    //#endif
    //#if normal_map
    @location(5) @interpolate(perspective) tangent: vec4<f32>,
    //#endif
}

@vertex
fn vs_phong(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    //#if vertex_color
    @location(3) color: vec3<f32>,
    //#endif
    //#if textured
    @location(4) uv: vec2<f32>,
    //#endif
    //#if normal_map
    @location(5) tangent: vec4<f32>,
    //#endif
) -> PhongOut {
    let p = to_world(position);
    var out: PhongOut;
    //#if vertex_color
    out.tint = color;
    //#endif
    //#if textured
    out.uv = uv;
    //#endif
    out.clip = frame.view_proj * vec4<f32>(p, 1.0);
    out.world = p;
    out.normal = normal_to_world(normal);
    //#if normal_map
    // A tangent follows the surface (the model matrix, not the normal matrix); a mirroring
    // model matrix turns the bitangent's sign.
    let t = safe_normalize((object.model * vec4<f32>(tangent.xyz, 0.0)).xyz);
    out.tangent = vec4<f32>(t, tangent.w * object.facing.x);
    //#endif
    //#if screen
    out = phong_to_screen(out);
    //#endif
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

fn phong_color(interpolated: PhongOut, front_facing: bool) -> vec3<f32> {
    var in = interpolated;
    //#if screen
    in = phong_from_screen(interpolated);
    //#endif
    var tint = vec3<f32>(1.0);
    //#if vertex_color
    tint = in.tint;
    //#endif
    // The normal (its derivatives) and the maps (their implicit ones) before a mask may discard
    // the fragment: derivatives beside a discarded fragment are undefined.
    var n = phong_normal(in.world, in.normal, front_facing);
    //#if normal_map
    // A back face (n turned to the eye) turns its whole tangent frame with it: the normal it
    // gets is the front's, negated.
    let frame_sign = select(-1.0, 1.0, shows_front(front_facing));
    n = mapped_normal(n, in.tangent * frame_sign, in.uv);
    //#endif
    //#if textured
    let m = map_values(in.uv);
    //#if alpha_mask || alpha_blend
    use_alpha(m.alpha);
    //#endif
    return tone_map(light_sum(in.world, n, mapped(tinted(tint), m)));
    //#else
    //#if alpha_mask || alpha_blend
    use_alpha(1.0);
    //#endif
    return illuminate(in.world, n, tint);
    //#endif
}

@fragment
fn fs_phong(in: PhongOut, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    return with_alpha(target_value(phong_color(in, front_facing)));
}

//#if target_bits
@fragment
fn fs_phong_bits(in: PhongOut, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<u32> {
    return target_bits(phong_color(in, front_facing));
}
//#endif
//#endif

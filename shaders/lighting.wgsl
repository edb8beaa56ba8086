// lighting.wgsl — the illumination equation, per RGB channel:
//   I = I_a k_a + k_e + Σ_i I_pi f_at,i S_i [k_d (L_i·N) + k_s (R_i·V)^n]   (or (N·H)^n, Blinn-Phong)
// No bindings here: mesh.wgsl owns them. The f64 twin of every function is in src/lighting.rs.
//
// Symbols                         | meaning                                   | space
// --------------------------------|-------------------------------------------|----------------------
// Frame                           | per-render uniform (view_proj, I_a,       | camera-relative world
//                                 | specular form, image size, tone map, tile)|
// Light                           | one light, 64 bytes (src/gpu/uniforms.rs) | camera-relative world
// Object                          | per-object uniform: model, normal matrix, | model → cam-rel world
//                                 | material k_a k_d k_s n k_e, facing sign,  |
//                                 | alpha and cutoff, the maps' texture-      | texture coordinates
//                                 | coordinate transforms                     |
// LIGHT_POINT/SPOT/DIRECTIONAL    | Light.kind values                         | —
// SPECULAR_PHONG/BLINN_PHONG      | Frame.specular_form values                | —
// TONE_CLAMP/REINHARD/NONE        | Frame.tone_map values                     | —
// UNIFORM_LIGHTS                  | lights held in the uniform array (the rest| —
//                                 | in a storage array, mesh.wgsl)            |
// MAX_SHADOW_VIEWS                | shadow views the lit shaders hold         | —
// ShadowView                      | one light's shadow map(s): camera-relative| cam-rel world → light
//                                 | world → light clip, texel sizes, cube     | clip (reversed depth)
// attenuation_factor(c, d)        | f_at = 1 / max(c1 + c2 d + c3 d², 1)      | d: world units
// spot_factor(cos_o, cos_i, cos_a)| cone factor S, hard edge if cos_i == cos_o| cosines
// specular_term(form,l,n,v,shin)  | (R·V)^n or (N·H)^n; n = 0 gives 1         | unit vectors
// diffuse_term(obj, n_dot_l)      | k_d (L·N) (`diffuse`: k_d is non-zero)    | —
// surface_term(obj,form,l,n,v)    | k_d (L·N) + k_s spec, 0 where L·N <= 0    | unit vectors
// directional_contribution(...)   | one directional light's term              | camera-relative world
// positional_contribution(...)    | one point or spot light's term            | camera-relative world
// safe_normalize(v)               | v/|v|, or 0 for a (near) zero vector      | any
//
// "Camera-relative world": world space translated so the eye is at the origin (done in f64 on the
// host), so V = normalize(-P) and f32 keeps its precision near the viewer.
//
// Specialisation (src/gpu/variants/preprocess.rs): lines `//#if CONDITION` … `//#endif` keep
// their block only in variants whose features satisfy the condition (dropped lines become empty,
// so line numbers stay the file's); the files with every feature on are the general shader.
// Features used here: attenuation, spot, spot_smooth, specular, specular_phong, specular_blinn,
// diffuse, directional, point. A condition is a feature, `!feature`, or terms joined by `||`, and
// `//#else` starts the other branch.

const LIGHT_POINT: u32 = 0u;
const LIGHT_SPOT: u32 = 1u;
const LIGHT_DIRECTIONAL: u32 = 2u;

const SPECULAR_PHONG: u32 = 0u;
const SPECULAR_BLINN_PHONG: u32 = 1u;

const TONE_CLAMP: u32 = 0u;
const TONE_REINHARD: u32 = 1u;
const TONE_NONE: u32 = 2u;

// Below this distance a positional light is on the surface and contributes nothing.
const MIN_LIGHT_DISTANCE: f32 = 1e-12;

// The first UNIFORM_LIGHTS lights are read from a uniform array, any beyond from a storage array
// (mesh.wgsl `light_at`). 256 × 64 bytes = 16 KiB, the smallest uniform block every backend has.
const UNIFORM_LIGHTS: u32 = 256u;

struct Frame {
    view_proj: mat4x4<f32>,   // camera-relative world → clip (reversed depth)
    ambient: vec4<f32>,       // rgb: I_a = color · intensity; a: unused (0)
    specular_form: u32,       // SPECULAR_PHONG or SPECULAR_BLINN_PHONG
    viewport_width: u32,      // size of the whole image in pixels
    viewport_height: u32,
    tone_map: u32,            // TONE_CLAMP, TONE_REINHARD or TONE_NONE
    tile_x: u32,              // where the target's first pixel lies in the image: (0, 0), or a
    tile_y: u32,              // tile's origin when the image is drawn in tiles
    reserved: vec2<u32>,
}
// The light counts per kind are not in Frame but in the storage light table (mesh.wgsl), and
// no branch here tests a uniform value: see "Uniform values never decide a branch" there.

struct Light {
    position: vec3<f32>,      // camera-relative position (point, spot)
    kind: u32,                // LIGHT_*
    direction: vec3<f32>,     // unit direction the light travels (spot, directional)
    cos_outer: f32,           // cos(cone_deg) (spot)
    radiance: vec3<f32>,      // I_p = color · intensity
    cos_inner: f32,           // cos(inner_cone_deg) (spot)
    attenuation: vec3<f32>,   // c1, c2, c3 (point, spot)
    shadow: u32,              // 0: none; else 1 + the index of its ShadowView (mesh.wgsl)
}

// The lit shaders' ShadowView array holds this many (one per light that casts shadows).
const MAX_SHADOW_VIEWS: u32 = 128u;

// A light's shadow map: one layer of the shadow texture, or six (a cube, faces +x, −x, +y, −y,
// +z, −z). The shadow pass (shadow.wgsl) draws each layer with its own view_proj.
struct ShadowView {
    view_proj: mat4x4<f32>,   // camera-relative world → the light's clip space, reversed depth
                              // (a cube: unused; mesh.wgsl projects onto the face)
    texel: vec4<f32>,         // x + y·w: a texel's world size at the point (w: clip.w, or the
                              // distance along a cube face's axis); z: normal offset in texels;
                              // w: 1 / resolution (a texel in uv)
    cube: vec4<f32>,          // x: 1 / tan(a face's half angle), y: near (a cube); z: first
                              // layer; w: 1 for a cube, 0 for one map
}

struct Object {
    model: mat4x4<f32>,          // model → camera-relative world
    normal_matrix: mat4x4<f32>,  // upper 3×3: signed cofactor of the model's linear part
    ka: vec4<f32>,               // rgb: k_a
    kd: vec4<f32>,               // rgb: k_d
    ks: vec3<f32>,               // k_s
    shininess: f32,              // n
    facing: vec4<f32>,           // x: +1, or -1 when the model matrix flips winding
    ke: vec4<f32>,               // rgb: k_e (the emission, added before the tone map)
    alpha: vec4<f32>,            // x: opacity (× the k_d map's alpha), y: the mask's cutoff,
                                 // z: the normal map's scale
    uv: array<vec4<f32>, 10>,    // texture-coordinate transforms of the k_a, k_d, k_s, k_e and
                                 // normal maps: rows u, v (xyz) of a 2×3 matrix on (u, v, 1)
                                 // (maps.wgsl)
}

fn safe_normalize(v: vec3<f32>) -> vec3<f32> {
    let len = length(v);
    return select(vec3<f32>(0.0), v / len, len > 1e-30);
}

//#if attenuation
fn attenuation_factor(c: vec3<f32>, d: f32) -> f32 {
    return 1.0 / max(c.x + c.y * d + c.z * d * d, 1.0);
}
//#endif

//#if spot
fn spot_factor(cos_outer: f32, cos_inner: f32, cos_angle: f32) -> f32 {
    // A cone of 0° lights nothing (not even its own axis).
    var s = select(0.0, 1.0, cos_angle >= cos_outer && cos_outer < 1.0);
    //#if spot_smooth
    let width = cos_inner - cos_outer;
    let t = clamp((cos_angle - cos_outer) / max(width, 1e-6), 0.0, 1.0);
    s = select(s, t * t * (3.0 - 2.0 * t), width > 1e-6);
    //#endif
    return s;
}
//#endif

//#if specular
fn specular_term(form: u32, l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, shininess: f32) -> f32 {
    // Selects, not branches, on the uniform `form` (mesh.wgsl: uniform values never decide a
    // branch).
    var base = 0.0;
    //#if specular_phong
    let r = 2.0 * dot(l, n) * n - l;
    base = select(base, dot(r, v), form == SPECULAR_PHONG);
    //#endif
    //#if specular_blinn
    let h = l + v;
    let len = length(h);
    let blinn = select(0.0, dot(n, h / max(len, 1e-6)), len > 1e-6);
    base = select(base, blinn, form == SPECULAR_BLINN_PHONG);
    //#endif
    // pow(x, n) = exp2(n log2 x): exact 0 and 1 at the ends, so huge n never meets inf · 0.
    // Straight-line code with selects (no early returns): a SIMD rasteriser runs every branch
    // anyway, and masks cost more than the selects.
    let b = clamp(base, 1e-30, 1.0);
    var s = select(pow(b, shininess), 0.0, base <= 0.0);
    s = select(s, 1.0, base >= 1.0);
    return select(s, 1.0, shininess == 0.0);
}
//#endif

//#if diffuse
// k_d (L·N): left out where k_d is zero (a specular term image, src/gpu/terms.rs).
fn diffuse_term(obj: Object, n_dot_l: f32) -> vec3<f32> {
    var term = obj.kd.rgb * n_dot_l;
    return term;
}
//#endif

// k_d (L·N) + k_s spec for unit L, N, V; zero where the light is behind the surface.
fn surface_term(obj: Object, form: u32, l: vec3<f32>, n: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    let n_dot_l = dot(n, l);
    var term = vec3<f32>(0.0);
    //#if diffuse
    term = diffuse_term(obj, n_dot_l);
    //#endif
    //#if specular
    term = term + obj.ks * specular_term(form, l, n, v, obj.shininess);
    //#endif
    return select(vec3<f32>(0.0), term, n_dot_l > 0.0);
}

//#if directional
fn directional_contribution(light: Light, obj: Object, form: u32, n: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    return light.radiance * surface_term(obj, form, -light.direction, n, v);
}
//#endif

//#if point || spot
// A point light, or a spotlight when `light.kind == LIGHT_SPOT`.
fn positional_contribution(light: Light, obj: Object, form: u32, p: vec3<f32>, n: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    let to_light = light.position - p;
    let d = length(to_light);
    let l = to_light / max(d, MIN_LIGHT_DISTANCE);
    var factor = 1.0;
    //#if attenuation
    factor = attenuation_factor(light.attenuation, d);
    //#endif
    //#if spot
    let cone = spot_factor(light.cos_outer, light.cos_inner, dot(-l, light.direction));
    factor = select(factor, factor * cone, light.kind == LIGHT_SPOT);
    //#endif
    // Zero where the light sits on the point or the factor vanishes (so 0 · inf never happens).
    let lit = light.radiance * factor * surface_term(obj, form, l, n, v);
    return select(vec3<f32>(0.0), lit, d >= MIN_LIGHT_DISTANCE && factor != 0.0);
}
//#endif

// maps.wgsl — the texture maps, the emission's map and the alpha of masks and blends, per
// pixel. Composed after mesh.wgsl (src/gpu/variants/sources.rs), whose bindings (frame, object)
// and functions (light_sum, tinted, tone_map) it uses; mesh.wgsl's entry points call these.
//
// Symbols                 | meaning                                          | space
// ------------------------|--------------------------------------------------|----------------------
// ka_map … ke_sampler     | group 2: texture and sampler of each map (map_*)  | texture coordinates
// map_uv(k, uv)           | uv through map k's transform (Object.uv rows)     | texture coordinates
// map_values(uv)          | the maps' linear values at uv (1 without a map),  | texture coordinates
//                         | and the k_d map's alpha                          |
// use_alpha(a)            | the fragment's alpha, opacity × a: discarded below| —
//                         | the cutoff (alpha_mask), kept in blend_alpha     |
//                         | (alpha_blend)                                    |
// with_alpha(v)           | v with the blended alpha (alpha_blend)            | —
// mapped(obj, m)          | obj's factors × the maps' values (Phong)          | —
// light_parts(p, n, tint) | ambient, diffuse, specular terms without maps     | camera-relative world
//                         | (Gouraud per vertex, flat per polygon)            |
// combine(parts, m)       | Σ part × its map + k_e × its map, tone mapped     | —
//                         | (per pixel; term_visibility: the diffuse part, V) |
// blend_alpha             | the fragment's alpha where it blends (private)   | —
// mapped_normal(n, t, uv) | n turned by the normal map at uv, in the frame of | camera-relative world
//                         | tangent t (xyz; w the bitangent's sign)          | (the map: tangent space)
//
// Specialisation features used here (see lighting.wgsl): map_ka, map_kd, map_ks, map_ke,
// textured, ambient, specular, emissive, alpha_mask, alpha_blend, normal_map, term_visibility.

// Texture maps (src/gpu/map_uploads.rs): only those of the key are declared.
//#if map_ka
@group(2) @binding(0) var ka_map: texture_2d<f32>;
@group(2) @binding(1) var ka_sampler: sampler;
//#endif
//#if map_kd
@group(2) @binding(2) var kd_map: texture_2d<f32>;
@group(2) @binding(3) var kd_sampler: sampler;
//#endif
//#if map_ks
@group(2) @binding(4) var ks_map: texture_2d<f32>;
@group(2) @binding(5) var ks_sampler: sampler;
//#endif
//#if map_ke
@group(2) @binding(6) var ke_map: texture_2d<f32>;
@group(2) @binding(7) var ke_sampler: sampler;
//#endif
//#if normal_map
@group(2) @binding(8) var normal_map: texture_2d<f32>;
@group(2) @binding(9) var normal_sampler: sampler;
//#endif

//#if textured
// Texture coordinates through map `k`'s transform (k_a 0, k_d 1, k_s 2, k_e 3): rows
// Object.uv[2k] and uv[2k + 1] of a 2×3 matrix acting on (u, v, 1).
fn map_uv(k: u32, uv: vec2<f32>) -> vec2<f32> {
    let h = vec3<f32>(uv, 1.0);
    return vec2<f32>(dot(object.uv[2u * k].xyz, h), dot(object.uv[2u * k + 1u].xyz, h));
}

// The maps' linear values at `uv`, 1 where a factor has none; `alpha` is the k_d map's alpha
// (the base colour's, for a mask), 1 without one.
struct MapValues {
    ka: vec3<f32>,
    kd: vec3<f32>,
    ks: vec3<f32>,
    ke: vec3<f32>,
    alpha: f32,
}

fn map_values(uv: vec2<f32>) -> MapValues {
    var m = MapValues(vec3<f32>(1.0), vec3<f32>(1.0), vec3<f32>(1.0), vec3<f32>(1.0), 1.0);
    //#if map_ka
    m.ka = textureSample(ka_map, ka_sampler, map_uv(0u, uv)).rgb;
    //#endif
    //#if map_kd
    let kd = textureSample(kd_map, kd_sampler, map_uv(1u, uv));
    m.kd = kd.rgb;
    m.alpha = kd.a;
    //#endif
    //#if map_ks
    m.ks = textureSample(ks_map, ks_sampler, map_uv(2u, uv)).rgb;
    //#endif
    //#if map_ke
    m.ke = textureSample(ke_map, ke_sampler, map_uv(3u, uv)).rgb;
    //#endif
    return m;
}

// `obj` with its factors multiplied by the maps' values: what a Phong fragment lights with.
fn mapped(obj: Object, m: MapValues) -> Object {
    var o = obj;
    o.ka = vec4<f32>(o.ka.rgb * m.ka, o.ka.a);
    o.kd = vec4<f32>(o.kd.rgb * m.kd, o.kd.a);
    o.ks = o.ks * m.ks;
    o.ke = vec4<f32>(o.ke.rgb * m.ke, o.ke.a);
    return o;
}

// The equation's three terms at a vertex (Gouraud) or a polygon (flat), each with its factor
// but without its map: the fragment multiplies each by its map and adds them (`combine`). The
// model is linear in k_a, k_d and k_s, so this is the model with the mapped factors, the maps
// sampled per pixel while the light is evaluated where the mode evaluates it. The emission is
// the object's own constant: the fragment reads it from the uniform (`combine`).
struct Parts {
    ambient: vec3<f32>,
    diffuse: vec3<f32>,
    specular: vec3<f32>,
}

fn light_parts(p: vec3<f32>, n: vec3<f32>, tint: vec3<f32>) -> Parts {
    let obj = tinted(tint);
    var diffuse_only = obj;
    diffuse_only.ka = vec4<f32>(0.0);
    diffuse_only.ks = vec3<f32>(0.0);
    diffuse_only.ke = vec4<f32>(0.0);
    var parts = Parts(vec3<f32>(0.0), light_sum(p, n, diffuse_only), vec3<f32>(0.0));
    //#if ambient
    parts.ambient = frame.ambient.rgb * obj.ka.rgb;
    //#endif
    //#if specular
    var specular_only = obj;
    specular_only.ka = vec4<f32>(0.0);
    specular_only.kd = vec4<f32>(0.0);
    specular_only.ke = vec4<f32>(0.0);
    parts.specular = light_sum(p, n, specular_only);
    //#endif
    return parts;
}

fn combine(parts: Parts, m: MapValues) -> vec3<f32> {
    var sum = parts.ambient * m.ka + parts.diffuse * m.kd + parts.specular * m.ks;
    //#if term_visibility
    // The visibility term is V alone: no map multiplies it.
    sum = parts.diffuse;
    //#endif
    //#if emissive
    sum = sum + object.ke.rgb * m.ke;
    //#endif
    return tone_map(sum);
}
//#endif

//#if alpha_blend
// The fragment's alpha where the material blends (use_alpha sets it), written with its colour.
var<private> blend_alpha: f32 = 1.0;
//#endif

//#if alpha_mask || alpha_blend
// The fragment's alpha is the opacity times the k_d map's alpha `map_alpha`. A mask drops the
// fragment below its cutoff (glTF MASK: a pixel is drawn or not, never blended); a blend keeps
// the alpha for the colour target's blending (blend_alpha).
fn use_alpha(map_alpha: f32) {
    let alpha = object.alpha.x * map_alpha;
    //#if alpha_mask
    if (alpha < object.alpha.y) {
        discard;
    }
    //#endif
    //#if alpha_blend
    blend_alpha = alpha;
    //#endif
}
//#endif

// `v` with the fragment's blended alpha where the material blends.
fn with_alpha(v: vec4<f32>) -> vec4<f32> {
    var out = v;
    //#if alpha_blend
    out.a = blend_alpha;
    //#endif
    return out;
}

//#if normal_map
// The normal `n` turned by the normal map at `uv` (glTF's normalTexture, Phong only): the texel
// 2 t − 1 in tangent space, its x and y times the map's scale (Object.alpha.z), in the frame of
// the interpolated tangent (made orthogonal to n) and the bitangent n × t times its sign. A
// degenerate result (a zero texel) keeps n.
fn mapped_normal(n: vec3<f32>, tangent: vec4<f32>, uv: vec2<f32>) -> vec3<f32> {
    let t = safe_normalize(tangent.xyz - n * dot(n, tangent.xyz));
    let b = cross(n, t) * select(-1.0, 1.0, tangent.w >= 0.0);
    let texel = textureSample(normal_map, normal_sampler, map_uv(4u, uv)).xyz * 2.0 - vec3<f32>(1.0);
    let m = vec3<f32>(texel.xy * object.alpha.z, texel.z);
    let turned = safe_normalize(t * m.x + b * m.y + n * m.z);
    return select(n, turned, dot(turned, turned) > 0.5);
}
//#endif

// shadow_maps.wgsl — reading the shadow maps: a light's visibility V from a point. Composed
// after lighting.wgsl (Light, ShadowView, MAX_SHADOW_VIEWS) and before mesh.wgsl, whose
// `shadowed` multiplies each light's term by V (src/gpu/variants/sources.rs). Everything here is
// in the `shadows` feature: a variant without it has none of it.
//
// Symbols                 | meaning                                          | space
// ------------------------|--------------------------------------------------|----------------------
// shadow_maps … shadow_of| group 3: depth texture array, comparison sampler, | light clip space
//                         | ShadowView per shadowed light, and per sorted     |
//                         | light 0, 1 (one map) or SHADOW_CUBE_CODE (a cube) |
// SHADOW_REACH            | the PCF kernel's reach, (kernel − 1)/2            | texels
// MapPoint                | a point on a map: uv, reversed depth, layer       | light clip space
// cube_axis(d)            | the signed unit axis of the cube face along d     | any
// face_index(f)           | that face's layer offset (0..5: +x −x +y −y +z −z)| —
// map_point(view, q)      | where q falls on a single map: uv, depth, layer   | light clip space
// cube_point(view, o, q)  | the same on the cube of a light at o              | light clip space
// visibility(l, cube,p,n)| V from p: normal offset, then one comparison or   | camera-relative world
//                         | PCF (shadow_pcf)                                  |
//
// Features used here: shadows, shadow_pcf.

//#if shadows
// Shadow maps (src/gpu/shadow_maps.rs): one layer per spot or directional map, six per cube.
// The views are a uniform array, read at the uniform Light.shadow (lavapipe reads a uniform
// element once for the whole SIMD group; from a storage array, per lane). `shadow_of` says per
// sorted light whether it has a map and whether that is a cube, in a storage buffer, so that it
// can decide the branches that skip lights without a map and the other kind's projection: a
// uniform value never decides one (mesh.wgsl, "Uniform values never decide a branch").
// Measured on shadows-720p (two lights, one shadowed spot, PCF 3 × 3, lavapipe): views in a
// storage array and selects over both projections for every light, 342 ms a frame; uniform
// views and these branches, 67 ms (docs/performance.md, "Shadows").
@group(3) @binding(0) var shadow_maps: texture_depth_2d_array;
@group(3) @binding(1) var shadow_sampler: sampler_comparison;
@group(3) @binding(2) var<uniform> shadow_views: array<ShadowView, MAX_SHADOW_VIEWS>;
@group(3) @binding(3) var<storage, read> shadow_of: array<u32>;

// shadow_of's value for a light whose map is a cube (any other non-zero value: one map).
const SHADOW_CUBE_CODE: u32 = 2u;

// PCF reach: the variant's kernel is 2·SHADOW_REACH + 1 taps a side (src/gpu/variants/sources.rs
// sets it from the key).
const SHADOW_REACH: i32 = 1;

// The signed unit axis of the cube face that direction d falls on (ties: x, then y).
fn cube_axis(d: vec3<f32>) -> vec3<f32> {
    let a = abs(d);
    let on_x = a.x >= a.y && a.x >= a.z;
    let on_y = !on_x && a.y >= a.z;
    let z = vec3<f32>(0.0, 0.0, select(-1.0, 1.0, d.z >= 0.0));
    let y = vec3<f32>(0.0, select(-1.0, 1.0, d.y >= 0.0), 0.0);
    let x = vec3<f32>(select(-1.0, 1.0, d.x >= 0.0), 0.0, 0.0);
    return select(select(z, y, on_y), x, on_x);
}

// The layer offset of the face with axis f, in the order +x, −x, +y, −y, +z, −z.
fn face_index(f: vec3<f32>) -> u32 {
    let z = select(5u, 4u, f.z > 0.0);
    let y = select(3u, 2u, f.y > 0.0);
    let x = select(1u, 0u, f.x > 0.0);
    return select(select(z, y, f.y != 0.0), x, f.x != 0.0);
}

struct MapPoint {
    uv: vec2<f32>,
    depth: f32,
    layer: i32,
    inside: bool,
}

// Where q falls on a single map (spot, directional) with view `view`: its texture coordinates,
// reversed depth and layer.
fn map_point(view: ShadowView, q: vec3<f32>) -> MapPoint {
    let clip = view.view_proj * vec4<f32>(q, 1.0);
    let ndc = clip.xyz / clip.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    return MapPoint(
        uv,
        ndc.z,
        i32(view.cube.z),
        clip.w > 0.0 && all(abs(ndc.xy) <= vec2<f32>(1.0)) && ndc.z >= 0.0 && ndc.z <= 1.0,
    );
}

// Where q falls on the cube of a light at `origin`: the face its direction falls on, projected
// as the shadow pass's face matrices do (src/gpu/shadow_views.rs: look along the axis, up +y,
// or +z for the ±y faces).
fn cube_point(view: ShadowView, origin: vec3<f32>, q: vec3<f32>) -> MapPoint {
    let d = q - origin;
    let f = cube_axis(d);
    let up = select(vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0), f.y != 0.0);
    let r = normalize(cross(f, up));
    let u = cross(r, f);
    let ma = dot(d, f);
    let ndc = vec3<f32>(vec2<f32>(dot(d, r), dot(d, u)) * view.cube.x, view.cube.y) / ma;
    let face_uv = ndc.xy * vec2<f32>(0.5, -0.5) + vec2<f32>(0.5);
    return MapPoint(
        face_uv,
        ndc.z,
        i32(view.cube.z) + i32(face_index(f)),
        ma > 0.0 && all(abs(ndc.xy) <= vec2<f32>(1.0)) && ndc.z <= 1.0,
    );
}

// The light's visibility from p with unit normal n, its map a cube or not (`cube`, from the
// storage codes: a branch on it is allowed). The point moves along the normal, toward the
// light's side, by ShadowView.texel.z texels (the bias rule, src/scene/shadows.rs), then is
// compared once (hard) or filtered over (2·SHADOW_REACH + 1)² texels (shadow_pcf). Outside the
// map: lit.
fn visibility(light: Light, cube: bool, p: vec3<f32>, n: vec3<f32>) -> f32 {
    let view = shadow_views[max(light.shadow, 1u) - 1u];
    let positional = light.kind != LIGHT_DIRECTIONAL;
    let to_light = select(-light.direction, light.position - p, positional);
    let toward = select(-n, n, dot(n, to_light) >= 0.0);
    var m: MapPoint;
    if (cube) {
        let d = p - light.position;
        let q = p + toward * (view.texel.y * dot(d, cube_axis(d)) * view.texel.z);
        m = cube_point(view, light.position, q);
    } else {
        let w = abs((view.view_proj * vec4<f32>(p, 1.0)).w);
        let q = p + toward * ((view.texel.x + view.texel.y * w) * view.texel.z);
        m = map_point(view, q);
    }
    var v = 1.0;
    //#if shadow_pcf
    // PCF: (2·SHADOW_REACH)² bilinear comparisons half a texel off the texel grid (the sampler
    // filters linearly), which weigh the (2·SHADOW_REACH + 1)² texels around the point with a
    // tent: 4 samples for the 3 × 3 kernel instead of 9. No faster on lavapipe (2.40× → 2.33×
    // the unshadowed shadows-720p frame, within the noise), smoother, cheaper on GPUs.
    var sum = 0.0;
    let first = 0.5 - f32(SHADOW_REACH);
    for (var dy = 0; dy < 2 * SHADOW_REACH; dy = dy + 1) {
        for (var dx = 0; dx < 2 * SHADOW_REACH; dx = dx + 1) {
            let at = m.uv + (vec2<f32>(f32(dx), f32(dy)) + first) * view.texel.w;
            sum = sum + textureSampleCompareLevel(shadow_maps, shadow_sampler, at, m.layer, m.depth);
        }
    }
    v = sum / f32(4 * SHADOW_REACH * SHADOW_REACH);
    //#else
    // Hard: one comparison (the sampler takes the nearest texel).
    v = textureSampleCompareLevel(shadow_maps, shadow_sampler, m.uv, m.layer, m.depth);
    //#endif
    return select(1.0, v, m.inside);
}
//#endif

// custom.wgsl — entry points that call a user's WGSL function, so users can golden-test their own
// shading with shade's meshes, camera and lights. Composed after lighting.wgsl and mesh.wgsl; the
// user's source precedes them all (so naga's errors keep the user's line numbers) and must define
//     fn user_shade(s: Surface) -> vec3<f32>
// returning linear RGB (clamped to [0, 1] here). It may use `frame`, `light_at(i)` (light i,
// sorted directional, point, spot), `object` (material), `illuminate(p, n, tint)`, the
// contributions and every other symbol of lighting.wgsl and mesh.wgsl.
//
// Symbols                      | meaning                                          | space
// -----------------------------|--------------------------------------------------|----------------------
// Surface.position             | surface point (mesh) / (x, y, 0) in NDC (screen) | camera-relative world
// Surface.normal               | unit normal facing the eye (mesh) / +z (screen)  | camera-relative world
// Surface.view                 | unit vector to the eye (mesh) / +z (screen)      | camera-relative world
// Surface.uv                   | pixel position / image size, (0,0) top left      | image
// fs_custom                    | user_shade per pixel over a scene's meshes       | (vertex stage: vs_phong)
// vs_fullscreen/fs_fullscreen  | user_shade over one triangle covering the image  | NDC
// fs_custom_bits/...           | the same into a Rgba32Uint target (target_bits)  | mesh.wgsl

struct Surface {
    position: vec3<f32>,
    normal: vec3<f32>,
    view: vec3<f32>,
    uv: vec2<f32>,
}

fn custom_color(interpolated: PhongOut, front_facing: bool) -> vec3<f32> {
    var in = interpolated;
    //#if screen
    in = phong_from_screen(interpolated);
    //#endif
    var s: Surface;
    s.position = in.world;
    s.normal = phong_normal(in.world, in.normal, front_facing);
    s.view = safe_normalize(-in.world);
    // Pixel position in the whole image (a tile's origin added), over the image size.
    let pixel = in.clip.xy + vec2<f32>(f32(frame.tile_x), f32(frame.tile_y));
    s.uv = pixel / vec2<f32>(f32(frame.viewport_width), f32(frame.viewport_height));
    return clamp(user_shade(s), vec3<f32>(0.0), vec3<f32>(1.0));
}

@fragment
fn fs_custom(in: PhongOut, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    return target_value(custom_color(in, front_facing));
}

//#if target_bits
@fragment
fn fs_custom_bits(in: PhongOut, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<u32> {
    return target_bits(custom_color(in, front_facing));
}
//#endif

struct FullscreenOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

@vertex
fn vs_fullscreen(@builtin(vertex_index) index: u32) -> FullscreenOut {
    // (0,0), (2,0), (0,2) in uv: one triangle that covers the whole image.
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    var out: FullscreenOut;
    out.clip = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.5, 1.0);
    out.uv = uv;
    return out;
}

fn fullscreen_color(in: FullscreenOut) -> vec3<f32> {
    // The pixel of the whole image (a tile's origin added), not of the target.
    let pixel = in.clip.xy + vec2<f32>(f32(frame.tile_x), f32(frame.tile_y));
    let uv = pixel / vec2<f32>(f32(frame.viewport_width), f32(frame.viewport_height));
    var s: Surface;
    s.position = vec3<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0);
    s.normal = vec3<f32>(0.0, 0.0, 1.0);
    s.view = vec3<f32>(0.0, 0.0, 1.0);
    s.uv = uv;
    return clamp(user_shade(s), vec3<f32>(0.0), vec3<f32>(1.0));
}

@fragment
fn fs_fullscreen(in: FullscreenOut) -> @location(0) vec4<f32> {
    return target_value(fullscreen_color(in));
}

//#if target_bits
@fragment
fn fs_fullscreen_bits(in: FullscreenOut) -> @location(0) vec4<u32> {
    return target_bits(fullscreen_color(in));
}
//#endif

// screen_space.wgsl — `interpolation = "screen"` without @interpolate(linear), which GLES lacks.
// Composed after mesh.wgsl (src/gpu/variants/sources.rs), whose vertex outputs it converts.
//
// Symbols                 | meaning                                          | space
// ------------------------|--------------------------------------------------|----------------------
// *_to_screen(v)          | the vertex stage's output with each perspective   | clip space w
//                         | varying multiplied by its clip w, and w itself    |
//                         | (screen_w)                                        |
// *_from_screen(v)        | the fragment's inputs divided by the interpolated | —
//                         | screen_w: the screen-linear values                |
//
// Why it is exact: perspective-correct interpolation of a·w gives Σλᵢaᵢ / Σ(λᵢ/wᵢ), and of w
// gives 1 / Σ(λᵢ/wᵢ), for screen-space barycentrics λᵢ; their ratio is Σλᵢaᵢ, the value linear in
// screen space. Rounding adds a few ulps (one product and one quotient per value). Where the
// near plane clips a triangle, the clipper's new vertices carry the perspective-correct value
// there, and the clipped parts are screen-linear between those vertices: for a triangle that
// crosses the near plane, screen-space interpolation has no single meaning, and this is shade's.
//
// Specialisation features used here: screen, mode_flat, mode_gouraud, mode_phong, textured,
// vertex_color.


//#if mode_flat
//#if screen
fn flat_to_screen(v: FlatOut) -> FlatOut {
    var o = v;
    //#if textured
    o.uv *= v.clip.w;
    //#endif
    o.screen_w = v.clip.w;
    return o;
}

fn flat_from_screen(v: FlatOut) -> FlatOut {
    var o = v;
    //#if textured
    o.uv /= v.screen_w;
    //#endif
    return o;
}
//#endif
//#endif

//#if mode_gouraud
//#if screen
fn gouraud_to_screen(v: GouraudOut) -> GouraudOut {
    let w = v.clip.w;
    var o = v;
    o.front *= w;
    o.back *= w;
    //#if textured
    o.front_diffuse *= w;
    o.front_specular *= w;
    o.back_diffuse *= w;
    o.back_specular *= w;
    o.uv *= w;
    //#endif
    o.screen_w = w;
    return o;
}

fn gouraud_from_screen(v: GouraudOut) -> GouraudOut {
    let w = v.screen_w;
    var o = v;
    o.front /= w;
    o.back /= w;
    //#if textured
    o.front_diffuse /= w;
    o.front_specular /= w;
    o.back_diffuse /= w;
    o.back_specular /= w;
    o.uv /= w;
    //#endif
    return o;
}
//#endif
//#endif

//#if mode_phong
//#if screen
fn phong_to_screen(v: PhongOut) -> PhongOut {
    let w = v.clip.w;
    var o = v;
    o.world *= w;
    o.normal *= w;
    //#if vertex_color
    o.tint *= w;
    //#endif
    //#if textured
    o.uv *= w;
    //#endif
    //#if normal_map
    o.tangent *= w;
    //#endif
    o.screen_w = w;
    return o;
}

fn phong_from_screen(v: PhongOut) -> PhongOut {
    let w = v.screen_w;
    var o = v;
    o.world /= w;
    o.normal /= w;
    //#if vertex_color
    o.tint /= w;
    //#endif
    //#if textured
    o.uv /= w;
    //#endif
    //#if normal_map
    o.tangent /= w;
    //#endif
    return o;
}
//#endif
//#endif

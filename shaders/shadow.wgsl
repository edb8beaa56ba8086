// shadow.wgsl — the shadow pass: each object's depth as seen from a light, into one layer of the
// shadow texture (src/gpu/shadow_maps.rs). Composed after lighting.wgsl, whose ShadowView and
// Object it uses; no fragment stage (depth only, reversed: 1 near the light, 0 far).
//
// Symbols                  | meaning                                        | space
// -------------------------|------------------------------------------------|----------------------
// shadow_view @g(0) @b(0)  | the ShadowView drawn into (dynamic offset)     | cam-rel world → light
//                          |                                                | clip
// object      @g(1) @b(0)  | Object uniform (dynamic offset per object)     | model → cam-rel world
// vs_shadow(position)      | the vertex in the light's clip space           | input: model space
//
// Both faces are drawn (no culling): a closed mesh with the light inside, an open mesh and a
// zero-thickness plane all block light. No depth bias: the receiver's normal offset (mesh.wgsl
// `visibility`) keeps lit surfaces from shadowing themselves.

@group(0) @binding(0) var<uniform> shadow_view: ShadowView;
@group(1) @binding(0) var<uniform> object: Object;

@vertex
fn vs_shadow(@location(0) position: vec3<f32>) -> @builtin(position) vec4<f32> {
    let world = (object.model * vec4<f32>(position, 1.0)).xyz;
    return shadow_view.view_proj * vec4<f32>(world, 1.0);
}

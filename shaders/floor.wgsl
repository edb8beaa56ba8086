// floor.wgsl — the benchmark floor: the same vertex buffers, transform, depth test and target as
// the shading modes, with a fragment stage that writes one constant colour. Composed after
// lighting.wgsl and mesh.wgsl with no features (so only mesh.wgsl's bindings and transforms
// remain); `shade bench` reports each scene's time as a ratio to this.
//
// Symbols           | meaning                                              | space
// ------------------|------------------------------------------------------|----------------------
// vs_floor          | position only: model → camera-relative world → clip  | inputs: model space
// fs_floor          | FLOOR_COLOR, no lighting (fs_floor_bits: its bits)   | —
// FLOOR_COLOR       | mid grey, linear                                     | linear RGB
//
// Vertex inputs: the buffers the object's shading mode draws — the smooth ones (position and
// normal interleaved) for Gouraud and Phong, the faceted ones (position, polygon normal and
// centroid per corner) for flat; both start with @location(0) position, the only input used.

const FLOOR_COLOR: vec4<f32> = vec4<f32>(0.5, 0.5, 0.5, 1.0);

@vertex
fn vs_floor(@location(0) position: vec3<f32>) -> @builtin(position) vec4<f32> {
    return frame.view_proj * vec4<f32>(to_world(position), 1.0);
}

@fragment
fn fs_floor() -> @location(0) vec4<f32> {
    return FLOOR_COLOR;
}

//#if target_bits
@fragment
fn fs_floor_bits() -> @location(0) vec4<u32> {
    return bitcast<vec4<u32>>(FLOOR_COLOR);
}
//#endif

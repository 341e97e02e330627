// Shadow pass: depth of the scene seen from one lamp, reversed and infinite (depth = near / x_lamp,
// so float depth keeps a constant relative precision out to any distance). The matrix is the
// lamp's `shadow_clip_from_world` (see `shadow.rs`), selected with a dynamic uniform offset.

struct ShadowView {
    clip_from_world: mat4x4<f32>,
    // the lamp's own vehicle: its triangles never shadow it (render-cpu's rule)
    skip_vehicle: u32,
}

@group(0) @binding(0) var<uniform> view: ShadowView;

// As gbuffer.wgsl: each vehicle body's rigid motion since the renderer was built.
struct VehicleMoves {
    moved_from_built: array<mat4x4<f32>, 64>,
}

@group(0) @binding(1) var<uniform> vehicles: VehicleMoves;

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(1) vehicle: u32) -> @builtin(position) vec4<f32> {
    if (vehicle != 0xffffffffu && vehicle == view.skip_vehicle) {
        return vec4<f32>(2.0, 2.0, 2.0, 1.0); // every vertex outside the clip volume: culled
    }
    var world = vec4<f32>(position, 1.0);
    if (vehicle < 64u) {
        world = vehicles.moved_from_built[vehicle] * world;
    }
    return view.clip_from_world * world;
}

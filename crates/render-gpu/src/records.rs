//! Every uniform and storage record the shaders read, declared once (`wgsl_layout`): the Rust
//! struct the renderer writes and, generated from it, the WGSL struct the shaders read.
//!
//! Units as in the rest of the crate: metres, lux, cd, cd/m². Index fields hold
//! [`NO_INDEX`] for "none".

use crate::gpu_record;
use crate::materials::GpuMaterial;
use crate::wgsl_layout::{GpuRecord, WgslConst};

/// `m` as f32 columns, the layout of WGSL's `mat4x4<f32>`.
pub(crate) fn f32_matrix(m: glam::DMat4) -> [[f32; 4]; 4] {
    m.as_mat4().to_cols_array_2d()
}

/// "None" in an index field (no hidden vehicle, no shadow layer).
pub const NO_INDEX: u32 = u32::MAX;

/// [`LampGpu::mask_kind`]: no mask (a plain lamp).
pub const MASK_NONE: u32 = 0;
/// A pixel image, the pixel a direction falls in (`photometry::adaptive::PixelFilter::Nearest`).
pub const MASK_NEAREST: u32 = 1;
/// A pixel image, bilinear between pixel centres (`PixelFilter::Bilinear`).
pub const MASK_BILINEAR: u32 = 2;
/// Piecewise constant over rectilinear cells (segment windows of one file, `mask`).
pub const MASK_CELLS: u32 = 3;
/// 1 inside the window, 0 outside (a segment with a file of its own, `mask`).
pub const MASK_WINDOW: u32 = 4;

/// Vehicles whose bodies can move after the renderer is built
/// ([`crate::Renderer::set_vehicle_transforms`]); the triangles of vehicles with a higher index
/// stay where they were built. 64 transforms fill 4 KiB of uniform buffer, read by the G-buffer
/// and shadow vertex shaders.
pub const MAX_MOVING_VEHICLES: usize = 64;

gpu_record! {
    /// The camera of the G-buffer pass (`gbuffer.wgsl`).
    pub struct CameraGpu => "Camera" {
        /// wgpu clip space, depth 0…1.
        clip_from_world: [[f32; 4]; 4],
        /// w = 1: the eye position (m); w = 0: the unit direction toward the eye (orthographic).
        eye_world: [f32; 4],
        /// Vehicle whose triangles the camera does not see ([`NO_INDEX`]: none).
        hidden_vehicle: u32,
        _pad: [u32; 3],
    }
}

gpu_record! {
    /// Per-frame constants of the lighting pass (`lighting.wgsl`).
    pub struct FrameGpu => "Frame" {
        /// As [`CameraGpu::eye_world`].
        eye_world: [f32; 4],
        /// Lit lamps in the lamp buffer (lamps that are off are not uploaded).
        lit_lamps: u32,
        /// Candela-map (map2d) or volume angle-map (volume3d) size, texels.
        map_width: u32,
        map_height: u32,
        /// ln r slices per profile of the volume (volume3d).
        volume_slices: u32,
        /// ln of the volume's distance range, ln m (volume3d).
        ln_r_min: f32,
        ln_r_max: f32,
        /// Luminance of the background (sky), cd/m².
        sky_luminance_cd_m2: f32,
        /// Uniform ambient illuminance, lx (adds ρ_d·E/π to the luminance only).
        ambient_illuminance_lx: f32,
        /// Display mapping of the luminance (`colorimetry::display`).
        disp: colorimetry::display::DisplayParamsGpu,
        /// False-colour scale (`colorimetry::display`).
        fc: colorimetry::display::FalseColorParamsGpu,
    }
}

gpu_record! {
    /// One lit lamp of the lighting pass, grouped by shadow cluster (`shadow::cluster_lamps`).
    pub struct LampGpu => "Lamp" {
        /// World → the lamp's photometric frame (directions only are used).
        lamp_from_world: [[f32; 4]; 4],
        /// The lamp cluster's shadow projection.
        shadow_clip_from_world: [[f32; 4]; 4],
        /// Photometric centre in the world, m.
        position_m: [f32; 3],
        /// Shadow normal offset per metre of distance (about one shadow texel), m/m.
        shadow_offset_per_m: f32,
        /// Linear RGB colour (Y = 1) times `scale`.
        rgb_scaled: [f32; 3],
        /// Intensity factor: dim · tilt factor when on.
        scale: f32,
        /// Profile index (= candela-map layer).
        profile: u32,
        /// Shadow-map layer of the lamp's cluster ([`NO_INDEX`]: unshadowed).
        shadow_layer: u32,
        /// First ln r slice of the lamp's profile in the volume (volume3d).
        volume_first_slice: u32,
        /// The lamp's transmission mask (`mask`): [`MASK_NONE`], [`MASK_NEAREST`],
        /// [`MASK_BILINEAR`], [`MASK_CELLS`] or [`MASK_WINDOW`].
        mask_kind: u32,
        /// Values of the mask in its layer of the mask array (pixels or cells), columns × rows.
        mask_size: [u32; 2],
        /// Layer of the mask array holding the lamp's mask values.
        mask_layer: u32,
        _pad: u32,
        /// The mask's H-V window in the photometric frame, degrees: H min, H max, V min, V max
        /// (half-open, `photometry::adaptive::HvWindow`); 0 outside it.
        mask_window_deg: [f32; 4],
        /// Cells only: the H edges in the mask grid buffer (offset, count) and their bin table
        /// (offset, bins), as `light_data::angle_bins`.
        mask_h_grid: [u32; 4],
        /// Cells only: the same for the V edges.
        mask_v_grid: [u32; 4],
    }
}

gpu_record! {
    /// A profile's angle grid in the `direct` variant's grid buffer (`light_data::pack_direct`):
    /// offsets count f32 elements of that buffer.
    pub struct ProfileGpu => "Profile" {
        /// 0 Type A, 1 Type B, 2 Type C.
        photometric_type: u32,
        h_count: u32,
        v_count: u32,
        h_offset: u32,
        v_offset: u32,
        /// Candela values, h-major (`h_count × v_count`).
        candela_offset: u32,
        /// Bin table of the h angles (`light_data::angle_bins`); 0 bins: a single angle.
        h_bins_offset: u32,
        h_bins: u32,
        v_bins_offset: u32,
        v_bins: u32,
    }
}

gpu_record! {
    /// One shadow map's view (`shadow.wgsl`), at a dynamic offset of [`SHADOW_VIEW_STRIDE`].
    pub struct ShadowViewGpu => "ShadowView" {
        clip_from_world: [[f32; 4]; 4],
        /// The cluster's own vehicle: its triangles never shadow it (render-cpu's rule).
        skip_vehicle: u32,
        _pad: [u32; 3],
    }
}

gpu_record! {
    /// Rigid motion of each vehicle body since the renderer was built (G-buffer and shadow
    /// vertex shaders); identity for vehicles that did not move.
    pub struct VehicleMovesGpu => "VehicleMoves" {
        /// `world_from_vehicle_now · world_from_vehicle_built⁻¹` per vehicle id.
        moved_from_built: [[[f32; 4]; 4]; MAX_MOVING_VEHICLES],
    }
}

gpu_record! {
    /// Per-frame constants of the bare pass (`ceiling.wgsl`).
    pub struct CeilingGpu => "Ceiling" {
        lamp_count: u32,
        /// [`crate::ceiling::CEILING_MAP_SIZE`].
        map_width: u32,
        map_height: u32,
        /// Diffuse albedo of every pixel.
        albedo: f32,
    }
}

gpu_record! {
    /// One lamp of the bare pass.
    pub struct CeilingLampGpu => "CeilingLamp" {
        /// Rows of the lamp_from_world rotation (w unused).
        lamp_from_world_x: [f32; 4],
        lamp_from_world_y: [f32; 4],
        lamp_from_world_z: [f32; 4],
        /// Photometric centre, world m (w unused).
        position_m: [f32; 4],
        /// World → the lamp's depth-map clip space.
        shadow_from_world: [[f32; 4]; 4],
    }
}

/// Byte stride between shadow views in their buffer: the dynamic-offset alignment every adapter
/// accepts (`min_uniform_buffer_offset_alignment` ≤ 256).
pub const SHADOW_VIEW_STRIDE: u64 = 256;

const _: () = assert!(size_of::<ShadowViewGpu>() as u64 <= SHADOW_VIEW_STRIDE);

/// The WGSL declarations of the G-buffer pass's records.
pub fn gbuffer_structs() -> String {
    [CameraGpu::wgsl_struct(), VehicleMovesGpu::wgsl_struct()].concat()
}

/// The WGSL declarations of the bare reference pass's records.
pub fn ceiling_structs() -> String {
    [CeilingGpu::wgsl_struct(), CeilingLampGpu::wgsl_struct()].concat()
}

/// The WGSL declarations of the shadow pass's records.
pub fn shadow_structs() -> String {
    [ShadowViewGpu::wgsl_struct(), VehicleMovesGpu::wgsl_struct()].concat()
}

/// The WGSL declarations of the lighting pass's records (`Frame` needs colorimetry's display
/// structs, which come with its display WGSL).
pub fn lighting_structs() -> String {
    [
        FrameGpu::wgsl_struct(),
        LampGpu::wgsl_struct(),
        ProfileGpu::wgsl_struct(),
        GpuMaterial::wgsl_struct(),
    ]
    .concat()
}

/// The Rust constants the shaders use, as WGSL `const`s.
pub fn wgsl_constants() -> Vec<WgslConst> {
    use scene::material;
    vec![
        WgslConst::U32("NO_INDEX", NO_INDEX),
        WgslConst::U32("MAX_MOVING_VEHICLES", MAX_MOVING_VEHICLES as u32),
        WgslConst::U32("MASK_NONE", MASK_NONE),
        WgslConst::U32("MASK_NEAREST", MASK_NEAREST),
        WgslConst::U32("MASK_BILINEAR", MASK_BILINEAR),
        WgslConst::U32("MASK_CELLS", MASK_CELLS),
        WgslConst::U32("MASK_WINDOW", MASK_WINDOW),
        WgslConst::F32("PI", std::f32::consts::PI),
        WgslConst::F32("DEG", 180.0 / std::f32::consts::PI),
        WgslConst::F32("RETRO_COS_VIEW_MIN", material::RETRO_COS_VIEW_MIN as f32),
        WgslConst::F32("LENS_COS_VIEW_MIN", material::LENS_COS_VIEW_MIN as f32),
    ]
}

/// Layout of a record in the WGSL prelude, laid out by naga, for the layout test.
#[cfg(test)]
pub(crate) fn all_records() -> Vec<(&'static str, usize, Vec<crate::wgsl_layout::RecordField>)> {
    fn one<T: GpuRecord>() -> (&'static str, usize, Vec<crate::wgsl_layout::RecordField>) {
        (T::WGSL_NAME, size_of::<T>(), T::fields())
    }
    vec![
        one::<CameraGpu>(),
        one::<FrameGpu>(),
        one::<LampGpu>(),
        one::<ProfileGpu>(),
        one::<ShadowViewGpu>(),
        one::<VehicleMovesGpu>(),
        one::<GpuMaterial>(),
        one::<CeilingGpu>(),
        one::<CeilingLampGpu>(),
    ]
}

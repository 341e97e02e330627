//! The headless deferred renderer: shadow maps → G-buffer → lighting + display, with readback.

use std::collections::HashMap;
use std::num::NonZeroU64;

use bytemuck::{Pod, Zeroable};
use glam::{DAffine3, DMat4, DVec3, Mat4};
use photometry::IntensityDistribution;
use wgpu::util::DeviceExt;

use crate::context::GpuContext;
use crate::map::MapSpec;
use crate::materials::GpuMaterial;
use crate::readback::PendingRead;
use crate::{GpuError, Variant, shaders, shadow};

/// One world-space triangle with its material index (into the materials given to the renderer)
/// and, for smooth meshes, unit vertex normals (None: the geometric normal is used).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    pub v: [DVec3; 3],
    pub material: u32,
    pub normals: Option<[DVec3; 3]>,
    /// Vehicle the triangle belongs to (None: the world). See [`LampState::vehicle`] and
    /// [`Camera::hidden_vehicle`] for what that changes.
    pub vehicle: Option<u32>,
}

/// A lamp's per-frame state (may change every frame; no resources are rebuilt).
#[derive(Clone, Debug, PartialEq)]
pub struct LampState {
    pub world_from_lamp: DAffine3,
    /// Index into the profiles given to [`Renderer::new`].
    pub profile: usize,
    /// Linear RGB colour of the light, luminance-normalised (Rec. 709 weights: Y = 1).
    pub rgb: [f64; 3],
    /// Photometric scale: dim factor, 0 when off.
    pub scale: f64,
    /// Vehicle carrying the lamp: its triangles never shadow it (render-cpu's rule: the
    /// photometric centre sits inside the body, behind the lens).
    pub vehicle: Option<u32>,
}

/// A camera: its `clip_from_world` (wgpu clip space, depth 0…1) and where the eye is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub clip_from_world: DMat4,
    /// Eye position (perspective), m.
    pub eye_m: DVec3,
    /// For an orthographic camera: the unit direction toward the eye (same for every pixel).
    pub toward_eye: Option<DVec3>,
    /// Vehicle whose triangles the camera does not see (a driver's or lamp view riding on it,
    /// as in render-cpu).
    pub hidden_vehicle: Option<u32>,
}

impl Camera {
    /// Pinhole camera at `eye_m` looking along `forward` with `up` kept up, vertical field of view
    /// `vfov_deg`, for an image of `width`×`height` (near 0.05 m, far 5 km).
    pub fn look(
        eye_m: DVec3,
        forward: DVec3,
        up: DVec3,
        vfov_deg: f64,
        width: u32,
        height: u32,
    ) -> Self {
        let view = DMat4::look_to_rh(eye_m, forward.normalize(), up);
        let proj = DMat4::perspective_rh(
            vfov_deg.to_radians(),
            width as f64 / height as f64,
            0.05,
            5000.0,
        );
        Self {
            clip_from_world: proj * view,
            eye_m,
            toward_eye: None,
            hidden_vehicle: None,
        }
    }

    /// The camera of a scene view, for an image of `width`×`height` (the view's own aspect is
    /// replaced by this one, as the CPU renderer does when it renders at another size).
    pub fn from_view(view: &scene::View, width: u32, height: u32) -> Self {
        let mut v = view.clone();
        v.image_size = [width, height];
        let toward_eye = match v.projection {
            scene::Projection::Perspective { .. } => None,
            scene::Projection::Orthographic { .. } => {
                Some(-v.world_from_camera.x_axis.truncate().normalize())
            }
        };
        let hidden_vehicle = match v.kind {
            scene::ViewKind::Driver | scene::ViewKind::Lamp => v.vehicle.map(|i| i as u32),
            _ => None,
        };
        Self {
            clip_from_world: v.clip_from_world(0.05, 5000.0),
            eye_m: v.eye_m(),
            toward_eye,
            hidden_vehicle,
        }
    }

    fn eye_uniform(&self) -> [f32; 4] {
        match self.toward_eye {
            Some(d) => [d.x as f32, d.y as f32, d.z as f32, 0.0],
            None => [
                self.eye_m.x as f32,
                self.eye_m.y as f32,
                self.eye_m.z as f32,
                1.0,
            ],
        }
    }
}

/// How to render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderConfig {
    pub width: u32,
    pub height: u32,
    pub variant: Variant,
    pub shadows: bool,
    /// Shadow map size (square, per lamp cluster).
    pub shadow_resolution: u32,
    /// Lit lamps of one vehicle within this distance of a cluster's first lamp share its shadow
    /// map, rendered from the members' centroid (`shadow` module doc: the error bound), m.
    /// 0: one map per lamp position.
    pub shadow_cluster_m: f64,
    /// Candela-map size and warp (map2d).
    pub map: MapSpec,
    /// Angle part of the volume (volume3d).
    pub volume_angles: MapSpec,
    /// Number of ln r slices per profile (volume3d).
    pub volume_slices: u32,
    /// Distance range the volume covers, m (light outside it is 0: a documented bound).
    pub volume_range_m: [f64; 2],
}

impl Default for RenderConfig {
    fn default() -> Self {
        Self {
            width: 1280,
            height: 720,
            variant: Variant::Map2d,
            shadows: true,
            shadow_resolution: 1024,
            shadow_cluster_m: 0.25,
            map: MapSpec::default(),
            volume_angles: MapSpec {
                width: 512,
                height: 256,
                h0_deg: 0.25,
                v0_deg: 0.25,
            },
            volume_slices: 64,
            volume_range_m: [0.5, 400.0],
        }
    }
}

/// What the display target shows: `colorimetry`'s display mapping of the luminance, or false
/// colour of the luminance (photopic) or of the illuminance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DisplaySettings {
    Mapped(colorimetry::display::DisplayParamsGpu),
    FalseColorLuminance(colorimetry::display::FalseColorParamsGpu),
    FalseColorIlluminance(colorimetry::display::FalseColorParamsGpu),
}

impl Default for DisplaySettings {
    /// colorimetry's default mapping (log range 0.01–100 cd/m², sRGB).
    fn default() -> Self {
        let m = colorimetry::display::DisplayMapping::new(Default::default())
            .expect("colorimetry's default display settings are valid");
        DisplaySettings::Mapped(m.to_gpu())
    }
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Vertex {
    position: [f32; 3],
    material: u32,
    normal: [f32; 3],
    face_normal: [f32; 3],
    vehicle: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct CameraU {
    clip_from_world: [[f32; 4]; 4],
    eye_world: [f32; 4],
    hidden_vehicle: [u32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct FrameU {
    clip_from_world: [[f32; 4]; 4],
    eye_world: [f32; 4],
    info: [u32; 4],
    map_size: [u32; 4],
    vol_params: [f32; 4],
    env: [f32; 4],
    disp: colorimetry::display::DisplayParamsGpu,
    fc: colorimetry::display::FalseColorParamsGpu,
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct LampU {
    lamp_from_world: [[f32; 4]; 4],
    shadow_clip_from_world: [[f32; 4]; 4],
    position_world: [f32; 4],
    rgb_scale: [f32; 4],
    ids: [u32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ProfileU {
    a: [u32; 4],
    b: [u32; 4],
    /// Bin tables of the direct lookup (`angle_bins`): h table offset, h bins, v table offset,
    /// v bins (0 bins: one angle, no table).
    c: [u32; 4],
}

const SHADOW_STRIDE: u64 = 256;

/// Vehicles whose bodies can move after the renderer is built ([`Renderer::set_vehicle_transforms`]);
/// the triangles of vehicles with a higher index stay where they were built. 64 transforms fill
/// 4 KiB of uniform buffer, read by the G-buffer and shadow vertex shaders.
pub const MAX_MOVING_VEHICLES: usize = 64;

const IDENTITY_F32: [[f32; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// Inverse of the G-buffer's octahedral normal encoding (gbuffer.wgsl).
fn oct_decode(x: f32, y: f32) -> [f32; 3] {
    let mut v = glam::Vec3::new(x, y, 1.0 - x.abs() - y.abs());
    let t = (-v.z).max(0.0);
    v.x += if v.x >= 0.0 { -t } else { t };
    v.y += if v.y >= 0.0 { -t } else { t };
    v.normalize_or_zero().to_array()
}

fn m4(m: DMat4) -> [[f32; 4]; 4] {
    m.as_mat4().to_cols_array_2d()
}

/// The float targets at one pixel ([`Renderer::read_pixel`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelReading {
    /// Illuminance E, lux.
    pub illuminance_lx: f32,
    /// Luminance, linear RGB cd/m² and Y.
    pub luminance: [f32; 4],
    /// World position of the surface seen there, m (None: background).
    pub position_m: Option<[f32; 3]>,
}

/// G-buffer position texel → world position, NaN where the background was hit.
fn position_or_nan(q: &[f32; 4]) -> [f32; 3] {
    if q[3] < 0.5 {
        [f32::NAN; 3]
    } else {
        [q[0], q[1], q[2]]
    }
}

/// Readback of one frame's measurement and display targets.
pub struct FrameImages {
    pub width: u32,
    pub height: u32,
    /// Illuminance E, lux, row-major from the top-left.
    pub illuminance_lx: Vec<f32>,
    /// Luminance, linear RGB cd/m² and its Y (photopic luminance) in the 4th channel.
    pub luminance: Vec<[f32; 4]>,
    /// Display image, sRGB-encoded 8-bit RGBA.
    pub display_rgba8: Vec<[u8; 4]>,
    /// World position of each pixel's surface (NaN where the background was hit), m.
    pub position_m: Vec<[f32; 3]>,
    /// Shading normal of each pixel's surface (interpolated, turned to the eye's side).
    pub normal: Vec<[f32; 3]>,
    /// Geometric normal of each pixel's surface, turned to the eye's side.
    pub geometric_normal: Vec<[f32; 3]>,
}

/// GPU memory the renderer allocated, by purpose (bytes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MemoryReport {
    /// Lamp photometry in the form the variant reads (grid buffers, candela maps or volume).
    pub light_data: u64,
    pub shadow_maps: u64,
    /// G-buffer, depth and output targets.
    pub targets: u64,
    pub geometry: u64,
}

impl MemoryReport {
    pub fn total(&self) -> u64 {
        self.light_data + self.shadow_maps + self.targets + self.geometry
    }
}

/// GPU time of each part of the last frame, ms (from timestamp queries).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PassTimes {
    pub shadows_ms: f64,
    pub gbuffer_ms: f64,
    pub lighting_ms: f64,
}

struct Timing {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    period_ns: f64,
    had_shadows: bool,
}

/// Headless renderer for one scene, one variant and a fixed number of lamps.
pub struct Renderer {
    cfg: RenderConfig,
    device: wgpu::Device,
    queue: wgpu::Queue,
    vertex_buffer: wgpu::Buffer,
    vertex_count: u32,
    camera_buffer: wgpu::Buffer,
    frame_buffer: wgpu::Buffer,
    lamp_buffer: wgpu::Buffer,
    lamp_binding: shaders::LampBinding,
    shadow_view_buffer: wgpu::Buffer,
    /// `moved_from_built` per vehicle (gbuffer.wgsl / shadow.wgsl), [`MAX_MOVING_VEHICLES`] of them.
    vehicle_buffer: wgpu::Buffer,
    lamp_count: usize,
    profile_extents: Vec<[f64; 4]>,
    shadow_maps_rendered: usize,
    lamp_group: u32,
    profile_count: usize,
    gbuffer_pipeline: wgpu::RenderPipeline,
    /// Marks the G-buffer's background pixels (depth 1) after the scene (`fs_background`).
    gbuffer_background_pipeline: wgpu::RenderPipeline,
    shadow_pipeline: wgpu::RenderPipeline,
    /// The lighting pass, specialised per display setting (created when first needed).
    /// Per display key and lamp group (`shadow::lamp_group`), created when first used.
    lighting_pipelines: HashMap<(DisplayKey, u32), LightingPipelines>,
    li_module: wgpu::ShaderModule,
    li_layout: wgpu::PipelineLayout,
    fixed: FixedSpecialisation,
    gbuffer_bind: wgpu::BindGroup,
    shadow_bind: wgpu::BindGroup,
    lighting_bind: wgpu::BindGroup,
    g_position: wgpu::Texture,
    g_normal: wgpu::Texture,
    depth_view: wgpu::TextureView,
    shadow_layer_views: Vec<wgpu::TextureView>,
    out_e: wgpu::Texture,
    out_l: wgpu::Texture,
    out_display: wgpu::Texture,
    memory: MemoryReport,
    timing: Option<Timing>,
    display: DisplaySettings,
    environment: scene::Environment,
    camera: Option<Camera>,
    lamps: Vec<LampState>,
    material_buffer: wgpu::Buffer,
    /// Lamp-lens materials, rewritten each frame from their lamp (upload).
    lens_emission: Vec<LensEmission>,
    /// Samplers of the profiles, for the lenses' intensity toward the eye (empty without lenses).
    lens_samplers: Vec<photometry::sample::Sampler>,
}

/// A lamp-lens material (`GpuMaterial::lens`): each frame its `emitted L` becomes `s·I(d)/A` of
/// lamp `lamp` toward the eye and its emission colour the lamp's (`scene::LampLens`; 0 when the
/// lamp is off or not given). `record` is the material as built.
struct LensEmission {
    material: usize,
    lamp: usize,
    area_m2: f64,
    record: GpuMaterial,
}

/// Pipeline constants fixed when the renderer is built (lighting.wgsl / materials.wgsl overrides).
#[derive(Clone, Copy, Debug)]
struct FixedSpecialisation {
    variant: u32,
    shadows: bool,
    /// Some material has a specular lobe (F0 > 0), retroreflection (R_L or R_A > 0), an
    /// entrance-angle exponent (m ≠ 0).
    specular: bool,
    retro: bool,
    g_beta: bool,
}

/// The display choices the lighting pass is specialised on: mode (mapped / false colour of L /
/// of E) and that mode's switches. The continuous parameters stay in the frame uniform.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct DisplayKey {
    mode: u32,
    modes: [u32; 3],
}

impl DisplayKey {
    /// The sRGB transfer is left to the display target: its pipelines write linear values through
    /// an Rgba8UnormSrgb view of the (Rgba8Unorm) display texture, and the encode (IEC 61966-2-1,
    /// the same curve as colorimetry's `TransferFunction::Srgb`) is the target's conversion —
    /// fixed-function on GPUs, and on llvmpipe cheaper than three `pow` per pixel in the shader.
    fn srgb_view(&self) -> bool {
        self.mode == 0 && self.modes[2] == colorimetry::TransferFunction::Srgb.gpu_code().0
    }

    /// The display target's view format for this key.
    fn display_format(&self) -> wgpu::TextureFormat {
        if self.srgb_view() {
            wgpu::TextureFormat::Rgba8UnormSrgb
        } else {
            wgpu::TextureFormat::Rgba8Unorm
        }
    }

    /// DISP_TRANSFER as the shader sees it (linear where the target encodes).
    fn shader_transfer(&self) -> u32 {
        if self.srgb_view() { 0 } else { self.modes[2] }
    }

    fn of(d: &DisplaySettings) -> Self {
        match d {
            DisplaySettings::Mapped(p) => Self {
                mode: 0,
                modes: [p.modes[0], p.modes[1], p.modes[2]],
            },
            DisplaySettings::FalseColorLuminance(f) => Self {
                mode: 1,
                modes: [f.modes[0], f.modes[1], 0],
            },
            DisplaySettings::FalseColorIlluminance(f) => Self {
                mode: 2,
                modes: [f.modes[0], f.modes[1], 0],
            },
        }
    }
}

/// The lighting pass's two pipelines for one specialisation. They run over the same full-screen
/// triangle, split by the G-buffer's depth (read only): surface pixels (depth < 1, the far clear
/// value) get `fs_lighting`, background pixels `fs_background`; the triangle lies at depth 1, so
/// the split is the depth test `1 > stored` / `1 == stored`. A software rasteriser skips whole
/// blocks that fail the depth test, where an in-shader branch would still run the lamp loop.
struct LightingPipelines {
    surface: wgpu::RenderPipeline,
    background: wgpu::RenderPipeline,
}

impl LightingPipelines {
    fn new(
        device: &wgpu::Device,
        module: &wgpu::ShaderModule,
        layout: &wgpu::PipelineLayout,
        fixed: &FixedSpecialisation,
        display: DisplayKey,
        lamp_group: u32,
    ) -> Self {
        let flag = |b: bool| if b { 1.0 } else { 0.0 };
        let constants = [
            ("VARIANT", fixed.variant as f64),
            ("SHADOWS", flag(fixed.shadows)),
            ("MAT_SPECULAR", flag(fixed.specular)),
            ("MAT_RETRO", flag(fixed.retro)),
            ("MAT_GBETA", flag(fixed.g_beta)),
            ("LAMP_GROUP", lamp_group as f64),
            ("DISPLAY_MODE", display.mode as f64),
            (
                if display.mode == 0 {
                    "DISP_NORM"
                } else {
                    "FC_SCALE"
                },
                display.modes[0] as f64,
            ),
            (
                if display.mode == 0 {
                    "DISP_TONE"
                } else {
                    "FC_MAP"
                },
                display.modes[1] as f64,
            ),
            ("DISP_TRANSFER", display.shader_transfer() as f64),
        ];
        let color = |format| {
            Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })
        };
        let targets = [
            color(wgpu::TextureFormat::R32Float),
            color(wgpu::TextureFormat::Rgba32Float),
            color(display.display_format()),
        ];
        let pipeline = |entry: &str, compare: wgpu::CompareFunction| {
            fullscreen_pipeline(device, layout, module, entry, compare, &constants, &targets)
        };
        Self {
            surface: pipeline("fs_lighting", wgpu::CompareFunction::Greater),
            background: pipeline("fs_background", wgpu::CompareFunction::Equal),
        }
    }
}

/// A pipeline drawing the full-screen triangle at depth 1 (`vs_fullscreen`, fullscreen.wgsl)
/// with the depth test `1 <compare> stored` (read only) and fragment entry `entry`.
fn fullscreen_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    entry: &str,
    compare: wgpu::CompareFunction,
    constants: &[(&str, f64)],
    targets: &[Option<wgpu::ColorTargetState>],
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(entry),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_fullscreen"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: wgpu::TextureFormat::Depth32Float,
            depth_write_enabled: Some(false),
            depth_compare: Some(compare),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(entry),
            compilation_options: wgpu::PipelineCompilationOptions {
                constants,
                zero_initialize_workgroup_memory: false,
            },
            targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}

fn target(
    device: &wgpu::Device,
    w: u32,
    h: u32,
    format: wgpu::TextureFormat,
    label: &str,
) -> wgpu::Texture {
    target_with_views(device, w, h, format, &[], label)
}

fn target_with_views(
    device: &wgpu::Device,
    w: u32,
    h: u32,
    format: wgpu::TextureFormat,
    view_formats: &[wgpu::TextureFormat],
    label: &str,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
        view_formats,
    })
}

fn bgl_entry(binding: u32, ty: wgpu::BindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty,
        count: None,
    }
}

fn storage_ro() -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Storage { read_only: true },
        has_dynamic_offset: false,
        min_binding_size: None,
    }
}

fn uniform(dynamic: bool) -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Uniform,
        has_dynamic_offset: dynamic,
        min_binding_size: None,
    }
}

fn tex(dim: wgpu::TextureViewDimension) -> wgpu::BindingType {
    wgpu::BindingType::Texture {
        sample_type: wgpu::TextureSampleType::Float { filterable: false },
        view_dimension: dim,
        multisampled: false,
    }
}

/// Candela maps and volume slices as the lighting shader reads them: every texel holds the 2×2
/// footprint that starts at it, `(q[i, j], q[i + 1, j], q[i, j + 1], q[i + 1, j + 1])`
/// (neighbours clamped to the edge; Rgba32Float, four times the memory), so a bilinear lookup
/// with f32 weights is one texel load — one cache line — instead of four (hardware filtering's
/// low-precision weights would cost up to ~0.4 % of the neighbour difference). On the software
/// driver the loads are most of a lookup's cost: quads made the lighting 7–12 % (map2d) and
/// 12–17 % (volume3d) faster than (value, right neighbour) pairs with two loads per slice.
fn pack_quads(layers: &[f32], width: usize, height: usize) -> Vec<f32> {
    let (w, h) = (width.max(1), height.max(1));
    let mut out = Vec::with_capacity(layers.len() * 4);
    for layer in layers.chunks(w * h) {
        for j in 0..h {
            let j1 = (j + 1).min(h - 1);
            for i in 0..w {
                let i1 = (i + 1).min(w - 1);
                out.extend([
                    layer[j * w + i],
                    layer[j * w + i1],
                    layer[j1 * w + i],
                    layer[j1 * w + i1],
                ]);
            }
        }
    }
    out
}

/// Lamp photometry packed for the `direct` variant: headers + one f32 array of angles, candela
/// and the angles' bin tables (`angle_bins`).
fn pack_direct(profiles: &[IntensityDistribution]) -> (Vec<ProfileU>, Vec<f32>) {
    let mut headers = Vec::new();
    let mut grid: Vec<f32> = Vec::new();
    for p in profiles {
        let ty = match p.photometric_type {
            photometry::PhotometricType::A => 0,
            photometry::PhotometricType::B => 1,
            photometry::PhotometricType::C => 2,
        };
        let h_angles: Vec<f32> = p.horizontal_deg.iter().map(|&x| x as f32).collect();
        let v_angles: Vec<f32> = p.vertical_deg.iter().map(|&x| x as f32).collect();
        let h_off = grid.len() as u32;
        grid.extend(&h_angles);
        let v_off = grid.len() as u32;
        grid.extend(&v_angles);
        let c_off = grid.len() as u32;
        grid.extend(p.candela_cd.iter().map(|&x| x as f32));
        let mut table = |angles: &[f32]| -> [u32; 2] {
            let bins = angle_bins(angles);
            let at = grid.len() as u32;
            grid.extend(bins.iter().map(|&i| i as f32));
            [at, bins.len() as u32]
        };
        let [ht, hn] = table(&h_angles);
        let [vt, vn] = table(&v_angles);
        headers.push(ProfileU {
            a: [
                ty,
                p.horizontal_deg.len() as u32,
                p.vertical_deg.len() as u32,
                h_off,
            ],
            b: [v_off, c_off, headers.len() as u32, 0],
            c: [ht, hn, vt, vn],
        });
    }
    if grid.is_empty() {
        grid.push(0.0);
    }
    (headers, grid)
}

/// Bin table that replaces the direct lookup's bisection (thesis: "the neighbours are found by
/// bisection") with one load and a short forward scan, same result. `angles` increase strictly
/// (f32, as the shader holds them). K bins of equal width over [first, last], K = span / (smallest
/// step) + 1 (at most 4096), so a bin holds at most one node and the scan takes at most two steps
/// where no bin is clamped. Entry k is a lower bound of the cell index for every x in bin k:
/// the last node at or below the bin's start, less one (the shader computes the bin in f32,
/// which may round a point just below a bin's start into it). Empty for a single angle.
fn angle_bins(angles: &[f32]) -> Vec<u32> {
    let n = angles.len();
    if n < 2 {
        return Vec::new();
    }
    let (first, last) = (angles[0] as f64, angles[n - 1] as f64);
    let min_step = angles
        .windows(2)
        .map(|w| w[1] as f64 - w[0] as f64)
        .fold(f64::INFINITY, f64::min);
    let k = (((last - first) / min_step).ceil() as usize + 1).clamp(1, 4096);
    let width = (last - first) / k as f64;
    let mut lo = 0usize;
    (0..k)
        .map(|b| {
            let start = first + b as f64 * width;
            while lo + 1 < n - 1 && angles[lo + 1] as f64 <= start {
                lo += 1;
            }
            lo.saturating_sub(1) as u32
        })
        .collect()
}

/// Candela maps of every profile (layer-major), sampled at texel centres by
/// `photometry::resample` (the distribution's own bilinear interpolation).
pub fn build_maps(spec: &MapSpec, profiles: &[IntensityDistribution]) -> Vec<f32> {
    let mut out = Vec::with_capacity((spec.width * spec.height) as usize * profiles.len());
    for p in profiles {
        out.extend(photometry::resample::resample(p, spec).candela);
    }
    out
}

impl Renderer {
    /// Builds every resource: geometry, lamp photometry in the variant's form, shadow maps for
    /// `lamp_count` lamps, targets and pipelines.
    pub fn new(
        ctx: &GpuContext,
        cfg: RenderConfig,
        triangles: &[Triangle],
        materials: &[GpuMaterial],
        profiles: &[IntensityDistribution],
        lamp_count: usize,
    ) -> Result<Self, GpuError> {
        if cfg.width == 0 || cfg.height == 0 {
            return Err(GpuError::Config("image size must be at least 1×1".into()));
        }
        if profiles.is_empty() {
            return Err(GpuError::Config(
                "at least one lamp profile is needed".into(),
            ));
        }
        let device = ctx.device.clone();
        let queue = ctx.queue.clone();
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut memory = MemoryReport::default();

        // ---- geometry ----
        let material_count = materials.len().max(1);
        if let Some(t) = triangles
            .iter()
            .find(|t| t.material as usize >= material_count)
        {
            return Err(GpuError::Config(format!(
                "a triangle uses material {} but only {material_count} materials were given",
                t.material
            )));
        }
        let mut verts = Vec::with_capacity(triangles.len() * 3);
        for t in triangles {
            let g = (t.v[1] - t.v[0]).cross(t.v[2] - t.v[0]).normalize_or_zero();
            for (k, v) in t.v.iter().enumerate() {
                let n = t.normals.map_or(DVec3::ZERO, |n| n[k]);
                verts.push(Vertex {
                    position: v.as_vec3().to_array(),
                    material: t.material,
                    normal: n.as_vec3().to_array(),
                    face_normal: g.as_vec3().to_array(),
                    vehicle: t.vehicle.unwrap_or(u32::MAX),
                });
            }
        }
        if verts.is_empty() {
            verts.push(Vertex::zeroed());
        }
        let vertex_count = (triangles.len() * 3) as u32;
        let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("vertices"),
            contents: bytemuck::cast_slice(&verts),
            usage: wgpu::BufferUsages::VERTEX,
        });
        memory.geometry = (verts.len() * size_of::<Vertex>()) as u64;
        let mut mats: Vec<GpuMaterial> = materials.to_vec();
        if mats.is_empty() {
            mats.push(GpuMaterial::zeroed());
        }
        let material_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("materials"),
            contents: bytemuck::cast_slice(&mats),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        });
        let lens_emission: Vec<LensEmission> = mats
            .iter()
            .enumerate()
            .filter_map(|(material, m)| {
                m.lens().map(|(lamp, area_m2)| LensEmission {
                    material,
                    lamp,
                    area_m2: area_m2 as f64,
                    record: *m,
                })
            })
            .collect();
        // Lenses need each profile's intensity toward the eye once per frame (CPU side).
        let lens_samplers = if lens_emission.is_empty() {
            Vec::new()
        } else {
            profiles.iter().map(|p| p.sampler()).collect()
        };

        // ---- uniforms ----
        let camera_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("camera"),
            size: size_of::<CameraU>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame"),
            size: size_of::<FrameU>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let vehicle_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("vehicle transforms"),
            contents: bytemuck::cast_slice(&[IDENTITY_F32; MAX_MOVING_VEHICLES]),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let n_lamps = lamp_count.max(1);
        let lamp_binding = shaders::LampBinding::for_count(
            n_lamps,
            size_of::<LampU>(),
            device.limits().max_uniform_buffer_binding_size,
        );
        let lamp_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("lamps"),
            size: (n_lamps * size_of::<LampU>()) as u64,
            usage: match lamp_binding {
                shaders::LampBinding::Uniform(_) => wgpu::BufferUsages::UNIFORM,
                shaders::LampBinding::Storage => wgpu::BufferUsages::STORAGE,
            } | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let shadow_view_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shadow views"),
            size: n_lamps as u64 * SHADOW_STRIDE,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });

        // ---- lamp photometry in the variant's form ----
        let (mut headers, grid) = pack_direct(profiles);
        let mut map_data: Vec<f32> = vec![0.0; 4];
        let (mut map_w, mut map_h, mut map_layers) = (1u32, 1u32, 1u32);
        let mut vol_data: Vec<f32> = vec![0.0; 4];
        let (mut vol_w, mut vol_h, mut vol_d) = (1u32, 1u32, 1u32);
        match cfg.variant {
            Variant::Direct => {
                memory.light_data = (grid.len() * 4 + headers.len() * size_of::<ProfileU>()) as u64;
            }
            Variant::Map2d => {
                map_data = pack_quads(
                    &build_maps(&cfg.map, profiles),
                    cfg.map.width as usize,
                    cfg.map.height as usize,
                );
                (map_w, map_h, map_layers) = (cfg.map.width, cfg.map.height, profiles.len() as u32);
                memory.light_data = (map_data.len() * 4) as u64;
            }
            Variant::Volume3d => {
                let spec = cfg.volume_angles;
                let maps = build_maps(&spec, profiles);
                let slices = cfg.volume_slices.max(2);
                let (l0, l1) = (cfg.volume_range_m[0].ln(), cfg.volume_range_m[1].ln());
                let texels = (spec.width * spec.height) as usize;
                vol_data = Vec::with_capacity(texels * slices as usize * profiles.len());
                for (pi, h) in headers.iter_mut().enumerate() {
                    h.b[3] = pi as u32 * slices;
                    let m = &maps[pi * texels..(pi + 1) * texels];
                    for k in 0..slices {
                        let r = (l0 + (l1 - l0) * k as f64 / (slices - 1) as f64).exp();
                        let inv_r2 = 1.0 / (r * r);
                        vol_data.extend(m.iter().map(|&i| (i as f64 * inv_r2) as f32));
                    }
                }
                vol_data = pack_quads(&vol_data, spec.width as usize, spec.height as usize);
                (vol_w, vol_h, vol_d) = (spec.width, spec.height, slices * profiles.len() as u32);
                if vol_d > ctx.limits.max_texture_dimension_3d {
                    return Err(GpuError::Config(format!(
                        "volume3d: {} profiles × {slices} slices exceed the adapter's 3D texture depth {}",
                        profiles.len(),
                        ctx.limits.max_texture_dimension_3d
                    )));
                }
                memory.light_data = (vol_data.len() * 4) as u64;
            }
        }
        let profile_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("profiles"),
            contents: bytemuck::cast_slice(&headers),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let grid_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("photometric grids"),
            contents: bytemuck::cast_slice(if cfg.variant == Variant::Direct {
                &grid[..]
            } else {
                &[0.0f32][..]
            }),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let map_tex = device.create_texture_with_data(
            &queue,
            &wgpu::TextureDescriptor {
                label: Some("candela maps"),
                size: wgpu::Extent3d {
                    width: map_w,
                    height: map_h,
                    depth_or_array_layers: map_layers,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba32Float, // pack_quads
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(&map_data),
        );
        let vol_tex = device.create_texture_with_data(
            &queue,
            &wgpu::TextureDescriptor {
                label: Some("I/r² volume"),
                size: wgpu::Extent3d {
                    width: vol_w,
                    height: vol_h,
                    depth_or_array_layers: vol_d,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D3,
                format: wgpu::TextureFormat::Rgba32Float, // pack_quads
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(&vol_data),
        );
        drop(map_data);
        drop(vol_data);

        // ---- shadow maps ----
        let res = cfg.shadow_resolution.max(16);
        let shadow_tex = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow maps"),
            size: wgpu::Extent3d {
                width: res,
                height: res,
                depth_or_array_layers: n_lamps as u32,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Depth32Float,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        memory.shadow_maps = (res as u64) * (res as u64) * 4 * n_lamps as u64;
        let shadow_layer_views = (0..n_lamps as u32)
            .map(|layer| {
                shadow_tex.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: layer,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            })
            .collect();
        let shadow_array_view = shadow_tex.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let shadow_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow compare"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::GreaterEqual),
            ..Default::default()
        });

        // ---- targets ----
        let (w, h) = (cfg.width, cfg.height);
        let g_position = target(
            &device,
            w,
            h,
            wgpu::TextureFormat::Rgba32Float,
            "g position",
        );
        let g_normal = target(&device, w, h, wgpu::TextureFormat::Rgba32Float, "g normal");
        let depth = target(&device, w, h, wgpu::TextureFormat::Depth32Float, "depth");
        let out_e = target(&device, w, h, wgpu::TextureFormat::R32Float, "illuminance");
        let out_l = target(&device, w, h, wgpu::TextureFormat::Rgba32Float, "luminance");
        // Rgba8Unorm bytes; rendered through an sRGB view when the transfer is sRGB
        // (`DisplayKey::srgb_view`)
        let out_display = target_with_views(
            &device,
            w,
            h,
            wgpu::TextureFormat::Rgba8Unorm,
            &[wgpu::TextureFormat::Rgba8UnormSrgb],
            "display",
        );
        memory.targets = (w as u64) * (h as u64) * (16 + 16 + 4 + 4 + 16 + 4);
        let depth_view = depth.create_view(&Default::default());

        // ---- pipelines ----
        let gb_module = shaders::module(&device, "gbuffer", &shaders::gbuffer_source());
        let sh_module = shaders::module(&device, "shadow", &shaders::shadow_source());
        let li_module = shaders::module(
            &device,
            "lighting",
            &shaders::lighting_source(&cfg.map_spec_for_variant(), lamp_binding),
        );

        let gb_bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gbuffer"),
            entries: &[bgl_entry(0, uniform(false)), bgl_entry(1, uniform(false))],
        });
        let sh_bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shadow"),
            entries: &[bgl_entry(0, uniform(true)), bgl_entry(1, uniform(false))],
        });
        use wgpu::TextureViewDimension as D;
        let li_bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("lighting"),
            entries: &[
                bgl_entry(0, uniform(false)),
                bgl_entry(
                    1,
                    match lamp_binding {
                        shaders::LampBinding::Uniform(_) => uniform(false),
                        shaders::LampBinding::Storage => storage_ro(),
                    },
                ),
                bgl_entry(2, storage_ro()),
                bgl_entry(3, tex(D::D2)),
                bgl_entry(4, tex(D::D2)),
                bgl_entry(
                    5,
                    wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: D::D2Array,
                        multisampled: false,
                    },
                ),
                bgl_entry(
                    6,
                    wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                ),
                bgl_entry(7, storage_ro()),
                bgl_entry(8, storage_ro()),
                bgl_entry(9, tex(D::D2Array)),
                bgl_entry(10, tex(D::D3)),
            ],
        });
        let vertex_layout = wgpu::VertexBufferLayout {
            array_stride: size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &[
                wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x3,
                    offset: 0,
                    shader_location: 0,
                },
                wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Uint32,
                    offset: 12,
                    shader_location: 1,
                },
                wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x3,
                    offset: 16,
                    shader_location: 2,
                },
                wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x3,
                    offset: 28,
                    shader_location: 3,
                },
                wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Uint32,
                    offset: 40,
                    shader_location: 4,
                },
            ],
        };
        let layout = |bgl: &wgpu::BindGroupLayout| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: None,
                bind_group_layouts: &[Some(bgl)],
                immediate_size: 0,
            })
        };
        let color = |format| {
            Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })
        };
        let gbuffer_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("gbuffer"),
            layout: Some(&layout(&gb_bgl)),
            vertex: wgpu::VertexState {
                module: &gb_module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(vertex_layout.clone())],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: wgpu::TextureFormat::Depth32Float,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &gb_module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[
                    color(wgpu::TextureFormat::Rgba32Float),
                    color(wgpu::TextureFormat::Rgba32Float),
                ],
            }),
            multiview_mask: None,
            cache: None,
        });
        // Instead of clearing the two float targets (~3 ms a frame at 1280×720 on llvmpipe): a
        // full-screen triangle at depth 1 with the depth test `1 == stored` writes the background
        // marker (position w = 0) where the scene left no surface; the normals there stay stale
        // (write mask empty; nothing reads them: the lighting pass splits by depth too).
        let gbuffer_background_pipeline = fullscreen_pipeline(
            &device,
            &layout(&gb_bgl),
            &gb_module,
            "fs_background",
            wgpu::CompareFunction::Equal,
            &[],
            &[
                color(wgpu::TextureFormat::Rgba32Float),
                Some(wgpu::ColorTargetState {
                    format: wgpu::TextureFormat::Rgba32Float,
                    blend: None,
                    write_mask: wgpu::ColorWrites::empty(),
                }),
            ],
        );
        let shadow_vertex_layout = wgpu::VertexBufferLayout {
            array_stride: size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &[
                wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x3,
                    offset: 0,
                    shader_location: 0,
                },
                wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Uint32,
                    offset: 40,
                    shader_location: 1,
                },
            ],
        };
        let shadow_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shadow"),
            layout: Some(&layout(&sh_bgl)),
            vertex: wgpu::VertexState {
                module: &sh_module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(shadow_vertex_layout)],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: wgpu::TextureFormat::Depth32Float,
                depth_write_enabled: Some(true),
                // reversed depth: nearer = larger
                depth_compare: Some(wgpu::CompareFunction::Greater),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        });
        let fixed = FixedSpecialisation {
            variant: cfg.variant.index(),
            shadows: cfg.shadows,
            specular: mats.iter().any(|m| m.p0[1] > 0.0),
            retro: mats.iter().any(|m| m.p0[3] > 0.0 || m.p1[0] > 0.0),
            g_beta: mats.iter().any(|m| m.p2[0] != 0.0),
        };
        let li_layout = layout(&li_bgl);
        let display = DisplaySettings::default();
        let mut lighting_pipelines = HashMap::new();
        lighting_pipelines.insert(
            (DisplayKey::of(&display), 1),
            LightingPipelines::new(
                &device,
                &li_module,
                &li_layout,
                &fixed,
                DisplayKey::of(&display),
                1,
            ),
        );

        // ---- bind groups ----
        let gbuffer_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gbuffer"),
            layout: &gb_bgl,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: camera_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: vehicle_buffer.as_entire_binding(),
                },
            ],
        });
        let shadow_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow"),
            layout: &sh_bgl,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: &shadow_view_buffer,
                        offset: 0,
                        size: NonZeroU64::new(80),
                    }),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: vehicle_buffer.as_entire_binding(),
                },
            ],
        });
        let view = |t: &wgpu::Texture| t.create_view(&Default::default());
        let map_view = map_tex.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(D::D2Array),
            ..Default::default()
        });
        let lighting_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lighting"),
            layout: &li_bgl,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: lamp_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: material_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&view(&g_position)),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::TextureView(&view(&g_normal)),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: wgpu::BindingResource::TextureView(&shadow_array_view),
                },
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: wgpu::BindingResource::Sampler(&shadow_sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 7,
                    resource: profile_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 8,
                    resource: grid_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 9,
                    resource: wgpu::BindingResource::TextureView(&map_view),
                },
                wgpu::BindGroupEntry {
                    binding: 10,
                    resource: wgpu::BindingResource::TextureView(&view(&vol_tex)),
                },
            ],
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Device(format!("creating the renderer: {e}")));
        }
        Ok(Self {
            cfg,
            device,
            queue,
            vertex_buffer,
            vertex_count,
            camera_buffer,
            frame_buffer,
            lamp_buffer,
            lamp_binding,
            shadow_view_buffer,
            vehicle_buffer,
            lamp_count,
            profile_extents: profiles.iter().map(shadow::lit_extent).collect(),
            shadow_maps_rendered: 0,
            lamp_group: 1,
            profile_count: profiles.len(),
            gbuffer_pipeline,
            gbuffer_background_pipeline,
            shadow_pipeline,
            lighting_pipelines,
            li_module,
            li_layout,
            fixed,
            gbuffer_bind,
            shadow_bind,
            lighting_bind,
            g_position,
            g_normal,
            depth_view,
            shadow_layer_views,
            out_e,
            out_l,
            out_display,
            memory,
            timing: None,
            display,
            environment: scene::Environment {
                sky_luminance_cd_m2: 0.0,
                ambient_illuminance_lx: 0.0,
            },
            camera: None,
            lamps: Vec::new(),
            material_buffer,
            lens_emission,
            lens_samplers,
        })
    }

    /// Turns on per-pass GPU timing (timestamp queries) when the device supports it; returns
    /// whether it is on. Read the times with [`Renderer::pass_times`] after a frame.
    pub fn enable_pass_timing(&mut self) -> bool {
        if !self
            .device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
        {
            return false;
        }
        let queries = self.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("pass timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count: 6,
        });
        let resolve = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamps"),
            size: 48,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamps readback"),
            size: 48,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let period_ns = self.queue.get_timestamp_period() as f64;
        self.timing = Some(Timing {
            queries,
            resolve,
            readback,
            period_ns,
            had_shadows: false,
        });
        true
    }

    /// GPU times of the last rendered frame (waits for it), when timing is on.
    pub fn pass_times(&self) -> Result<Option<PassTimes>, GpuError> {
        let Some(t) = &self.timing else {
            return Ok(None);
        };
        let (tx, rx) = std::sync::mpsc::channel();
        t.readback.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        rx.recv()
            .map_err(|_| GpuError::Device("timestamp readback was dropped".into()))?
            .map_err(|e| GpuError::Device(format!("mapping timestamps: {e}")))?;
        let v: Vec<u64> = {
            let view = t
                .readback
                .get_mapped_range(..)
                .map_err(|e| GpuError::Device(format!("{e:?}")))?;
            bytemuck::cast_slice(&view).to_vec()
        };
        t.readback.unmap();
        let ms = |a: u64, b: u64| b.saturating_sub(a) as f64 * t.period_ns * 1e-6;
        Ok(Some(PassTimes {
            shadows_ms: if t.had_shadows { ms(v[0], v[1]) } else { 0.0 },
            gbuffer_ms: ms(v[2], v[3]),
            lighting_ms: ms(v[4], v[5]),
        }))
    }

    /// Where the lighting pass reads the lamps from (a uniform buffer when they fit).
    pub fn lamp_binding(&self) -> shaders::LampBinding {
        self.lamp_binding
    }

    pub fn config(&self) -> &RenderConfig {
        &self.cfg
    }

    pub fn memory(&self) -> MemoryReport {
        self.memory
    }

    /// Moves vehicle bodies: `moved_from_built[i]` is the rigid transform of vehicle `i` (the
    /// [`Triangle::vehicle`] id) from its pose when the renderer was built to its pose now,
    /// `world_from_vehicle_now · world_from_vehicle_built⁻¹`. Vehicles past the slice (and past
    /// [`MAX_MOVING_VEHICLES`], an error) keep their built pose. Positions and both normals of their
    /// triangles are transformed in the vertex shaders of the G-buffer and shadow passes, so the
    /// lighting pass sees the moved surfaces and the shadow maps the moved occluders. Cheap: one
    /// 4 KiB buffer write, no rebuild; takes effect at the next [`Renderer::render`].
    pub fn set_vehicle_transforms(
        &mut self,
        moved_from_built: &[DAffine3],
    ) -> Result<(), GpuError> {
        if moved_from_built.len() > MAX_MOVING_VEHICLES {
            return Err(GpuError::Config(format!(
                "{} vehicle transforms given; at most {MAX_MOVING_VEHICLES} vehicles can move",
                moved_from_built.len()
            )));
        }
        let mut data = [IDENTITY_F32; MAX_MOVING_VEHICLES];
        for (d, t) in data.iter_mut().zip(moved_from_built) {
            if !t.is_finite() {
                return Err(GpuError::Config(
                    "vehicle transform with a non-finite entry".into(),
                ));
            }
            *d = m4(DMat4::from(*t));
        }
        self.queue
            .write_buffer(&self.vehicle_buffer, 0, bytemuck::cast_slice(&data));
        Ok(())
    }

    pub fn set_camera(&mut self, camera: Camera) {
        self.camera = Some(camera);
    }

    pub fn set_display(&mut self, display: DisplaySettings) {
        self.display = display;
    }

    /// Sky luminance (background) and ambient illuminance (adds ρ_d·E/π to the luminance only;
    /// the illuminance target holds the lamps' light). Default: none.
    pub fn set_environment(&mut self, env: scene::Environment) {
        self.environment = env;
    }

    /// Shadow maps the last frame rendered: one per cluster of lit lamps (`shadow` module doc),
    /// 0 without shadows.
    pub fn shadow_maps_rendered(&self) -> usize {
        self.shadow_maps_rendered
    }

    /// Lamps per shadow lookup in the last frame's lighting pass (`shadow::lamp_group`).
    pub fn lamp_group(&self) -> u32 {
        self.lamp_group
    }

    /// Sets every lamp's state for the next frame (exactly `lamp_count` lamps).
    pub fn set_lamps(&mut self, lamps: &[LampState]) -> Result<(), GpuError> {
        if lamps.len() != self.lamp_count {
            return Err(GpuError::Config(format!(
                "the renderer was built for {} lamps, got {}",
                self.lamp_count,
                lamps.len()
            )));
        }
        if let Some(l) = lamps.iter().find(|l| l.profile >= self.profile_count) {
            return Err(GpuError::Config(format!(
                "lamp profile index {} out of range ({} profiles)",
                l.profile, self.profile_count
            )));
        }
        self.lamps = lamps.to_vec();
        Ok(())
    }

    /// Writes the frame's uniforms; returns the number of shadow clusters (= shadow layers used)
    /// and the lighting pass's lamp group (`shadow::lamp_group`).
    fn upload(&self) -> Result<(usize, u32), GpuError> {
        let cam = self
            .camera
            .ok_or_else(|| GpuError::Config("no camera set".into()))?;
        let clip = cam.clip_from_world;
        let eye = cam.eye_uniform();
        self.queue.write_buffer(
            &self.camera_buffer,
            0,
            bytemuck::bytes_of(&CameraU {
                clip_from_world: m4(clip),
                eye_world: eye,
                hidden_vehicle: [cam.hidden_vehicle.unwrap_or(u32::MAX), 0, 0, 0],
            }),
        );
        let (mw, mh) = match self.cfg.variant {
            Variant::Volume3d => (self.cfg.volume_angles.width, self.cfg.volume_angles.height),
            _ => (self.cfg.map.width, self.cfg.map.height),
        };
        // the display mode and its switches are pipeline constants (`DisplayKey`)
        let (disp, fc) = match self.display {
            DisplaySettings::Mapped(d) => (d, Zeroable::zeroed()),
            DisplaySettings::FalseColorLuminance(f) | DisplaySettings::FalseColorIlluminance(f) => {
                (Zeroable::zeroed(), f)
            }
        };
        let frame = FrameU {
            disp,
            fc,
            clip_from_world: m4(clip),
            eye_world: eye,
            info: [0; 4], // set below, with the lit lamp count
            map_size: [mw, mh, self.cfg.volume_slices.max(2), 0],
            vol_params: [
                self.cfg.volume_range_m[0].ln() as f32,
                self.cfg.volume_range_m[1].ln() as f32,
                self.cfg.volume_slices as f32,
                0.0,
            ],
            env: [
                self.environment.sky_luminance_cd_m2 as f32,
                self.environment.ambient_illuminance_lx as f32,
                0.0,
                0.0,
            ],
        };
        // Lit lamps only (lamps that are off add nothing), cluster by cluster; each lamp carries
        // its cluster's shadow projection and layer.
        let clusters = shadow::cluster_lamps(
            &self.lamps,
            &self.profile_extents,
            self.cfg.shadow_cluster_m,
        );
        let res = self.cfg.shadow_resolution.max(16);
        let mut lamp_data = Vec::with_capacity(self.lamps.len());
        let mut shadow_views = vec![0u8; clusters.len() * SHADOW_STRIDE as usize];
        for (k, c) in clusters.iter().enumerate() {
            let shadow_clip =
                shadow::clip_from_lamp(c.extent) * DMat4::from(c.world_from_shadow.inverse());
            let offset_scale = 1.5 * shadow::texel_tan(c.extent, res);
            for &i in &c.members {
                let l = &self.lamps[i];
                let lamp_from_world = DMat4::from(l.world_from_lamp).inverse();
                let p = l.world_from_lamp.translation;
                lamp_data.push(LampU {
                    lamp_from_world: m4(lamp_from_world),
                    shadow_clip_from_world: m4(shadow_clip),
                    position_world: [p.x as f32, p.y as f32, p.z as f32, offset_scale as f32],
                    rgb_scale: [
                        (l.rgb[0] * l.scale) as f32,
                        (l.rgb[1] * l.scale) as f32,
                        (l.rgb[2] * l.scale) as f32,
                        l.scale as f32,
                    ],
                    // profile (= candela-map layer), shadow layer, unused, first volume slice
                    // (see `pack_direct`)
                    ids: [
                        l.profile as u32,
                        k as u32,
                        0,
                        l.profile as u32 * self.cfg.volume_slices.max(2),
                    ],
                });
            }
            let m: Mat4 = shadow_clip.as_mat4();
            let at = k * SHADOW_STRIDE as usize;
            shadow_views[at..at + 64].copy_from_slice(bytemuck::cast_slice(&m.to_cols_array()));
            let vehicle = self.lamps[c.members[0]].vehicle;
            shadow_views[at + 64..at + 68]
                .copy_from_slice(&vehicle.unwrap_or(u32::MAX).to_ne_bytes());
        }
        for lens in &self.lens_emission {
            let mut m = lens.record;
            let (si_over_a, rgb) = match self.lamps.get(lens.lamp) {
                Some(l) if l.scale > 0.0 => {
                    let toward_eye = cam
                        .toward_eye
                        .unwrap_or(cam.eye_m - l.world_from_lamp.translation);
                    let d = l.world_from_lamp.matrix3.inverse() * toward_eye;
                    let i_cd = l.scale * self.lens_samplers[l.profile].intensity_cd(d.normalize());
                    (i_cd / lens.area_m2, l.rgb)
                }
                _ => (0.0, [0.0; 3]),
            };
            m.p2[1] = si_over_a as f32;
            m.emission = [rgb[0] as f32, rgb[1] as f32, rgb[2] as f32, 0.0];
            self.queue.write_buffer(
                &self.material_buffer,
                (lens.material * size_of::<GpuMaterial>()) as u64,
                bytemuck::bytes_of(&m),
            );
        }
        let frame = FrameU {
            info: [self.cfg.width, self.cfg.height, lamp_data.len() as u32, 0],
            ..frame
        };
        self.queue
            .write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&frame));
        if !lamp_data.is_empty() {
            self.queue
                .write_buffer(&self.lamp_buffer, 0, bytemuck::cast_slice(&lamp_data));
            self.queue
                .write_buffer(&self.shadow_view_buffer, 0, &shadow_views);
        }
        Ok((clusters.len(), shadow::lamp_group(&clusters)))
    }

    /// Encodes and submits one frame (shadow maps, G-buffer, lighting + display).
    pub fn render(&mut self) -> Result<wgpu::SubmissionIndex, GpuError> {
        let (clusters, group) = self.upload()?;
        self.shadow_maps_rendered = if self.cfg.shadows { clusters } else { 0 };
        self.lamp_group = group;
        let mut enc = self.device.create_command_encoder(&Default::default());
        let layers = self.shadow_maps_rendered; // one shadow layer per cluster, 0 without shadows
        let tw = |begin: Option<u32>, end: Option<u32>| {
            self.timing.as_ref().and_then(|t| {
                (begin.is_some() || end.is_some()).then_some(wgpu::RenderPassTimestampWrites {
                    query_set: &t.queries,
                    beginning_of_pass_write_index: begin,
                    end_of_pass_write_index: end,
                })
            })
        };
        {
            for k in 0..layers {
                let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("shadow"),
                    color_attachments: &[],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &self.shadow_layer_views[k],
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(0.0),
                            store: wgpu::StoreOp::Store,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: tw((k == 0).then_some(0), (k + 1 == layers).then_some(1)),
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_pipeline(&self.shadow_pipeline);
                pass.set_bind_group(0, &self.shadow_bind, &[(k as u64 * SHADOW_STRIDE) as u32]);
                pass.set_vertex_buffer(0, self.vertex_buffer.slice(..));
                pass.draw(0..self.vertex_count, 0..1);
            }
        }
        {
            let pv = self.g_position.create_view(&Default::default());
            let nv = self.g_normal.create_view(&Default::default());
            // No colour clears: surfaces write every G-buffer texel they cover and the background
            // pipeline marks the rest (see `gbuffer_background_pipeline`).
            let keep = wgpu::Operations {
                load: wgpu::LoadOp::Load,
                store: wgpu::StoreOp::Store,
            };
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("gbuffer"),
                color_attachments: &[
                    Some(wgpu::RenderPassColorAttachment {
                        view: &pv,
                        depth_slice: None,
                        resolve_target: None,
                        ops: keep,
                    }),
                    Some(wgpu::RenderPassColorAttachment {
                        view: &nv,
                        depth_slice: None,
                        resolve_target: None,
                        ops: keep,
                    }),
                ],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: tw(Some(2), Some(3)),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.gbuffer_pipeline);
            pass.set_bind_group(0, &self.gbuffer_bind, &[]);
            pass.set_vertex_buffer(0, self.vertex_buffer.slice(..));
            pass.draw(0..self.vertex_count, 0..1);
            pass.set_pipeline(&self.gbuffer_background_pipeline);
            pass.draw(0..3, 0..1);
        }
        {
            let key = DisplayKey::of(&self.display);
            let (device, module, layout, fixed) =
                (&self.device, &self.li_module, &self.li_layout, &self.fixed);
            let pipelines = self
                .lighting_pipelines
                .entry((key, group))
                .or_insert_with(|| {
                    LightingPipelines::new(device, module, layout, fixed, key, group)
                });
            let ev = self.out_e.create_view(&Default::default());
            let lv = self.out_l.create_view(&Default::default());
            let dv = self.out_display.create_view(&wgpu::TextureViewDescriptor {
                format: Some(key.display_format()),
                ..Default::default()
            });
            // No clear: the surface and background pipelines together write every pixel (the
            // depth tests `1 > stored` and `1 == stored` cover the depth range [0, 1]), and a clear
            // is a full write of all three targets on a software rasteriser.
            let ops = wgpu::Operations {
                load: wgpu::LoadOp::Load,
                store: wgpu::StoreOp::Store,
            };
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("lighting"),
                color_attachments: &[
                    Some(wgpu::RenderPassColorAttachment {
                        view: &ev,
                        depth_slice: None,
                        resolve_target: None,
                        ops,
                    }),
                    Some(wgpu::RenderPassColorAttachment {
                        view: &lv,
                        depth_slice: None,
                        resolve_target: None,
                        ops,
                    }),
                    Some(wgpu::RenderPassColorAttachment {
                        view: &dv,
                        depth_slice: None,
                        resolve_target: None,
                        ops,
                    }),
                ],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth_view,
                    depth_ops: None, // read only: the G-buffer's depth splits surface / background
                    stencil_ops: None,
                }),
                timestamp_writes: tw(Some(4), Some(5)),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.lighting_bind, &[]);
            pass.set_pipeline(&pipelines.surface);
            pass.draw(0..3, 0..1);
            pass.set_pipeline(&pipelines.background);
            pass.draw(0..3, 0..1);
        }
        if let Some(t) = &mut self.timing {
            t.had_shadows = layers > 0;
            enc.resolve_query_set(&t.queries, 0..6, &t.resolve, 0);
            enc.copy_buffer_to_buffer(&t.resolve, 0, &t.readback, 0, 48);
        }
        Ok(self.queue.submit([enc.finish()]))
    }

    /// Blocks until all submitted work has finished.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map(|_| ())
            .map_err(|e| GpuError::Device(format!("waiting for the GPU: {e}")))
    }

    /// Renders a frame and reads every target back (measurement, display and geometry images).
    pub fn render_and_read(&mut self) -> Result<FrameImages, GpuError> {
        self.render()?;
        let (w, h) = (self.cfg.width, self.cfg.height);
        let [e, l, d, p, n] = self.read_region(
            [
                (&self.out_e, 4),
                (&self.out_l, 16),
                (&self.out_display, 4),
                (&self.g_position, 16),
                (&self.g_normal, 16),
            ],
            [0, 0],
            [w, h],
        )?;
        let e: Vec<f32> = bytemuck::pod_collect_to_vec(&e);
        let l: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&l);
        let d: Vec<[u8; 4]> = bytemuck::pod_collect_to_vec(&d);
        let p: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&p);
        let n: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&n);
        // background texels keep stale normals (no clear): report the cleared value there
        let n: Vec<[f32; 4]> = n
            .iter()
            .zip(&p)
            .map(|(q, pq)| if pq[3] < 0.5 { [0.0; 4] } else { *q })
            .collect();
        Ok(FrameImages {
            width: w,
            height: h,
            illuminance_lx: e,
            luminance: l,
            display_rgba8: d,
            position_m: p.iter().map(position_or_nan).collect(),
            normal: n.iter().map(|q| oct_decode(q[0], q[1])).collect(),
            geometric_normal: n.iter().map(|q| oct_decode(q[2], q[3])).collect(),
        })
    }

    /// Renders a frame and reads back only the display image (what a window shows): one 8-bit
    /// target instead of five, most of the frame time of a window on the software driver. The
    /// returned images have `display_rgba8` filled and every other image empty; the float
    /// targets of this frame stay readable with [`Renderer::read_pixel`].
    pub fn render_and_read_display(&mut self) -> Result<FrameImages, GpuError> {
        self.render()?;
        let (w, h) = (self.cfg.width, self.cfg.height);
        let [d] = self.read_region([(&self.out_display, 4)], [0, 0], [w, h])?;
        Ok(FrameImages {
            width: w,
            height: h,
            illuminance_lx: Vec::new(),
            luminance: Vec::new(),
            display_rgba8: bytemuck::pod_collect_to_vec(&d),
            position_m: Vec::new(),
            normal: Vec::new(),
            geometric_normal: Vec::new(),
        })
    }

    /// The last frame's float targets at one pixel (a lux meter); `None` outside the image.
    pub fn read_pixel(&self, [x, y]: [u32; 2]) -> Result<Option<PixelReading>, GpuError> {
        if x >= self.cfg.width || y >= self.cfg.height {
            return Ok(None);
        }
        let [e, l, p] = self.read_region(
            [(&self.out_e, 4), (&self.out_l, 16), (&self.g_position, 16)],
            [x, y],
            [1, 1],
        )?;
        let e: f32 = bytemuck::pod_read_unaligned(&e);
        let l: [f32; 4] = bytemuck::pod_read_unaligned(&l);
        let p: [f32; 4] = bytemuck::pod_read_unaligned(&p);
        let p = position_or_nan(&p);
        Ok(Some(PixelReading {
            illuminance_lx: e,
            luminance: l,
            position_m: p[0].is_finite().then_some(p),
        }))
    }

    /// Copies the same region of several targets to the CPU in one submission (one wait): tightly
    /// packed rows, top to bottom, per target.
    fn read_region<const N: usize>(
        &self,
        targets: [(&wgpu::Texture, u32); N],
        origin: [u32; 2],
        size: [u32; 2],
    ) -> Result<[Vec<u8>; N], GpuError> {
        let mut enc = self.device.create_command_encoder(&Default::default());
        let reads = targets.map(|(tex, texel_bytes)| {
            PendingRead::record(&self.device, &mut enc, tex, origin, size, texel_bytes)
        });
        self.queue.submit([enc.finish()]);
        PendingRead::finish(&self.device, reads)
    }
}

impl RenderConfig {
    /// The MapSpec whose warp the lighting shader is compiled with (map2d's or the volume's).
    pub fn map_spec_for_variant(&self) -> MapSpec {
        match self.variant {
            Variant::Volume3d => self.volume_angles,
            _ => self.map,
        }
    }
}

#[cfg(test)]
mod tests {
    /// lighting.wgsl `bracket` with the bin table, in f32 as the shader computes it.
    fn bracket_with_bins(angles: &[f32], bins: &[u32], x: f32) -> Option<usize> {
        let n = angles.len();
        let (first, last) = (angles[0], angles[n - 1]);
        if x < first || x > last {
            return None;
        }
        let k = bins.len() as u32;
        let bin = (((x - first) / (last - first) * k as f32) as u32).min(k - 1);
        let mut lo = bins[bin as usize] as usize;
        while lo + 2 < n && angles[lo + 1] <= x {
            lo += 1;
        }
        Some(lo)
    }

    /// The last node ≤ x, at most n − 2 (what the bisection found).
    fn bisect(angles: &[f32], x: f32) -> Option<usize> {
        let n = angles.len();
        if x < angles[0] || x > angles[n - 1] {
            return None;
        }
        let (mut lo, mut hi) = (0, n - 1);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if angles[mid] <= x {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(lo)
    }

    #[test]
    fn bin_tables_find_the_cell_the_bisection_finds() {
        // Uniform, refined around a cut-off (as the synthetic low beam), Type C planes, two
        // nodes, and a grid whose span needs more than 4096 bins (so bins hold several nodes).
        let mut refined: Vec<f32> = (-25..=-3).map(|x| x as f32).collect();
        refined.extend((1..60).map(|k| -3.0 + 0.1 * k as f32));
        refined.extend((3..=10).map(|x| x as f32));
        let grids: Vec<Vec<f32>> = vec![
            (0..=36).map(|k| k as f32 * 5.0).collect(),
            refined,
            (0..24).map(|k| k as f32 * 15.0).collect(),
            vec![-90.0, 90.0],
            (0..=9000).map(|k| -90.0 + k as f32 * 0.02).collect(),
        ];
        for angles in &grids {
            let bins = super::angle_bins(angles);
            assert!(!bins.is_empty() && bins.len() <= 4096);
            let (first, last) = (angles[0], angles[angles.len() - 1]);
            let mut xs: Vec<f32> = angles.clone();
            xs.extend(angles.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            xs.extend(angles.iter().map(|a| a.next_down()));
            xs.extend(angles.iter().map(|a| a.next_up()));
            xs.extend((0..=1000).map(|k| first + (last - first) * k as f32 / 1000.0));
            xs.extend([first - 1.0, last + 1.0]);
            for x in xs {
                assert_eq!(
                    bracket_with_bins(angles, &bins, x),
                    bisect(angles, x),
                    "x = {x} in {} angles {first}…{last}",
                    angles.len()
                );
            }
        }
        assert!(super::angle_bins(&[5.0]).is_empty());
    }

    #[test]
    fn quads_hold_each_texels_footprint_clamped_at_the_edges() {
        // One layer of 3 × 2, then a second layer: layers do not bleed into each other.
        let layers = [
            1.0, 2.0, 3.0, 10.0, 20.0, 30.0, 7.0, 7.0, 7.0, 8.0, 8.0, 9.0,
        ];
        let q = super::pack_quads(&layers, 3, 2);
        assert_eq!(q.len(), 48);
        assert_eq!(q[0..4], [1.0, 2.0, 10.0, 20.0]);
        assert_eq!(q[8..12], [3.0, 3.0, 30.0, 30.0]); // right edge
        assert_eq!(q[12..16], [10.0, 20.0, 10.0, 20.0]); // bottom edge
        assert_eq!(q[20..24], [30.0, 30.0, 30.0, 30.0]); // corner
        assert_eq!(q[24..28], [7.0, 7.0, 8.0, 8.0]); // second layer
        assert_eq!(q[44..48], [9.0, 9.0, 9.0, 9.0]);
    }
}

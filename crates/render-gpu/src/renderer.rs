//! The headless deferred renderer: shadow maps → G-buffer → lighting + display, with read-back.
//! Each pass is its own module (`shadow_pass`, `gbuffer`, `lighting`), the per-frame writes are
//! `upload`, the targets and their read-back `targets`; this module builds them and runs a frame.

use glam::{DAffine3, DMat4};
use photometry::IntensityDistribution;
use wgpu::util::DeviceExt;

use crate::context::GpuContext;
use crate::gbuffer::GBufferPass;
use crate::geometry::{Geometry, Triangle};
use crate::light_data::LightData;
use crate::lighting::{LightingInputs, LightingPass};
use crate::mask::{MaskData, MaskShape};
use crate::materials::GpuMaterial;
use crate::records::{MAX_MOVING_VEHICLES, VehicleMovesGpu, f32_matrix};
use crate::shadow_pass::ShadowPass;
use crate::targets::{FrameImages, PixelReading, Readback, Targets};
use crate::timing::{PassTimes, Timing};
use crate::upload::LensEmission;
use crate::{Camera, DisplaySettings, GpuError, RenderConfig, shaders, shadow};

/// A lamp's per-frame state (may change every frame; no resources are rebuilt).
#[derive(Clone, Debug, PartialEq)]
pub struct LampState {
    /// World from the lamp's photometric frame (the frame its profile's angles are defined in).
    pub world_from_lamp: DAffine3,
    /// Index into the profiles given to [`Renderer::new`].
    pub profile: usize,
    /// Linear RGB colour of the light, luminance-normalised (Rec. 709 weights: Y = 1).
    pub rgb: [f64; 3],
    /// Photometric scale: dim · tilt factor, 0 when off.
    pub scale: f64,
    /// Vehicle carrying the lamp: its triangles never shadow it (render-cpu's rule: the
    /// photometric centre sits inside the body, behind the lens).
    pub vehicle: Option<u32>,
    /// An adaptive lamp's mask: index into the masks given to [`Renderer::with_masks`] (its
    /// values are set by [`Renderer::set_adaptive_state`]); None for a plain lamp.
    pub mask: Option<usize>,
}

/// GPU memory the renderer allocated, by purpose (bytes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MemoryReport {
    /// Lamp photometry in the form the variant reads (grid buffers, candela maps or volume),
    /// and the adaptive lamps' masks.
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

/// A profile that is zero in every direction: what a renderer built without lamps holds, so
/// every variant's resources and shaders stay the same.
fn dark_profile() -> IntensityDistribution {
    IntensityDistribution::new(
        photometry::PhotometricType::A,
        vec![0.0],
        vec![0.0],
        vec![0.0],
        photometry::Symmetry::None,
    )
    .expect("a one-node zero distribution is valid")
}

/// Headless renderer for one scene, one variant and a fixed number of lamps.
pub struct Renderer {
    pub(crate) cfg: RenderConfig,
    pub(crate) device: wgpu::Device,
    pub(crate) queue: wgpu::Queue,
    geometry: Geometry,
    /// [`VehicleMovesGpu`], read by the G-buffer and shadow passes.
    vehicles: wgpu::Buffer,
    pub(crate) shadow: ShadowPass,
    pub(crate) gbuffer: GBufferPass,
    pub(crate) lighting: LightingPass,
    pub(crate) masks: MaskData,
    targets: Targets,
    lamp_binding: shaders::LampBinding,
    lamp_count: usize,
    profile_count: usize,
    pub(crate) profile_extents: Vec<[f64; 4]>,
    shadow_maps_rendered: usize,
    lamp_group: u32,
    memory: MemoryReport,
    timing: Option<Timing>,
    pub(crate) display: DisplaySettings,
    pub(crate) environment: scene::Environment,
    pub(crate) camera: Option<Camera>,
    pub(crate) lamps: Vec<LampState>,
    /// Lamp-lens materials, rewritten each frame from their lamp (upload).
    pub(crate) lens_emission: Vec<LensEmission>,
    /// Samplers of the profiles, for the lenses' intensity toward the eye (empty without lenses).
    pub(crate) lens_samplers: Vec<photometry::sample::Sampler>,
}

impl Renderer {
    /// Builds every resource: geometry, lamp photometry in the variant's form, shadow maps for
    /// `lamp_count` lamps, targets and pipelines. Without profiles (a scene without lamps) the
    /// renderer holds one dark profile and renders the environment alone.
    pub fn new(
        ctx: &GpuContext,
        cfg: RenderConfig,
        triangles: &[Triangle],
        materials: &[GpuMaterial],
        profiles: &[IntensityDistribution],
        lamp_count: usize,
    ) -> Result<Self, GpuError> {
        Self::with_masks(ctx, cfg, triangles, materials, profiles, &[], lamp_count)
    }

    /// [`Renderer::new`] with the masks of adaptive lamps (`crate::mask`): a lamp whose
    /// [`LampState::mask`] is `Some(k)` has its profile multiplied by mask `k`, whose values
    /// every mask starts at 0 (dark) until [`Renderer::set_adaptive_state`] sets them.
    pub fn with_masks(
        ctx: &GpuContext,
        cfg: RenderConfig,
        triangles: &[Triangle],
        materials: &[GpuMaterial],
        profiles: &[IntensityDistribution],
        masks: &[MaskShape],
        lamp_count: usize,
    ) -> Result<Self, GpuError> {
        if cfg.width == 0 || cfg.height == 0 {
            return Err(GpuError::Config("image size must be at least 1×1".into()));
        }
        // What the adapter cannot hold is refused here, before any resource is made (wgpu would
        // otherwise fail inside a call, or run out of memory).
        let max_side = ctx.limits.max_texture_dimension_2d;
        if cfg.width > max_side || cfg.height > max_side {
            return Err(GpuError::Config(format!(
                "image size {}×{} exceeds this adapter's largest texture, {max_side}×{max_side}",
                cfg.width, cfg.height
            )));
        }
        let max_layers = ctx.limits.max_texture_array_layers as usize;
        if lamp_count > max_layers {
            return Err(GpuError::Config(format!(
                "{lamp_count} lamps exceed this adapter's {max_layers} shadow-map layers"
            )));
        }
        let dark = [dark_profile()];
        let profiles = if profiles.is_empty() {
            &dark[..]
        } else {
            profiles
        };
        let device = ctx.device.clone();
        let queue = ctx.queue.clone();
        // Out of memory (a size the adapter cannot hold) and validation errors while building
        // are returned as errors, not raised as panics by wgpu's default handler.
        let oom_scope = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);

        let geometry = Geometry::new(&device, triangles, materials.len().max(1))?;
        let vehicles = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("vehicle transforms"),
            contents: bytemuck::bytes_of(&VehicleMovesGpu {
                moved_from_built: [f32_matrix(DMat4::IDENTITY); MAX_MOVING_VEHICLES],
            }),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let lamp_slots = lamp_count.max(1);
        let lamp_binding = shaders::LampBinding::for_count(
            lamp_slots,
            size_of::<crate::records::LampGpu>(),
            device.limits().max_uniform_buffer_binding_size,
        );
        let light_data = LightData::new(
            &device,
            &queue,
            &cfg,
            profiles,
            ctx.limits.max_texture_dimension_3d,
        )?;
        let masks = MaskData::new(
            &device,
            masks,
            max_side,
            ctx.limits.max_texture_array_layers,
        )?;
        let cache = ctx.pipelines();
        let shadow = ShadowPass::new(&device, &cfg, lamp_slots, &vehicles, cache);
        let targets = Targets::new(&device, cfg.width, cfg.height);
        let gbuffer = GBufferPass::new(&device, &vehicles, cache);
        let mut lighting = LightingPass::new(
            &device,
            &cfg,
            lamp_binding,
            lamp_slots,
            materials,
            LightingInputs {
                targets: &targets,
                shadows: &shadow,
                light_data: &light_data,
                masks: &masks,
            },
            cache,
        );
        let display = DisplaySettings::default();
        lighting.prepare(&device, &display, 1);
        let lens_emission = LensEmission::of(materials);
        // Lenses need each profile's intensity toward the eye once per frame (CPU side).
        let lens_samplers = if lens_emission.is_empty() {
            Vec::new()
        } else {
            profiles.iter().map(|p| p.sampler()).collect()
        };
        let validation = pollster::block_on(scope.pop());
        let oom = pollster::block_on(oom_scope.pop());
        if let Some(e) = oom.or(validation) {
            return Err(GpuError::Device(format!("creating the renderer: {e}")));
        }
        let memory = MemoryReport {
            light_data: light_data.bytes + masks.bytes,
            shadow_maps: shadow.bytes,
            targets: targets.bytes,
            geometry: geometry.bytes,
        };
        Ok(Self {
            cfg,
            device,
            queue,
            geometry,
            vehicles,
            shadow,
            gbuffer,
            lighting,
            masks,
            targets,
            lamp_binding,
            lamp_count,
            profile_count: profiles.len(),
            profile_extents: profiles.iter().map(shadow::lit_extent).collect(),
            shadow_maps_rendered: 0,
            lamp_group: 1,
            memory,
            timing: None,
            display,
            environment: scene::Environment {
                sky_luminance_cd_m2: 0.0,
                ambient_illuminance_lx: 0.0,
            },
            camera: None,
            lamps: Vec::new(),
            lens_emission,
            lens_samplers,
        })
    }

    /// Turns on per-pass GPU timing (timestamp queries) when the device supports it; returns
    /// whether it is on. Read the times with [`Renderer::pass_times`] after a frame.
    pub fn enable_pass_timing(&mut self) -> bool {
        self.timing = Timing::new(&self.device, &self.queue);
        self.timing.is_some()
    }

    /// GPU times of the last rendered frame (waits for it), when timing is on.
    pub fn pass_times(&self) -> Result<Option<PassTimes>, GpuError> {
        self.timing
            .as_ref()
            .map(|t| t.read(&self.device))
            .transpose()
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
    /// [`MAX_MOVING_VEHICLES`], an error) keep their built pose. Positions and both normals of
    /// their triangles are transformed in the vertex shaders of the G-buffer and shadow passes, so
    /// the lighting pass sees the moved surfaces and the shadow maps the moved occluders. Cheap:
    /// one 4 KiB buffer write, no rebuild; takes effect at the next [`Renderer::render`].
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
        let mut moves = VehicleMovesGpu {
            moved_from_built: [f32_matrix(DMat4::IDENTITY); MAX_MOVING_VEHICLES],
        };
        for (d, t) in moves.moved_from_built.iter_mut().zip(moved_from_built) {
            if !t.is_finite() {
                return Err(GpuError::Config(
                    "vehicle transform with a non-finite entry".into(),
                ));
            }
            *d = f32_matrix(DMat4::from(*t));
        }
        self.queue
            .write_buffer(&self.vehicles, 0, bytemuck::bytes_of(&moves));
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
        let masks = self.masks.slots.len();
        if let Some(k) = lamps.iter().filter_map(|l| l.mask).find(|&k| k >= masks) {
            return Err(GpuError::Config(format!(
                "lamp mask index {k} out of range ({masks} masks)"
            )));
        }
        self.lamps = lamps.to_vec();
        Ok(())
    }

    /// Commands adaptive lamp mask `mask` (segment levels or a pixel image, checked against
    /// the mask's shape): one texture write of its values at the next frame, none when `state`
    /// is the state set last (the same pixel image, equal levels). No resource is rebuilt.
    pub fn set_adaptive_state(
        &mut self,
        mask: usize,
        state: &photometry::adaptive::AdaptiveState,
    ) -> Result<(), GpuError> {
        self.masks.set_state(&self.queue, mask, state)
    }

    /// Encodes and submits one frame (shadow maps, G-buffer, lighting + display).
    pub fn render(&mut self) -> Result<wgpu::SubmissionIndex, GpuError> {
        let (clusters, group) = self.upload()?;
        self.shadow_maps_rendered = if self.cfg.shadows { clusters } else { 0 };
        self.lamp_group = group;
        let mut enc = self.device.create_command_encoder(&Default::default());
        let timing = self.timing.as_ref();
        self.shadow
            .encode(&mut enc, &self.geometry, self.shadow_maps_rendered, timing);
        self.gbuffer
            .encode(&mut enc, &self.geometry, &self.targets, timing);
        self.lighting.encode(
            &self.device,
            &mut enc,
            &self.targets,
            &self.display,
            group,
            timing,
        );
        if let Some(t) = &mut self.timing {
            t.had_shadows = self.shadow_maps_rendered > 0;
            t.resolve(&mut enc);
        }
        Ok(self.queue.submit([enc.finish()]))
    }

    /// Blocks until all submitted work has finished.
    pub fn wait(&self) -> Result<(), GpuError> {
        crate::readback::wait(&self.device)
    }

    /// Renders a frame and reads its targets back as `readback` asks.
    pub fn render_and_read_as(&mut self, readback: Readback) -> Result<FrameImages, GpuError> {
        self.render()?;
        self.targets.read(&self.device, &self.queue, readback)
    }

    /// Renders a frame and reads every target back (measurement, display and geometry images).
    pub fn render_and_read(&mut self) -> Result<FrameImages, GpuError> {
        self.render_and_read_as(Readback::Full)
    }

    /// Renders a frame and reads back only the display image (what a window shows): one 8-bit
    /// target instead of five, since copying the float targets out would dominate a window's
    /// frame on a software rasteriser (measured effect: docs/performance.md). The returned
    /// images have `display_rgba8` filled and every other image empty; the float targets of
    /// this frame stay readable with [`Renderer::read_pixel`].
    pub fn render_and_read_display(&mut self) -> Result<FrameImages, GpuError> {
        self.render_and_read_as(Readback::Display)
    }

    /// The last frame's float targets at one pixel (a lux meter); `None` outside the image.
    pub fn read_pixel(&self, pixel: [u32; 2]) -> Result<Option<PixelReading>, GpuError> {
        self.targets.read_pixel(&self.device, &self.queue, pixel)
    }
}

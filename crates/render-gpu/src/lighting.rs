//! The lighting + display pass (lighting.wgsl): per pixel and lit lamp `E = I(d)·cos α / r²`
//! times the shadow visibility, the luminance of the material port, and the display mapping,
//! into the illuminance, luminance and display targets.
//!
//! Every per-frame constant choice is a pipeline constant — display mode, tone curve, transfer
//! function, false-colour scale and map, shadows on/off, which material terms any material of the
//! scene uses, which kinds of lamp mask any lamp has (`mask`), the lamp group — so branches not taken are compiled out (a software rasteriser runs
//! both sides of every branch). One pipeline pair per display setting and lamp group, created when
//! first used.

use std::collections::HashMap;

use crate::bindings::{self, Binding};
use crate::light_data::LightData;
use crate::mask::MaskData;
use crate::materials::GpuMaterial;
use crate::records::{FrameGpu, LampGpu};
use crate::shaders::{self, LampBinding};
use crate::shadow_pass::ShadowPass;
use crate::targets::{self, Targets};
use crate::timing::{Pass, Timing};
use crate::{DisplaySettings, RenderConfig};

/// Pipeline constants fixed when the renderer is built (lighting.wgsl / materials.wgsl overrides).
#[derive(Clone, Copy, Debug)]
pub(crate) struct FixedSpecialisation {
    variant: u32,
    shadows: bool,
    /// Some material has a specular lobe (F0 > 0), retroreflection (R_L or R_A > 0), an
    /// entrance-angle exponent (m ≠ 0).
    specular: bool,
    retro: bool,
    g_beta: bool,
    /// Bit k set when some lamp has a mask of kind k (mask.wgsl `MASK_KINDS`).
    mask_kinds: u32,
}

impl FixedSpecialisation {
    pub fn new(cfg: &RenderConfig, materials: &[GpuMaterial], mask_kinds: u32) -> Self {
        Self {
            mask_kinds,
            variant: cfg.variant.index(),
            shadows: cfg.shadows,
            specular: materials.iter().any(|m| m.gloss_f0 > 0.0),
            retro: materials
                .iter()
                .any(|m| m.retro_rl_cd_m2_lx > 0.0 || m.retro_ra_cd_lx_m2 > 0.0),
            g_beta: materials.iter().any(|m| m.retro_entrance_exponent != 0.0),
        }
    }
}

/// The display choices the lighting pass is specialised on: mode (mapped / false colour of L /
/// of E) and that mode's switches. The continuous parameters stay in the frame uniform.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct DisplayKey {
    mode: u32,
    modes: [u32; 3],
}

impl DisplayKey {
    /// The sRGB transfer is left to the display target: its pipelines write linear values through
    /// an Rgba8UnormSrgb view of the (Rgba8Unorm) display texture, and the encode (IEC 61966-2-1,
    /// the same curve as colorimetry's `TransferFunction::Srgb`) is the target's conversion —
    /// fixed-function on GPUs, and on the software driver cheaper than three `pow` per pixel.
    fn srgb_view(&self) -> bool {
        self.mode == 0 && self.modes[2] == colorimetry::TransferFunction::Srgb.gpu_code().0
    }

    /// The display target's view format for this key.
    fn display_format(&self) -> wgpu::TextureFormat {
        if self.srgb_view() {
            wgpu::TextureFormat::Rgba8UnormSrgb
        } else {
            targets::DISPLAY_FORMAT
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
        cache: Option<&wgpu::PipelineCache>,
    ) -> Self {
        let flag = |b: bool| if b { 1.0 } else { 0.0 };
        let mapped = display.mode == 0;
        let constants = [
            ("VARIANT", fixed.variant as f64),
            ("SHADOWS", flag(fixed.shadows)),
            ("MAT_SPECULAR", flag(fixed.specular)),
            ("MAT_RETRO", flag(fixed.retro)),
            ("MAT_GBETA", flag(fixed.g_beta)),
            ("MASK_KINDS", fixed.mask_kinds as f64),
            ("LAMP_GROUP", lamp_group as f64),
            ("DISPLAY_MODE", display.mode as f64),
            (
                if mapped { "DISP_NORM" } else { "FC_SCALE" },
                display.modes[0] as f64,
            ),
            (
                if mapped { "DISP_TONE" } else { "FC_MAP" },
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
            color(targets::ILLUMINANCE_FORMAT),
            color(targets::LUMINANCE_FORMAT),
            color(display.display_format()),
        ];
        let pipeline = |entry: &str, compare: wgpu::CompareFunction| {
            let fragment = FullscreenFragment {
                entry,
                constants: &constants,
                targets: &targets,
            };
            fullscreen_pipeline(device, layout, module, fragment, compare, cache)
        };
        Self {
            surface: pipeline("fs_lighting", wgpu::CompareFunction::Greater),
            background: pipeline("fs_background", wgpu::CompareFunction::Equal),
        }
    }
}

/// The fragment stage of a full-screen pipeline: its entry point, pipeline constants and
/// colour targets.
pub(crate) struct FullscreenFragment<'a> {
    pub entry: &'a str,
    pub constants: &'a [(&'a str, f64)],
    pub targets: &'a [Option<wgpu::ColorTargetState>],
}

/// A pipeline drawing the full-screen triangle at depth 1 (`vs_fullscreen`, fullscreen.wgsl)
/// with the depth test `1 <compare> stored` (read only) and the fragment stage `fragment`.
pub(crate) fn fullscreen_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    fragment: FullscreenFragment<'_>,
    compare: wgpu::CompareFunction,
    cache: Option<&wgpu::PipelineCache>,
) -> wgpu::RenderPipeline {
    let FullscreenFragment {
        entry,
        constants,
        targets,
    } = fragment;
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
            format: targets::DEPTH_FORMAT,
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
        cache,
    })
}

/// The lighting pass's bindings, in order (lighting.wgsl, lamp_lookup.wgsl and
/// shadow_lookup.wgsl names): frame, lamps, materials, G-buffer, shadow maps, light data.
pub(crate) fn bindings(lamps: LampBinding) -> Vec<Binding> {
    use wgpu::TextureViewDimension as D;
    let mut b = vec![
        Binding::new("var<uniform> frame: Frame", bindings::uniform(false)),
        match lamps {
            LampBinding::Uniform(n) => Binding::new(
                format!("var<uniform> lamps: array<Lamp, {n}>"),
                bindings::uniform(false),
            ),
            LampBinding::Storage => Binding::new(
                "var<storage, read> lamps: array<Lamp>",
                bindings::storage_read_only(),
            ),
        },
        Binding::new(
            "var<storage, read> materials: array<Material>",
            bindings::storage_read_only(),
        ),
        Binding::new("var g_position: texture_2d<f32>", bindings::texture(D::D2)),
        Binding::new("var g_normal: texture_2d<f32>", bindings::texture(D::D2)),
        Binding::new(
            "var shadow_maps: texture_depth_2d_array",
            bindings::depth_texture_array(),
        ),
        Binding::new(
            "var shadow_sampler: sampler_comparison",
            bindings::comparison_sampler(),
        ),
    ];
    b.extend(LightData::bindings());
    b.extend(MaskData::bindings());
    b
}

pub(crate) struct LightingPass {
    module: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    bind_group: wgpu::BindGroup,
    fixed: FixedSpecialisation,
    /// Per display key and lamp group (`shadow::lamp_group`), created when first used.
    pipelines: HashMap<(DisplayKey, u32), LightingPipelines>,
    /// The frame's [`FrameGpu`].
    pub frame: wgpu::Buffer,
    /// The lit lamps' [`LampGpu`] records.
    pub lamps: wgpu::Buffer,
    /// The [`GpuMaterial`] records (lens records rewritten each frame).
    pub materials: wgpu::Buffer,
    /// The context's pipeline cache, for the pipelines made when first used.
    cache: Option<wgpu::PipelineCache>,
}

/// What the lighting pass reads besides its own buffers.
pub(crate) struct LightingInputs<'a> {
    pub targets: &'a Targets,
    pub shadows: &'a ShadowPass,
    pub light_data: &'a LightData,
    pub masks: &'a MaskData,
}

impl LightingPass {
    /// The pass for `lamp_slots` lamp records bound as `lamp_binding`.
    pub fn new(
        device: &wgpu::Device,
        cfg: &RenderConfig,
        lamp_binding: LampBinding,
        lamp_slots: usize,
        materials: &[GpuMaterial],
        inputs: LightingInputs<'_>,
        cache: Option<&wgpu::PipelineCache>,
    ) -> Self {
        use wgpu::util::DeviceExt;
        let frame = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame"),
            size: size_of::<FrameGpu>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let lamps = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("lamps"),
            size: (lamp_slots.max(1) * size_of::<LampGpu>()) as u64,
            usage: match lamp_binding {
                LampBinding::Uniform(_) => wgpu::BufferUsages::UNIFORM,
                LampBinding::Storage => wgpu::BufferUsages::STORAGE,
            } | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let one = [GpuMaterial::lambert(0.0)];
        let records = if materials.is_empty() {
            &one[..]
        } else {
            materials
        };
        let material_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("materials"),
            contents: bytemuck::cast_slice(records),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        });
        let bindings = bindings(lamp_binding);
        let bgl = bindings::layout(device, "lighting", &bindings);
        let view = |t: &wgpu::Texture| t.create_view(&Default::default());
        let (gp, gn) = (
            view(&inputs.targets.g_position),
            view(&inputs.targets.g_normal),
        );
        let mut resources = vec![
            frame.as_entire_binding(),
            lamps.as_entire_binding(),
            material_buffer.as_entire_binding(),
            wgpu::BindingResource::TextureView(&gp),
            wgpu::BindingResource::TextureView(&gn),
            wgpu::BindingResource::TextureView(&inputs.shadows.array_view),
            wgpu::BindingResource::Sampler(&inputs.shadows.sampler),
        ];
        resources.extend(inputs.light_data.resources());
        resources.extend(inputs.masks.resources());
        let bind_group = bindings::group(device, "lighting", &bgl, &resources);
        let module = shaders::module(
            device,
            "lighting",
            &shaders::lighting_source(&cfg.map_spec_for_variant(), lamp_binding),
        );
        Self {
            module,
            layout: shaders::pipeline_layout(device, &bgl),
            bind_group,
            fixed: FixedSpecialisation::new(cfg, records, inputs.masks.kinds),
            pipelines: HashMap::new(),
            frame,
            lamps,
            materials: material_buffer,
            cache: cache.cloned(),
        }
    }

    /// Creates the pipelines for `display` and `lamp_group` unless they exist.
    pub fn prepare(&mut self, device: &wgpu::Device, display: &DisplaySettings, lamp_group: u32) {
        let key = DisplayKey::of(display);
        let (module, layout, fixed) = (&self.module, &self.layout, &self.fixed);
        let cache = self.cache.as_ref();
        self.pipelines.entry((key, lamp_group)).or_insert_with(|| {
            LightingPipelines::new(device, module, layout, fixed, key, lamp_group, cache)
        });
    }

    /// Records the pass for `display` with lamps in groups of `lamp_group`.
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        enc: &mut wgpu::CommandEncoder,
        targets: &Targets,
        display: &DisplaySettings,
        lamp_group: u32,
        timing: Option<&Timing>,
    ) {
        self.prepare(device, display, lamp_group);
        let key = DisplayKey::of(display);
        let pipelines = &self.pipelines[&(key, lamp_group)];
        let ev = targets.illuminance.create_view(&Default::default());
        let lv = targets.luminance.create_view(&Default::default());
        let dv = targets.display.create_view(&wgpu::TextureViewDescriptor {
            format: Some(key.display_format()),
            ..Default::default()
        });
        // No clear: the surface and background pipelines together write every pixel (the
        // depth tests `1 > stored` and `1 == stored` cover the depth range [0, 1]), and a clear
        // is a full write of all three targets on a software rasteriser.
        let attachment = |view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            })
        };
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("lighting"),
            color_attachments: &[attachment(&ev), attachment(&lv), attachment(&dv)],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth,
                depth_ops: None, // read only: the G-buffer's depth splits surface / background
                stencil_ops: None,
            }),
            timestamp_writes: timing.and_then(|t| t.pass_writes(Pass::Lighting, true, true)),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_pipeline(&pipelines.surface);
        pass.draw(0..3, 0..1);
        pass.set_pipeline(&pipelines.background);
        pass.draw(0..3, 0..1);
    }
}

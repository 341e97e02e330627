//! The per-frame upload: camera, frame constants, the lit lamps grouped by shadow cluster with
//! their cluster's shadow view with their masks (adaptive lamps, `mask`), and the lamp-lens
//! materials' emission toward the eye.

use bytemuck::Zeroable;
use glam::DMat4;

use crate::materials::GpuMaterial;
use crate::records::{
    FrameGpu, LampGpu, MASK_NONE, NO_INDEX, SHADOW_VIEW_STRIDE, ShadowViewGpu, f32_matrix,
};
use crate::{DisplaySettings, GpuError, Renderer, shadow};

/// A lamp-lens material (`GpuMaterial::lens`): each frame its `lens_intensity_cd` becomes
/// `s·I(d)` of lamp `lamp` toward the eye and its emission colour the lamp's (`scene::LampLens`;
/// 0 when the lamp is off or not given). `record` is the material as built.
pub(crate) struct LensEmission {
    pub material: usize,
    pub lamp: usize,
    pub record: GpuMaterial,
}

impl LensEmission {
    /// The lens materials among `materials`.
    pub fn of(materials: &[GpuMaterial]) -> Vec<Self> {
        materials
            .iter()
            .enumerate()
            .filter_map(|(material, m)| {
                m.lens().map(|(lamp, _)| LensEmission {
                    material,
                    lamp,
                    record: *m,
                })
            })
            .collect()
    }
}

impl Renderer {
    /// Writes the frame's uniforms; returns the number of shadow clusters (= shadow layers used)
    /// and the lighting pass's lamp group (`shadow::lamp_group`).
    pub(crate) fn upload(&self) -> Result<(usize, u32), GpuError> {
        let cam = self
            .camera
            .ok_or_else(|| GpuError::Config("no camera set".into()))?;
        self.queue
            .write_buffer(&self.gbuffer.camera, 0, bytemuck::bytes_of(&cam.to_gpu()));
        let spec = self.cfg.map_spec_for_variant();
        // the display mode and its switches are pipeline constants (lighting.rs `DisplayKey`)
        let (disp, fc) = match self.display {
            DisplaySettings::Mapped(d) => (d, Zeroable::zeroed()),
            DisplaySettings::FalseColorLuminance(f) | DisplaySettings::FalseColorIlluminance(f) => {
                (Zeroable::zeroed(), f)
            }
        };
        // Lit lamps only (lamps that are off add nothing), cluster by cluster; each lamp carries
        // its cluster's shadow projection and layer.
        let clusters = shadow::cluster_lamps(
            &self.lamps,
            &self.profile_extents,
            self.cfg.shadow_cluster_m,
        );
        let res = self.cfg.shadow_texels();
        let slices = self.cfg.volume_slice_count();
        let mut lamp_data = Vec::with_capacity(self.lamps.len());
        let mut shadow_views = vec![0u8; clusters.len() * SHADOW_VIEW_STRIDE as usize];
        for (k, c) in clusters.iter().enumerate() {
            let shadow_clip =
                shadow::clip_from_lamp(c.extent) * DMat4::from(c.world_from_shadow.inverse());
            let offset_per_m = 1.5 * shadow::texel_tan(c.extent, res);
            for &i in &c.members {
                let l = &self.lamps[i];
                let mask = l.mask.map(|k| &self.masks.slots[k]);
                let p = l.world_from_lamp.translation;
                lamp_data.push(LampGpu {
                    lamp_from_world: f32_matrix(DMat4::from(l.world_from_lamp).inverse()),
                    shadow_clip_from_world: f32_matrix(shadow_clip),
                    position_m: p.as_vec3().to_array(),
                    shadow_offset_per_m: offset_per_m as f32,
                    rgb_scaled: l.rgb.map(|c| (c * l.scale) as f32),
                    scale: l.scale as f32,
                    profile: l.profile as u32,
                    shadow_layer: k as u32,
                    volume_first_slice: l.profile as u32 * slices,
                    mask_kind: mask.map_or(MASK_NONE, |m| m.shape.kind()),
                    mask_size: mask.map_or([0; 2], |m| m.shape.size()),
                    mask_layer: mask.and_then(|m| m.layer).unwrap_or(0),
                    _pad: 0,
                    mask_window_deg: mask
                        .map_or([0.0; 4], |m| m.shape.window_deg().map(|x| x as f32)),
                    mask_h_grid: mask.map_or([0; 4], |m| m.h_grid),
                    mask_v_grid: mask.map_or([0; 4], |m| m.v_grid),
                });
            }
            let view = ShadowViewGpu {
                clip_from_world: f32_matrix(shadow_clip),
                skip_vehicle: self.lamps[c.members[0]].vehicle.unwrap_or(NO_INDEX),
                _pad: [0; 3],
            };
            let at = k * SHADOW_VIEW_STRIDE as usize;
            shadow_views[at..at + size_of::<ShadowViewGpu>()]
                .copy_from_slice(bytemuck::bytes_of(&view));
        }
        for lens in &self.lens_emission {
            let mut m = lens.record;
            let (i_cd, rgb) = match self.lamps.get(lens.lamp) {
                Some(l) if l.scale > 0.0 => {
                    let toward_eye = cam
                        .toward_eye
                        .unwrap_or(cam.eye_m - l.world_from_lamp.translation);
                    let d = l.world_from_lamp.matrix3.inverse() * toward_eye;
                    let mut i = self.lens_samplers[l.profile].intensity_cd(d.normalize());
                    // an adaptive lamp's lens shows its mask toward the eye
                    if let Some(slot) = l.mask.map(|k| &self.masks.slots[k]) {
                        let (h, v) = photometry::frame::hv_deg_from_direction(d);
                        i *= slot
                            .last
                            .as_ref()
                            .map_or(0.0, |s| slot.shape.transmission(s, h, v));
                    }
                    (l.scale * i, l.rgb)
                }
                _ => (0.0, [0.0; 3]),
            };
            m.lens_intensity_cd = i_cd as f32;
            m.emission = rgb.map(|c| c as f32);
            self.queue.write_buffer(
                &self.lighting.materials,
                (lens.material * size_of::<GpuMaterial>()) as u64,
                bytemuck::bytes_of(&m),
            );
        }
        let frame = FrameGpu {
            eye_world: cam.eye_world(),
            lit_lamps: lamp_data.len() as u32,
            map_width: spec.width,
            map_height: spec.height,
            volume_slices: slices,
            ln_r_min: self.cfg.volume_range_m[0].ln() as f32,
            ln_r_max: self.cfg.volume_range_m[1].ln() as f32,
            sky_luminance_cd_m2: self.environment.sky_luminance_cd_m2 as f32,
            ambient_illuminance_lx: self.environment.ambient_illuminance_lx as f32,
            disp,
            fc,
        };
        self.queue
            .write_buffer(&self.lighting.frame, 0, bytemuck::bytes_of(&frame));
        if !lamp_data.is_empty() {
            self.queue
                .write_buffer(&self.lighting.lamps, 0, bytemuck::cast_slice(&lamp_data));
            self.queue
                .write_buffer(&self.shadow.views, 0, &shadow_views);
        }
        Ok((clusters.len(), shadow::lamp_group(&clusters)))
    }
}

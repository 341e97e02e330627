//! [`LiveScene`]: a scene, what its renderers are built from, and its per-frame state.

use std::sync::Arc;

use glam::{DAffine3, DMat4};
use photometry::IntensityDistribution;
use photometry::adaptive::{AdaptiveError, AdaptiveState};
use render_gpu::{
    Camera, FrameImages, GpuAdaptive, GpuContext, GpuMaterial, LampState, MaskShape, Readback,
    RenderConfig, Renderer, Triangle,
};
use scene::{Euler, LampColor, LampId, Scene, VehicleId, VehiclePose};

use crate::LiveError;

/// A scene on the live path: the resolved scene with its current state, and the renderer inputs
/// that do not change from frame to frame (triangles, materials, the distinct photometry
/// profiles, each vehicle's pose when they were taken).
///
/// The state changes only through the setters here (poses, lamp on/dim/aim/colour, the adaptive
/// lamps' segment levels and pixel images, which live once, in the scene's lamps), so every
/// renderer built from it ([`Self::renderer`]) sees the same scene; [`Self::render`] uploads the
/// state and renders one frame. A scene without lamps renders its environment alone.
#[derive(Clone)]
pub struct LiveScene {
    scene: Scene,
    triangles: Vec<Triangle>,
    materials: Vec<GpuMaterial>,
    profiles: Vec<IntensityDistribution>,
    /// The renderer's lamps: first one per scene lamp, in scene order, then the further
    /// segments of segmented lamps whose segments have files of their own (one renderer lamp per
    /// segment, `render_gpu::GpuAdaptive::per_segment`).
    gpu_lamps: Vec<GpuLamp>,
    /// The masks of the adaptive lamps (`render_gpu::mask`).
    masks: Vec<MaskShape>,
    /// Each vehicle's `world_from_vehicle` when the triangles were taken (their bodies are there).
    built_world_from_vehicle: Vec<DMat4>,
}

/// One lamp of the renderer: which scene lamp (and segment) it draws, with which profile and
/// mask.
#[derive(Clone, Debug)]
struct GpuLamp {
    lamp: usize,
    /// The segment of a segmented lamp drawn one renderer lamp per segment (its level scales
    /// it); None: the whole lamp.
    segment: Option<usize>,
    /// Profile index (lamps sharing a distribution share a profile; an adaptive lamp's profile
    /// is its mask's base or its segment's file).
    profile: usize,
    mask: Option<usize>,
}

impl LiveScene {
    /// Takes the scene's geometry and photometry for its renderers.
    pub fn new(scene: Scene) -> Self {
        let mut triangles = Vec::with_capacity(scene.triangle_count());
        for m in &scene.meshes {
            // vertex normals where the mesh has them, as render-cpu shades
            let smooth = m.normals.len() == m.positions_m.len();
            for idx in &m.indices {
                triangles.push(Triangle {
                    v: idx.map(|i| m.positions_m[i as usize]),
                    material: m.material as u32,
                    normals: smooth.then(|| idx.map(|i| m.normals[i as usize])),
                    vehicle: m.vehicle.map(|v| v as u32),
                });
            }
        }
        let materials = scene
            .materials
            .iter()
            .map(GpuMaterial::from_scene)
            .collect();
        let mut distinct: Vec<Arc<IntensityDistribution>> = Vec::new();
        let mut profile = |d: &Arc<IntensityDistribution>| {
            let same = |a: &Arc<IntensityDistribution>| Arc::ptr_eq(a, d) || **a == **d;
            distinct.iter().position(same).unwrap_or_else(|| {
                distinct.push(d.clone());
                distinct.len() - 1
            })
        };
        let mut masks: Vec<MaskShape> = Vec::new();
        let mut push_mask = |m: Option<MaskShape>| {
            m.map(|m| {
                masks.push(m);
                masks.len() - 1
            })
        };
        let (mut gpu_lamps, mut further) = (Vec::new(), Vec::new());
        for (i, l) in scene.lamps.iter().enumerate() {
            let model = l.adaptive().map(|a| a.sampler.model());
            let per_segment = model.and_then(GpuAdaptive::per_segment);
            let masked = model.and_then(|m| GpuAdaptive::from_model(m).ok());
            if let Some(segments) = per_segment {
                for (k, s) in segments.into_iter().enumerate() {
                    let g = GpuLamp {
                        lamp: i,
                        segment: Some(k),
                        profile: profile(&s.distribution),
                        mask: push_mask(s.window),
                    };
                    if k == 0 {
                        gpu_lamps.push(g)
                    } else {
                        further.push(g)
                    }
                }
            } else if let Some(g) = masked {
                // an adaptive lamp renders as its mask's base times the mask
                gpu_lamps.push(GpuLamp {
                    lamp: i,
                    segment: None,
                    profile: profile(&g.base),
                    mask: push_mask(Some(g.mask)),
                });
            } else {
                gpu_lamps.push(GpuLamp {
                    lamp: i,
                    segment: None,
                    profile: profile(&l.distribution),
                    mask: None,
                });
            }
        }
        gpu_lamps.extend(further);
        Self {
            built_world_from_vehicle: scene
                .vehicles
                .iter()
                .map(|v| v.world_from_vehicle)
                .collect(),
            profiles: distinct.iter().map(|a| (**a).clone()).collect(),
            triangles,
            materials,
            gpu_lamps,
            masks,
            scene,
        }
    }

    /// The scene with its current state.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The scene back, with its current state.
    pub fn into_scene(self) -> Scene {
        self.scene
    }

    /// The distinct photometry profiles the renderers hold.
    pub fn profiles(&self) -> &[IntensityDistribution] {
        &self.profiles
    }

    /// Builds a renderer for this scene (`cfg` gives its size, variant, shadows); its
    /// environment is the scene's.
    pub fn renderer(&self, ctx: &GpuContext, cfg: RenderConfig) -> Result<Renderer, LiveError> {
        let mut r = Renderer::with_masks(
            ctx,
            cfg,
            &self.triangles,
            &self.materials,
            &self.profiles,
            &self.masks,
            self.gpu_lamps.len(),
        )?;
        r.set_environment(self.scene.environment);
        Ok(r)
    }

    /// Every renderer lamp's state now: one per scene lamp in scene order, then the further
    /// segments of segmented lamps drawn one lamp per segment (module doc of
    /// `render_gpu::mask`). The renderer's lamp frame is the photometric frame
    /// (`world_from_photometric = photometric_from_world⁻¹`, which includes any frame override).
    pub fn lamp_states(&self) -> Vec<LampState> {
        self.gpu_lamps
            .iter()
            .map(|g| {
                let l = &self.scene.lamps[g.lamp];
                let level = match (g.segment, l.adaptive().map(|a| &a.state)) {
                    (Some(k), Some(AdaptiveState::Levels(levels))) => levels[k] as f64,
                    _ => 1.0,
                };
                LampState {
                    world_from_lamp: DAffine3::from_mat4(l.photometric_from_world().inverse()),
                    profile: g.profile,
                    rgb: l.rgb(),
                    scale: l.intensity_scale() * level,
                    vehicle: l.vehicle.map(|v| v as u32),
                    mask: g.mask,
                }
            })
            .collect()
    }

    /// Rigid motion of each vehicle's body since the triangles were taken,
    /// `world_from_vehicle_now · world_from_vehicle_built⁻¹` (index = scene vehicle, the
    /// triangles' vehicle id), for [`Renderer::set_vehicle_transforms`]. At most
    /// [`render_gpu::MAX_MOVING_VEHICLES`] entries: the bodies of vehicles past that stay where
    /// they were built (their lamps and views still move).
    pub fn vehicle_motions(&self) -> Vec<DAffine3> {
        self.scene
            .vehicles
            .iter()
            .take(render_gpu::MAX_MOVING_VEHICLES)
            .zip(&self.built_world_from_vehicle)
            .map(|(v, b)| DAffine3::from_mat4(v.world_from_vehicle * b.inverse()))
            .collect()
    }

    /// Gives `renderer` the current state: every lamp's (with the adaptive lamps' commands,
    /// uploaded where they changed) and vehicle body's.
    pub fn upload(&self, renderer: &mut Renderer) -> Result<(), LiveError> {
        renderer.set_lamps(&self.lamp_states())?;
        for g in &self.gpu_lamps {
            // a segment drawn as a lamp of its own has its level in its scale, and its window
            // mask takes no command
            if let (Some(k), None, Some(a)) =
                (g.mask, g.segment, self.scene.lamps[g.lamp].adaptive())
            {
                renderer.set_adaptive_state(k, &a.state)?;
            }
        }
        renderer.set_vehicle_transforms(&self.vehicle_motions())?;
        Ok(())
    }

    /// Uploads the current state to `renderer`, renders one frame from `camera` and reads it
    /// back as `readback` asks.
    pub fn render(
        &self,
        renderer: &mut Renderer,
        camera: Camera,
        readback: Readback,
    ) -> Result<FrameImages, LiveError> {
        self.upload(renderer)?;
        renderer.set_camera(camera);
        Ok(renderer.render_and_read_as(readback)?)
    }

    /// Moves a vehicle (its lamps, body and the views riding on it follow).
    pub fn set_vehicle_pose(&mut self, vehicle: VehicleId, pose: VehiclePose) {
        self.scene.set_vehicle_pose(vehicle, pose);
    }

    /// Switches a lamp on or off.
    pub fn set_lamp_on(&mut self, lamp: LampId, on: bool) {
        if let Some(l) = self.scene.lamps.get_mut(lamp) {
            l.on = on;
        }
    }

    /// Sets a lamp's dimming factor (1 = as measured).
    pub fn set_lamp_dim(&mut self, lamp: LampId, dim: f64) {
        if let Some(l) = self.scene.lamps.get_mut(lamp) {
            l.dim = dim;
        }
    }

    /// Re-aims a lamp in its parent frame.
    pub fn set_lamp_aim(&mut self, lamp: LampId, aim: Euler) {
        self.scene.set_lamp_aim(lamp, aim);
    }

    /// Commands an adaptive lamp (segment levels or a pixel image); refused for a plain lamp or
    /// a command that does not fit its model. The command lives in the scene's lamp
    /// ([`scene::Scene::set_lamp_adaptive_state`]) and reaches a renderer at the next
    /// [`Self::upload`].
    pub fn set_lamp_adaptive_state(
        &mut self,
        lamp: LampId,
        state: AdaptiveState,
    ) -> Result<(), AdaptiveError> {
        self.scene.set_lamp_adaptive_state(lamp, state)
    }

    /// Sets a lamp's colour.
    pub fn set_lamp_color(&mut self, lamp: LampId, color: LampColor) {
        self.scene.set_lamp_color(lamp, color);
    }

    /// Switches every lamp of `group` on or off; returns how many.
    pub fn set_group_on(&mut self, group: &str, on: bool) -> usize {
        self.scene.set_group_on(group, on)
    }
}

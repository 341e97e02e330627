//! Lamps placed in a scene: vehicle lamps and fixed luminaires ([`LampInstance`]), their colour
//! ([`LampColor`]) and the photometric-frame override ([`PhotometricFrame`]).
//!
//! Frames, innermost first (`docs/conventions.md`):
//! - photometric: the frame the file's angles are defined in (IES Type A/B/C mapped as in the
//!   conventions: x = reference axis, y left, z up; Type C nadir = −z);
//! - lamp: origin at the photometric centre, x = beam reference axis, y left, z up.
//!   `lamp_from_photometric` fixes files whose maker used another convention; it is never an aim.
//! - parent: the vehicle frame for a vehicle lamp, the world for a fixed luminaire.
//!   `parent_from_lamp = T(position) · R(aim)`.
//! - world: `world_from_lamp = world_from_vehicle · vehicle_from_lamp`.
//!
//! A renderer samples a world direction `d` (from the lamp toward the point) as
//! `I = scale · distribution(photometric_from_world · d)`, `scale = dim · f_tilt` when on, 0 when
//! off. `f_tilt` is the file's TILT multiplying factor at the luminaire's installed tilt (the
//! angle of the lamp frame's up axis from the world's up, `photometry::tilt`), 1 without tilt data.

use std::path::PathBuf;
use std::sync::Arc;

use glam::{DMat3, DMat4, DVec3};
use photometry::adaptive::{AdaptiveError, AdaptiveModel, AdaptiveSampler, AdaptiveState};
use photometry::{IntensityDistribution, TiltTable};
use serde::{Deserialize, Serialize};

use crate::transform::{Euler, hv_deg_from_dir, rotation_from_euler};

/// Index into [`crate::Scene::lamps`].
pub type LampId = usize;

/// Colour of a lamp's light (`colorimetry::lamp::LampColor`): blackbody, daylight, xy or spectrum.
pub use colorimetry::lamp::LampColor;

/// Luminance-normalised linear RGB of `color` in the renderers' working space (linear sRGB /
/// Rec. 709 primaries, D65 white): `colorimetry::lamp::working_rgb`, so Y of the result is 1 and
/// multiplying an illuminance by it never changes lux. An invalid colour gives white (the loader
/// validates colours first).
pub fn working_rgb(color: &LampColor) -> [f64; 3] {
    colorimetry::lamp::working_rgb(color, &colorimetry::RgbSpace::srgb())
}

/// Short description for summaries ("blackbody 2856 K").
pub fn describe_color(color: &LampColor) -> String {
    match color {
        LampColor::Blackbody { kelvin } => format!("blackbody {kelvin} K"),
        LampColor::Daylight { kelvin } => format!("daylight {kelvin} K"),
        LampColor::Xy { x, y } => format!("xy ({x:.4}, {y:.4})"),
        LampColor::Spectrum(s) => match color.xy() {
            Ok([x, y]) => format!(
                "spectrum ({} samples, xy {x:.4}, {y:.4})",
                s.wavelengths_nm().len()
            ),
            Err(_) => format!("spectrum ({} samples)", s.wavelengths_nm().len()),
        },
    }
}

/// Named mapping of a file's photometric frame onto the lamp frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FrameMapping {
    /// The file's angles already follow `docs/conventions.md` (identity).
    #[default]
    Native,
    /// A Type C file measured with the beam along its nadir (−z): nadir → lamp +x,
    /// C0 (+x) → lamp +z (up), C90 (+y) stays lamp +y (left). `Ry(−90°)`.
    TypeCNadirForward,
}

impl FrameMapping {
    /// Rotation `lamp_from_photometric` of this mapping.
    pub fn rotation(self) -> DMat3 {
        match self {
            FrameMapping::Native => DMat3::IDENTITY,
            FrameMapping::TypeCNadirForward => DMat3::from_rotation_y(-std::f64::consts::FRAC_PI_2),
        }
    }
}

/// Photometric-frame override: `lamp_from_photometric = R(rotation) · mapping · mirror`.
/// The mirror (applied first, in the photometric frame) negates y, i.e. swaps left and right
/// (H → −H); use it for left-hand-traffic variants of a right-hand-traffic file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PhotometricFrame {
    pub mirror_h: bool,
    pub mapping: FrameMapping,
    /// Extra rotation after the mapping (same Euler convention as an aim).
    pub rotation: Euler,
}

impl PhotometricFrame {
    /// The 3×3 map from photometric to lamp directions (a rotation, or a reflection when mirrored).
    pub fn lamp_from_photometric(&self) -> DMat3 {
        let mirror = if self.mirror_h {
            DMat3::from_diagonal(DVec3::new(1.0, -1.0, 1.0))
        } else {
            DMat3::IDENTITY
        };
        rotation_from_euler(self.rotation) * self.mapping.rotation() * mirror
    }
}

/// One lamp in the resolved scene, ready to render.
///
/// Its placement (position, aim, frame override) and colour are set through
/// [`crate::Scene::set_lamp_aim`] and [`crate::Scene::set_lamp_color`], which keep the derived
/// transforms, tilt factor and working-space colour in step; they are read through the
/// accessors. `on` and `dim` are plain state.
#[derive(Clone, Debug)]
pub struct LampInstance {
    /// Unique name ("ego/low-beam-left", "street-light-1").
    pub name: String,
    /// Group for switching ("low-beam", "high-beam", "fog", or the lamp's own name).
    pub group: String,
    /// Vehicle carrying it (index into [`crate::Scene::vehicles`]); None for a fixed luminaire.
    pub vehicle: Option<usize>,
    /// Photometry file it came from.
    pub file: PathBuf,
    /// Canonical intensity distribution (absolute cd, the file's own photometric frame).
    pub distribution: Arc<IntensityDistribution>,
    /// The file's TILT multiplying factors (None: `TILT=NONE`, EULUMDAT, synthetic lamps).
    pub tilt: Option<Arc<TiltTable>>,
    /// Luminous flux of the distribution (lm), as integrated by `photometry` (None if unknown).
    pub flux_lm: Option<f64>,
    /// Dimming factor applied to the intensity (1 = as measured).
    pub dim: f64,
    pub on: bool,
    position_m: DVec3,
    aim: Euler,
    frame: PhotometricFrame,
    color: LampColor,
    /// Derived from `color`.
    rgb: [f64; 3],
    /// Derived from `frame`.
    lamp_from_photometric: DMat4,
    /// Derived from `position_m` and `aim`.
    parent_from_lamp: DMat4,
    /// Derived from `parent_from_lamp` and the parent's pose.
    world_from_lamp: DMat4,
    /// Derived from `world_from_lamp` and `lamp_from_photometric`.
    photometric_from_world: DMat4,
    /// Derived from `tilt` and `world_from_lamp`.
    tilt_factor: f64,
    /// A matrix or pixel module and its current command (None: a plain lamp, whose light is
    /// `distribution`). For an adaptive lamp `distribution` is the module fully on.
    adaptive: Option<Adaptive>,
}

/// An adaptive lamp's model (with its samplers) and the state it is commanded to.
#[derive(Clone, Debug)]
pub struct Adaptive {
    pub sampler: Arc<AdaptiveSampler>,
    pub state: AdaptiveState,
}

impl LampInstance {
    /// A lamp (white, on, dim 1, group = name) at `position_m` with `aim` in its parent frame,
    /// posed in the world by `world_from_parent` (identity for a fixed luminaire). The scene
    /// loader builds lamps the same way; this is for programmatic scenes and tests.
    pub fn new(
        name: &str,
        distribution: Arc<IntensityDistribution>,
        position_m: DVec3,
        aim: Euler,
        frame: PhotometricFrame,
        vehicle: Option<usize>,
        world_from_parent: &DMat4,
    ) -> Self {
        let color = LampColor::default();
        let mut lamp = LampInstance {
            name: name.to_string(),
            group: name.to_string(),
            vehicle,
            file: PathBuf::new(),
            flux_lm: Some(distribution.flux_lm()),
            distribution,
            tilt: None,
            tilt_factor: 1.0,
            position_m,
            aim,
            frame,
            lamp_from_photometric: DMat4::from_mat3(frame.lamp_from_photometric()),
            parent_from_lamp: crate::transform::parent_from_child(position_m, aim),
            world_from_lamp: DMat4::IDENTITY,
            photometric_from_world: DMat4::IDENTITY,
            rgb: working_rgb(&color),
            color,
            dim: 1.0,
            on: true,
            adaptive: None,
        };
        lamp.update_world(world_from_parent);
        lamp
    }

    /// The same lamp made adaptive: `model` fully on (every segment at 1, every pixel clear).
    /// `distribution` stays what the caller gave (the module fully on, for analyses that read a
    /// plain distribution).
    pub fn with_adaptive(mut self, model: AdaptiveModel) -> Self {
        let state = model.full_state();
        self.adaptive = Some(Adaptive {
            sampler: Arc::new(model.sampler()),
            state,
        });
        self
    }

    /// The same lamp made adaptive with a prepared `sampler` (shared between the lamps that
    /// name one module) commanded to `state`; refused when `state` does not fit the model.
    pub fn with_adaptive_sampler(
        mut self,
        sampler: Arc<AdaptiveSampler>,
        state: AdaptiveState,
    ) -> Result<Self, AdaptiveError> {
        sampler.model().check_state(&state)?;
        self.adaptive = Some(Adaptive { sampler, state });
        Ok(self)
    }

    /// The matrix or pixel module and its command, None for a plain lamp.
    pub fn adaptive(&self) -> Option<&Adaptive> {
        self.adaptive.as_ref()
    }

    /// Commands an adaptive lamp ([`crate::Scene::set_lamp_adaptive_state`]); refused when the
    /// lamp is plain or the state does not fit its model.
    pub(crate) fn set_adaptive_state(&mut self, state: AdaptiveState) -> Result<(), AdaptiveError> {
        let Some(a) = self.adaptive.as_mut() else {
            return Err(AdaptiveError::WrongControl {
                expected: "nothing (a plain lamp)",
                found: "an adaptive command",
            });
        };
        a.sampler.model().check_state(&state)?;
        a.state = state;
        Ok(())
    }

    /// The same lamp with its file's tilt table (loader).
    pub(crate) fn with_tilt(
        mut self,
        tilt: Option<Arc<TiltTable>>,
        world_from_parent: &DMat4,
    ) -> Self {
        self.tilt = tilt;
        self.update_world(world_from_parent);
        self
    }

    /// Photometric centre in the parent frame (vehicle, or world for a luminaire), m.
    pub fn position_m(&self) -> DVec3 {
        self.position_m
    }

    /// Aim in the parent frame (positive yaw left, positive pitch down).
    pub fn aim(&self) -> Euler {
        self.aim
    }

    /// File-convention fix, applied before the aim.
    pub fn frame(&self) -> PhotometricFrame {
        self.frame
    }

    /// Colour of the light.
    pub fn color(&self) -> &LampColor {
        &self.color
    }

    /// Luminance-normalised working-space RGB of [`Self::color`].
    pub fn rgb(&self) -> [f64; 3] {
        self.rgb
    }

    /// `lamp_from_photometric` as a 4×4 (no translation).
    pub fn lamp_from_photometric(&self) -> DMat4 {
        self.lamp_from_photometric
    }

    /// `parent_from_lamp = T(position_m) · R(aim)`: `vehicle_from_lamp` for vehicle lamps,
    /// `world_from_lamp` for luminaires.
    pub fn parent_from_lamp(&self) -> DMat4 {
        self.parent_from_lamp
    }

    /// `world_from_lamp = world_from_parent · parent_from_lamp`.
    pub fn world_from_lamp(&self) -> DMat4 {
        self.world_from_lamp
    }

    /// `(world_from_lamp · lamp_from_photometric)⁻¹`: world direction → photometric direction.
    pub fn photometric_from_world(&self) -> DMat4 {
        self.photometric_from_world
    }

    /// `f_tilt`: the tilt table at the installed tilt, 1 without one.
    pub fn tilt_factor(&self) -> f64 {
        self.tilt_factor
    }

    /// Re-aims the lamp in its parent frame, posed by `world_from_parent`
    /// ([`crate::Scene::set_lamp_aim`] finds the parent).
    pub(crate) fn set_aim(&mut self, aim: Euler, world_from_parent: &DMat4) {
        self.aim = aim;
        self.parent_from_lamp = crate::transform::parent_from_child(self.position_m, aim);
        self.update_world(world_from_parent);
    }

    /// Sets the colour and its working-space RGB.
    pub(crate) fn set_color(&mut self, color: LampColor) {
        self.rgb = working_rgb(&color);
        self.color = color;
    }

    /// Intensity (cd) this lamp sends along the world direction `dir_world` (lamp → point, any
    /// length > 0), with dim and on/off applied: `scale · I_file(photometric_from_world · d)`.
    /// Bilinear in the file's grid (`photometry::sample`); use a prepared sampler in hot loops.
    pub fn intensity_cd(&self, dir_world: DVec3) -> f64 {
        let d = self.photometric_from_world.transform_vector3(dir_world);
        let scale = self.intensity_scale();
        if scale == 0.0 {
            return 0.0;
        }
        scale
            * match &self.adaptive {
                Some(a) => a.sampler.intensity_cd(&a.state, d),
                None => self.distribution.intensity_cd(d),
            }
    }

    /// Recomputes `world_from_lamp`, `photometric_from_world` and the tilt factor from
    /// `world_from_parent` (the parent moved).
    pub(crate) fn update_world(&mut self, world_from_parent: &DMat4) {
        self.world_from_lamp = *world_from_parent * self.parent_from_lamp;
        self.photometric_from_world = (self.world_from_lamp * self.lamp_from_photometric).inverse();
        self.tilt_factor = self
            .tilt
            .as_ref()
            .map_or(1.0, |t| t.multiplier_at(self.tilt_deg()));
    }

    /// Installed tilt (degrees, 0…180), the argument of the tilt table: the angle of the lamp
    /// frame's up axis (+z) in the world from the world's up. The lamp frame, not the
    /// photometric one: `lamp_from_photometric` fixes a file's convention and is never an aim,
    /// so the lamp frame is how the luminaire stood when it was measured.
    pub fn tilt_deg(&self) -> f64 {
        photometry::tilt::tilt_deg_from_up(self.world_from_lamp.transform_vector3(DVec3::Z))
    }

    /// Photometric centre in world coordinates (m).
    pub fn world_position_m(&self) -> DVec3 {
        self.world_from_lamp.w_axis.truncate()
    }

    /// Beam reference axis (lamp +x) in world coordinates (unit).
    pub fn world_axis(&self) -> DVec3 {
        self.world_from_lamp.x_axis.truncate().normalize()
    }

    /// Factor on the file's intensity: `dim · f_tilt` when on, 0 when off.
    pub fn intensity_scale(&self) -> f64 {
        if self.on {
            self.dim * self.tilt_factor
        } else {
            0.0
        }
    }

    /// A world direction (lamp → point) expressed in the lamp frame (not normalised).
    pub fn lamp_dir_from_world(&self, dir_world: DVec3) -> DVec3 {
        self.world_from_lamp.inverse().transform_vector3(dir_world)
    }

    /// A world direction (lamp → point) expressed in the file's photometric frame (unit): what
    /// the distribution is sampled with.
    pub fn photometric_dir_from_world(&self, dir_world: DVec3) -> DVec3 {
        self.photometric_from_world
            .transform_vector3(dir_world)
            .normalize_or_zero()
    }

    /// Automotive H-V angles (deg, H right, V up) at which this lamp sees a world point.
    pub fn hv_deg_of_world_point(&self, p_world: DVec3) -> [f64; 2] {
        hv_deg_from_dir(self.lamp_dir_from_world(p_world - self.world_position_m()))
    }
}

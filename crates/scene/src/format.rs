//! The scene file as written (TOML): one struct per table, every key documented in
//! `docs/scene-format.md`. Unknown keys are errors. Angles are in degrees, lengths in metres.
//! These types are the lossless, unresolved layer; [`crate::load`] resolves them into a
//! [`crate::Scene`]. They serialise back to TOML ([`SceneFile::to_toml`]) for round trips.

use serde::{Deserialize, Serialize};
use toml::Spanned;

use crate::lamp::FrameMapping;
use crate::view::ViewKind;

fn is_false(b: &bool) -> bool {
    !*b
}

/// A whole scene file (or an included fragment).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Other scene files merged into this one, relative to this file.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub include: Vec<Spanned<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<SceneMeta>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub environment: Option<EnvironmentDef>,
    #[serde(default, rename = "material", skip_serializing_if = "Vec::is_empty")]
    pub materials: Vec<MaterialDef>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub road: Option<RoadDef>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub opendrive: Option<OpenDriveDef>,
    #[serde(default, rename = "vehicle", skip_serializing_if = "Vec::is_empty")]
    pub vehicles: Vec<VehicleDef>,
    #[serde(default, rename = "luminaire", skip_serializing_if = "Vec::is_empty")]
    pub luminaires: Vec<LampDef>,
    #[serde(default, rename = "object", skip_serializing_if = "Vec::is_empty")]
    pub objects: Vec<ObjectDef>,
    #[serde(default, rename = "view", skip_serializing_if = "Vec::is_empty")]
    pub views: Vec<ViewDef>,
    /// `[limits]`: the budget of what the scene may expand to (read from the top file only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<LimitsDef>,
}

/// `[limits]`: raises (or lowers) the load budget (`load::Limits`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsDef {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_triangles: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_lamps: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_files: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_pieces: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_pixels: Option<u64>,
}

impl SceneFile {
    /// Serialises back to TOML text.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string(self)
    }
}

/// `[scene]`: name and description.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneMeta {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
}

/// `[environment]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentDef {
    /// Luminance of the night sky (cd/m²); default 0.001 (a moonless rural sky, order of magnitude).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sky_luminance_cd_m2: Option<f64>,
    /// Uniform ambient illuminance on every surface (lx), e.g. moonlight ≈ 0.1; default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ambient_illuminance_lx: Option<f64>,
}

/// `[[material]]`: a named material, from a preset (`base`) with optional overrides.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialDef {
    pub name: Spanned<String>,
    /// Preset to start from (default "diffuse").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<Spanned<String>>,
    /// ρ_d, diffuse reflectance 0…1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reflectance: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gloss_f0: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gloss_roughness: Option<f64>,
    /// R_L in mcd·m⁻²·lx⁻¹ (road markings).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rl_mcd_m2_lx: Option<f64>,
    /// R_A in cd·lx⁻¹·m⁻² (sheeting).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ra_cd_lx_m2: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observation_ref_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observation_width_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub entrance_ref_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub entrance_exponent: Option<f64>,
    /// Emitted luminance (cd/m²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub luminance_cd_m2: Option<f64>,
    /// Colour of reflected light (rescaled to luminance 1 on load).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tint_rgb: Option<[f64; 3]>,
    /// Colour of emitted light (rescaled to luminance 1 on load).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emission_rgb: Option<[f64; 3]>,
}

/// `color = { … }` of a lamp: exactly one of the keys.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColorDef {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blackbody_k: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub daylight_k: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub xy: Option<[f64; 2]>,
    /// Wavelengths (nm) of `spectrum`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spectrum_nm: Option<Vec<f64>>,
    /// Relative spectral power at `spectrum_nm`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spectrum: Option<Vec<f64>>,
}

/// `photometric = { … }`: photometric-frame override.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhotometricDef {
    /// Mirror H (swap left and right) in the file's frame.
    #[serde(default, skip_serializing_if = "is_false")]
    pub mirror_h: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mapping: Option<FrameMapping>,
    /// Extra rotation [yaw, pitch, roll] in degrees, after the mapping.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotate_deg: Option<[f64; 3]>,
}

/// `[[vehicle.lamp]]` or `[[luminaire]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LampDef {
    pub name: Spanned<String>,
    /// Switching group (default: the name).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub group: Option<String>,
    /// IES or EULUMDAT file, relative to this scene file.
    pub file: Spanned<String>,
    /// Photometric centre in the parent frame (vehicle or world), m.
    pub position_m: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_deg: Option<f64>,
    /// Aim in percent (regulation style), positive LEFT; excludes `yaw_deg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_percent: Option<Spanned<f64>>,
    /// Aim in percent, positive DOWN ("1 % down" = 1.0); excludes `pitch_deg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_percent: Option<Spanned<f64>>,
    /// Aim by the installed cut-off: the inclination (%) of the horizontal part of the cut-off
    /// in the parent frame, negative DOWN ("−1.0" = 1 % down, as UN R48 writes it); the pitch
    /// is found by the cut-off scan (`scene::cutoff`). Excludes `pitch_deg` and `pitch_percent`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cutoff_percent: Option<Spanned<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dim: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub on: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<Spanned<ColorDef>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub photometric: Option<PhotometricDef>,
    /// Declares a left/right pair: a twin at y → −y with yaw and roll negated.
    #[serde(default, skip_serializing_if = "is_false")]
    pub pair: bool,
    /// File for the twin (default: the same file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pair_file: Option<Spanned<String>>,
    /// Mirror the twin's photometry in H too (default false: both lamps of a pair share one
    /// distribution, as real low-beam pairs do).
    #[serde(default, skip_serializing_if = "is_false")]
    pub pair_mirror_h: bool,
}

/// Body of a vehicle: a glTF model, or a plain box.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyDef {
    /// glTF 2.0 file (.gltf or .glb), relative to this scene file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<Spanned<String>>,
    /// Model units → metres (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
    /// "y" (glTF standard: +Y up, +Z forward, +X left; default) or "z" (+Z up, +X forward, +Y left).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub up_axis: Option<Spanned<String>>,
    /// Offset of the model origin in the vehicle frame (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_m: Option<[f64; 3]>,
    /// Extra yaw of the model (deg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_deg: Option<f64>,
    /// Box body size [length, width, height] (m), used when there is no model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size_m: Option<[f64; 3]>,
    /// Material for the box body or for every model primitive (default: from the model, or car-paint).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<Spanned<String>>,
}

/// `[[vehicle]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleDef {
    pub name: Spanned<String>,
    /// World position of the vehicle origin (m); or use `station_m` on the road.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_m: Option<[f64; 3]>,
    /// Distance along the road's centre line (m): places the vehicle on the road.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub station_m: Option<f64>,
    /// Lateral offset from the centre line, positive left (m), with `station_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_m: Option<f64>,
    /// With `station_m`: drive against the road's direction (an oncoming car).
    #[serde(default, skip_serializing_if = "is_false")]
    pub reverse: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dynamic_pitch_deg: Option<f64>,
    /// Driver's eye in the vehicle frame (m); default [−1.9, 0.37, 1.2].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eye_m: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<BodyDef>,
    #[serde(default, rename = "lamp", skip_serializing_if = "Vec::is_empty")]
    pub lamps: Vec<LampDef>,
}

/// `[road]`: a procedural road along a centre line.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadDef {
    /// World position of the centre line's start (m); default origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin_m: Option<[f64; 3]>,
    /// Direction of the centre line at its start, from world +x toward +y (deg); default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading_deg: Option<f64>,
    #[serde(default, rename = "segment", skip_serializing_if = "Vec::is_empty")]
    pub segments: Vec<SegmentDef>,
    /// Lane width (m), default 3.5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lane_width_m: Option<f64>,
    /// Lanes left of the centre line (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lanes_left: Option<u32>,
    /// Lanes right of the centre line (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lanes_right: Option<u32>,
    /// Paved shoulder beyond the outer lanes (m), default 0.5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shoulder_width_m: Option<f64>,
    /// Grass verge beyond the shoulder (m), default 20.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verge_width_m: Option<f64>,
    /// Length of mesh strips along the road (m), default 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_m: Option<f64>,
    /// Surface materials (defaults asphalt-dry, shoulder, grass).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface_material: Option<Spanned<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shoulder_material: Option<Spanned<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verge_material: Option<Spanned<String>>,
    /// Markings; when absent: a dashed centre line and two solid edge lines.
    #[serde(default, rename = "marking", skip_serializing_if = "Option::is_none")]
    pub markings: Option<Vec<MarkingDef>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delineators: Option<DelineatorDef>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trees: Option<TreesDef>,
}

/// `[[road.segment]]`: one piece of the centre line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentDef {
    /// "straight", "arc" or "clothoid".
    pub kind: Spanned<String>,
    pub length_m: f64,
    /// Arc radius (m), positive turning left.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
    /// Clothoid radius at its start / end (m, signed, positive left; absent or inf = straight).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_radius_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_radius_m: Option<f64>,
}

/// `[[road.marking]]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkingDef {
    /// Lateral offset of the line's middle from the centre line, positive left (m).
    pub offset_m: f64,
    /// Line width (m), default 0.12.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width_m: Option<f64>,
    /// "solid" (default) or "dashed".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pattern: Option<Spanned<String>>,
    /// Dash and gap lengths (m), defaults 6 and 12.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dash_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gap_m: Option<f64>,
    /// Default "marking-white".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<Spanned<String>>,
}

/// `[road.delineators]`: posts on both sides with retroreflectors.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DelineatorDef {
    /// Spacing along the road (m), default 50.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spacing_m: Option<f64>,
    /// Distance outside the paved edge (m), default 0.5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_m: Option<f64>,
    /// Post height (m), default 1.0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub post_material: Option<Spanned<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reflector_material: Option<Spanned<String>>,
}

/// `[road.trees]`: simple trees in rows beyond the verge edge of the road.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TreesDef {
    /// Mean spacing (m), default 20.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spacing_m: Option<f64>,
    /// Distance from the paved edge (m), default 6.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_m: Option<f64>,
    /// Tree height (m), default 8.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_m: Option<f64>,
    /// Seed of the placement jitter (default 1): the same seed gives the same trees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

/// `[opendrive]`: import an ASAM OpenDRIVE road network.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpenDriveDef {
    pub file: Spanned<String>,
    /// Map point that becomes the world origin (m, map coordinates); default the map's
    /// bounding-box centre.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin_m: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface_material: Option<Spanned<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub marking_material: Option<Spanned<String>>,
}

/// `[[object]]`: a static object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectDef {
    /// "plane", "board", "box", "sign", "pedestrian", "tree", "post" or "model".
    pub kind: Spanned<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// World position of the object's origin (m); or `station_m` on the road.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_m: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub station_m: Option<f64>,
    /// Lateral offset from the centre line, positive left (m), with `station_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_m: Option<f64>,
    /// Height of the origin above the ground (m) with `station_m`; default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elevation_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_deg: Option<f64>,
    /// Turn (yaw) the object so its front (+x) faces this world point; replaces the heading.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub face_toward_m: Option<[f64; 3]>,
    /// Size, per kind (see docs/scene-format.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size_m: Option<Spanned<Vec<f64>>>,
    /// Mounting height (sign plate bottom, m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<Spanned<String>>,
    /// Shortcut for a Lambertian material with this reflectance (target boards).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reflectance: Option<f64>,
    /// Model file (kind = "model").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<Spanned<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub up_axis: Option<Spanned<String>>,
}

/// `[[view]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewDef {
    pub name: Spanned<String>,
    pub kind: Spanned<ViewKind>,
    /// Vehicle for driver / chase / birds-eye (default: the first vehicle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<Spanned<String>>,
    /// Lamp for kind = "lamp" (default: the first lamp).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lamp: Option<Spanned<String>>,
    /// Free: camera position (m, world); birds-eye: the point under the camera.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_m: Option<[f64; 3]>,
    /// Free: point to look at (m, world); excludes yaw/pitch/roll.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub look_at_m: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_deg: Option<f64>,
    /// Birds-eye altitude (m), default 60; chase height above the vehicle origin, default 3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_m: Option<f64>,
    /// Chase: distance behind the vehicle (m), default 8. Birds-eye: distance ahead of the vehicle
    /// of the point looked down on, default 40.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance_m: Option<f64>,
    /// Vertical field of view (deg), default 40.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vfov_deg: Option<f64>,
    /// Orthographic: the height of the view (m); replaces `vfov_deg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ortho_height_m: Option<f64>,
    /// [width, height] in pixels, default [1280, 720].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub image: Option<[u32; 2]>,
}

//! Scene loading: parse (with includes) → resolve into a [`Scene`].
//!
//! This module reads the file tree (includes, cycle and repeat checks) and holds the
//! [`Builder`] that resolves it: materials here, the road ([`road_def`]), vehicles ([`vehicle`]) and
//! their lamps ([`lamps`]), fixed objects ([`objects`]) and views ([`views`]) in their own files.
//! The geometry those make (road strips, markings, furniture) is built by the domain modules
//! (`crate::road`, `crate::furniture`), not here.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{DMat4, DVec3};
use photometry::IntensityDistribution;
use toml::Spanned;

use crate::error::{Location, SceneError, suggest};
use crate::format::*;
use crate::furniture::{box_body, delineator, pedestrian};
use crate::gltf_import::{self, UpAxis};
use crate::lamp::{LampColor, LampInstance, PhotometricFrame};
use crate::material::{
    LENS_HEIGHT_M, LENS_WIDTH_M, LampLens, Material, MaterialId, MaterialKind, presets,
};
use crate::mesh::Mesh;
use crate::road::{self, Alignment, CrossSection, SegmentKind, SplitMix64};
use crate::transform::{Euler, angle_from_percent, parent_from_child};
use crate::vehicle::{Vehicle, VehiclePose};
use crate::view::{Projection, View, ViewKind, look_at};
use crate::{Environment, Scene, SceneWarning};

mod adaptive;
mod lamps;
mod objects;
mod road_def;
mod values;
mod vehicle;
mod views;

/// Loads a scene file and everything it includes, resolved and ready to render.
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    let text = read_text(path)?;
    load_str(&text, path)
}

/// Loads a scene from text; `path` names it in errors and anchors its relative paths.
pub fn load_str(text: &str, path: &Path) -> Result<Scene, SceneError> {
    let mut sources = Vec::new();
    let mut stack = Vec::new();
    collect(
        text.to_string(),
        path.to_path_buf(),
        &mut sources,
        &mut stack,
        None,
        &mut FileBudget { read: 0, max: 0 },
    )?;
    let mut b = Builder::new(sources);
    b.build()?;
    let mut scene = b.scene;
    scene.source = Some(path.to_path_buf());
    Ok(scene)
}

fn read_text(path: &Path) -> Result<String, SceneError> {
    Ok(user_files::read_to_string(path, MAX_SCENE_FILE_BYTES)?)
}

/// Largest scene file (and included file) read: 16 MiB.
pub const MAX_SCENE_FILE_BYTES: u64 = 16 << 20;

/// Parses one TOML text (a scene file, or a lamp module file) into `T`, turning toml/serde errors
/// into located ones with a suggestion for unknown keys and values.
pub(crate) fn parse_file<T: serde::de::DeserializeOwned>(
    text: &str,
    path: &Path,
) -> Result<T, SceneError> {
    values::check(text, path)?;
    toml::from_str::<T>(text).map_err(|e| {
        let msg = e.message().trim().to_string();
        let offset = e.span().map_or(0, |s| s.start);
        let (key, suggestion) = unknown_and_suggestion(&msg);
        SceneError::Syntax {
            at: Location::at_offset(path, text, offset, key),
            message: msg,
            suggestion,
        }
    })
}

/// From serde's "unknown field `x`, expected one of `a`, `b`" (or "unknown variant …",
/// "expected `a` or `b`"), the unknown word and the closest expected one.
fn unknown_and_suggestion(msg: &str) -> (Option<String>, Option<String>) {
    let ticks: Vec<&str> = msg.split('`').skip(1).step_by(2).collect();
    if !(msg.starts_with("unknown field") || msg.starts_with("unknown variant")) || ticks.is_empty()
    {
        return (None, None);
    }
    let word = ticks[0];
    (
        Some(word.to_string()),
        suggest(word, ticks[1..].iter().copied()),
    )
}

/// Scene files read so far, and how many may be.
struct FileBudget {
    read: u64,
    max: u64,
}

/// A parsed file and the text its spans point into.
struct Source {
    path: PathBuf,
    text: String,
    file: SceneFile,
}

fn collect(
    text: String,
    path: PathBuf,
    out: &mut Vec<Source>,
    stack: &mut Vec<PathBuf>,
    from: Option<Location>,
    budget: &mut FileBudget,
) -> Result<(), SceneError> {
    budget.read += 1;
    let canon = std::fs::canonicalize(&path).unwrap_or_else(|_| path.clone());
    if stack.contains(&canon) {
        return Err(SceneError::Invalid {
            at: from.unwrap_or_else(|| Location::file(&path)),
            message: format!("include cycle: {} includes itself", path.display()),
            suggestion: None,
        });
    }
    if stack.len() > 32 {
        return Err(SceneError::Invalid {
            at: Location::file(&path),
            message: "includes nested deeper than 32".into(),
            suggestion: None,
        });
    }
    let file: SceneFile = parse_file(&text, &path)?;
    if stack.is_empty() {
        budget.max = Limits::from_def(file.limits.as_ref()).max_files;
    }
    if budget.read > budget.max {
        return Err(SceneError::Invalid {
            at: from.unwrap_or_else(|| Location::file(&path)),
            message: over_budget(
                "scene files read (an include counted each time)",
                budget.read as f64,
                "max_files",
                budget.max,
            ),
            suggestion: None,
        });
    }
    stack.push(canon);
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    for inc in &file.include {
        let p = dir.join(inc.get_ref());
        let at = Location::at_offset(&path, &text, inc.span().start, Some("include".into()));
        let t = user_files::read_to_string(&p, MAX_SCENE_FILE_BYTES).map_err(|e| {
            SceneError::Invalid {
                at: at.clone(),
                message: format!("cannot read the included file: {e}"),
                suggestion: None,
            }
        })?;
        collect(t, p, out, stack, Some(at), budget)?;
    }
    stack.pop();
    out.push(Source { path, text, file });
    Ok(())
}

/// What a scene may expand to, so that a small file cannot make the loader run out of memory or
/// time: checked before the work is done (a count computed from the definition), with an error
/// that names the budget. The top scene file's `[limits]` table raises or lowers each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Triangles in every mesh together.
    pub max_triangles: u64,
    /// Lamps of every vehicle and luminaire together (the GPU holds 2048 lamp layers).
    pub max_lamps: u64,
    /// Scene files read, counting a file included twice twice.
    pub max_files: u64,
    /// Pieces one procedural item makes: strips of a road, dashes of a marking, delineator
    /// posts, trees.
    pub max_pieces: u64,
    /// Pixels of every pixel lamp together (each lamp holds its own W × H transmission image).
    pub max_pixels: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_triangles: 10_000_000,
            max_lamps: 2048,
            max_files: 256,
            max_pieces: 200_000,
            max_pixels: 1 << 25,
        }
    }
}

impl Limits {
    fn from_def(d: Option<&LimitsDef>) -> Self {
        let base = Limits::default();
        match d {
            None => base,
            Some(d) => Limits {
                max_triangles: d.max_triangles.unwrap_or(base.max_triangles),
                max_lamps: d.max_lamps.unwrap_or(base.max_lamps),
                max_files: d.max_files.unwrap_or(base.max_files),
                max_pieces: d.max_pieces.unwrap_or(base.max_pieces),
                max_pixels: d.max_pixels.unwrap_or(base.max_pixels),
            },
        }
    }
}

/// The message of an exceeded budget: what, how much, and how to raise it.
pub(crate) fn over_budget(what: &str, count: f64, key: &str, limit: u64) -> String {
    format!(
        "{what}: {count:.0} is more than the scene budget of {limit} ([limits] {key}); raise it \
         with `[limits] {key} = …` in the top scene file if that is intended"
    )
}

/// Default driver's eye (vehicle frame, m): 1.9 m behind the front axle, 0.37 m left of the
/// centre (left-hand drive), 1.2 m above the ground (typical passenger car; assumed).
pub const DEFAULT_EYE_M: [f64; 3] = [-1.9, 0.37, 1.2];
/// Default image size (px).
pub const DEFAULT_IMAGE: [u32; 2] = [1280, 720];
/// Default vertical field of view (deg).
pub const DEFAULT_VFOV_DEG: f64 = 40.0;

/// A photometry file as the scene keeps it: shared by every lamp that names the file.
#[derive(Clone)]
struct LoadedLamp {
    distribution: Arc<IntensityDistribution>,
    tilt: Option<Arc<photometry::TiltTable>>,
    /// A matrix or pixel module (its `distribution` is the module fully on).
    adaptive: Option<Arc<adaptive::LoadedModule>>,
}

struct Builder {
    sources: Vec<Source>,
    scene: Scene,
    material_ids: HashMap<String, MaterialId>,
    material_defs: HashMap<String, (usize, usize)>,
    lamp_cache: HashMap<PathBuf, LoadedLamp>,
    limits: Limits,
    /// Triangles pushed so far.
    triangles: u64,
    /// Pixels of the pixel lamps built so far.
    pixels: u64,
}

type R<T> = Result<T, SceneError>;

impl Builder {
    fn new(sources: Vec<Source>) -> Self {
        let top = sources.last().and_then(|s| s.file.limits.as_ref());
        Self {
            limits: Limits::from_def(top),
            triangles: 0,
            pixels: 0,
            sources,
            scene: Scene::default(),
            material_ids: HashMap::new(),
            material_defs: HashMap::new(),
            lamp_cache: HashMap::new(),
        }
    }

    fn loc(&self, src: usize, offset: usize, key: &str) -> Location {
        let s = &self.sources[src];
        Location::at_offset(&s.path, &s.text, offset, Some(key.to_string()))
    }

    fn invalid<T>(&self, src: usize, offset: usize, key: &str, message: impl Into<String>) -> R<T> {
        Err(SceneError::Invalid {
            at: self.loc(src, offset, key),
            message: message.into(),
            suggestion: None,
        })
    }

    fn path_of(&self, src: usize, rel: &str) -> PathBuf {
        self.sources[src]
            .path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default()
            .join(rel)
    }

    fn warn(&mut self, at: Location, message: impl Into<String>) {
        self.scene.warnings.push(SceneWarning {
            at,
            message: message.into(),
        });
    }

    fn build(&mut self) -> R<()> {
        // Singletons: a later file (the includer comes after its includes) overrides.
        let top = self.sources.len() - 1;
        for s in &self.sources {
            self.scene.files.push(s.path.clone());
        }
        if let Some(meta) = self.sources.iter().rev().find_map(|s| s.file.scene.clone()) {
            self.scene.name = meta.name.unwrap_or_default();
            self.scene.description = meta.description.unwrap_or_default();
        }
        if self.scene.name.is_empty() {
            self.scene.name = self.sources[top]
                .path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
        }
        if let Some(env) = self
            .sources
            .iter()
            .rev()
            .find_map(|s| s.file.environment.clone())
        {
            let d = Environment::default();
            self.scene.environment = Environment {
                sky_luminance_cd_m2: env.sky_luminance_cd_m2.unwrap_or(d.sky_luminance_cd_m2),
                ambient_illuminance_lx: env
                    .ambient_illuminance_lx
                    .unwrap_or(d.ambient_illuminance_lx),
            };
            let e = self.scene.environment;
            if !(e.sky_luminance_cd_m2 >= 0.0 && e.ambient_illuminance_lx >= 0.0)
                || !e.sky_luminance_cd_m2.is_finite()
                || !e.ambient_illuminance_lx.is_finite()
            {
                return self.invalid(
                    top,
                    0,
                    "environment",
                    "sky luminance and ambient illuminance must be finite and ≥ 0",
                );
            }
        }
        // Material definitions by name.
        for si in 0..self.sources.len() {
            for (mi, m) in self.sources[si].file.materials.iter().enumerate() {
                let name = m.name.get_ref().clone();
                if let Some(&(s0, _)) = self.material_defs.get(&name) {
                    let first = self.sources[s0].path.display().to_string();
                    return self.invalid(
                        si,
                        m.name.span().start,
                        "material.name",
                        format!("material `{name}` is defined twice (first in {first})"),
                    );
                }
                self.material_defs.insert(name, (si, mi));
            }
        }
        // Road (last definition wins).
        if let Some(si) = (0..self.sources.len())
            .rev()
            .find(|&i| self.sources[i].file.road.is_some())
        {
            self.build_road(si)?;
            self.check_triangles(si, "road")?;
        }
        if let Some(si) = (0..self.sources.len())
            .rev()
            .find(|&i| self.sources[i].file.opendrive.is_some())
        {
            self.build_opendrive(si)?;
            self.check_triangles(si, "opendrive")?;
        }
        for si in 0..self.sources.len() {
            for vi in 0..self.sources[si].file.vehicles.len() {
                self.build_vehicle(si, vi)?;
                self.check_triangles(si, "vehicle")?;
            }
            for li in 0..self.sources[si].file.luminaires.len() {
                let def = self.sources[si].file.luminaires[li].clone();
                self.build_lamps(si, &def, None, "luminaire")?;
            }
            for oi in 0..self.sources[si].file.objects.len() {
                self.build_object(si, oi)?;
                self.check_triangles(si, "object")?;
            }
        }
        let mut explicit = Vec::new();
        for si in 0..self.sources.len() {
            for vi in 0..self.sources[si].file.views.len() {
                let v = self.build_view(si, vi)?;
                if let Some(old) = self.scene.views.iter().position(|x| x.name == v.name) {
                    self.scene.views[old] = v;
                } else {
                    explicit.push(v.name.clone());
                    self.scene.views.push(v);
                }
            }
        }
        self.default_views();
        for (i, m) in self.scene.meshes.iter().enumerate() {
            if let Err(e) = m.validate() {
                return Err(SceneError::Invalid {
                    at: Location::file(&self.sources[top].path),
                    message: format!("mesh {i} ({}): {e}", m.name),
                    suggestion: None,
                });
            }
        }
        Ok(())
    }

    /// Id of the material called `name` (a [[material]] definition or a preset), adding it on
    /// first use.
    fn material(&mut self, src: usize, name: &Spanned<String>, key: &str) -> R<MaterialId> {
        let n = name.get_ref();
        if let Some(&id) = self.material_ids.get(n) {
            return Ok(id);
        }
        let m = if let Some(&(si, mi)) = self.material_defs.get(n) {
            let def = self.sources[si].file.materials[mi].clone();
            self.material_from_def(si, &def)?
        } else if let Some(p) = presets::by_name(n) {
            p
        } else {
            let candidates: Vec<&str> = self
                .material_defs
                .keys()
                .map(String::as_str)
                .chain(presets::NAMES.iter().copied())
                .collect();
            return Err(SceneError::Invalid {
                at: self.loc(src, name.span().start, key),
                message: format!("unknown material `{n}`"),
                suggestion: suggest(n, candidates),
            });
        };
        Ok(self.push_material(m))
    }

    fn material_or(
        &mut self,
        src: usize,
        name: Option<&Spanned<String>>,
        default: &str,
    ) -> R<MaterialId> {
        match name {
            Some(n) => self.material(src, n, "material"),
            None => self.preset(default),
        }
    }

    fn preset(&mut self, name: &str) -> R<MaterialId> {
        if let Some(&id) = self.material_ids.get(name) {
            return Ok(id);
        }
        // A [[material]] of the same name overrides the preset.
        if self.material_defs.contains_key(name) {
            return self.material(0, &Spanned::new(0..0, name.to_string()), "material");
        }
        let m = presets::by_name(name).unwrap_or_else(|| Material::diffuse(name, 0.5));
        Ok(self.push_material(m))
    }

    fn push_material(&mut self, m: Material) -> MaterialId {
        let id = self.scene.materials.len();
        self.material_ids.insert(m.name.clone(), id);
        self.scene.materials.push(m);
        id
    }

    fn material_from_def(&mut self, si: usize, d: &MaterialDef) -> R<Material> {
        let base_name = d
            .base
            .as_ref()
            .map(|b| b.get_ref().as_str())
            .unwrap_or("diffuse");
        let Some(mut m) = presets::by_name(base_name) else {
            let b = d.base.as_ref().map_or(0, |b| b.span().start);
            return Err(SceneError::Invalid {
                at: self.loc(si, b, "material.base"),
                message: format!("unknown preset `{base_name}`"),
                suggestion: suggest(base_name, presets::NAMES.iter().copied()),
            });
        };
        m.name = d.name.get_ref().clone();
        let set = |f: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *f = v;
            }
        };
        set(&mut m.diffuse_reflectance, d.reflectance);
        set(&mut m.gloss_f0, d.gloss_f0);
        set(&mut m.gloss_roughness, d.gloss_roughness);
        set(&mut m.retro_rl_cd_m2_lx, d.rl_mcd_m2_lx.map(|v| v / 1000.0));
        set(&mut m.retro_ra_cd_lx_m2, d.ra_cd_lx_m2);
        set(
            &mut m.retro_observation_ref_rad,
            d.observation_ref_deg.map(f64::to_radians),
        );
        set(
            &mut m.retro_observation_width_rad,
            d.observation_width_deg.map(f64::to_radians),
        );
        set(
            &mut m.retro_entrance_ref_rad,
            d.entrance_ref_deg.map(f64::to_radians),
        );
        set(&mut m.retro_entrance_exponent, d.entrance_exponent);
        set(&mut m.emitted_luminance_cd_m2, d.luminance_cd_m2);
        if d.rl_mcd_m2_lx.is_some() && d.base.is_none() {
            m.kind = MaterialKind::Marking;
        }
        if d.ra_cd_lx_m2.is_some() && d.base.is_none() {
            m.kind = MaterialKind::Sheeting;
        }
        if d.luminance_cd_m2.is_some_and(|v| v > 0.0) && d.base.is_none() {
            m.kind = MaterialKind::Emissive;
        }
        for (target, value, key) in [
            (&mut m.tint_rgb, d.tint_rgb, "tint_rgb"),
            (&mut m.emission_rgb, d.emission_rgb, "emission_rgb"),
        ] {
            if let Some(rgb) = value {
                let y = 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
                if !(y > 0.0) || rgb.iter().any(|v| *v < 0.0 || !v.is_finite()) {
                    return self.invalid(
                        si,
                        d.name.span().start,
                        key,
                        "colour components must be ≥ 0 with a positive luminance",
                    );
                }
                *target = rgb.map(|v| v / y);
            }
        }
        if let Err(e) = m.validate() {
            return self.invalid(
                si,
                d.name.span().start,
                &format!("material `{}`", m.name),
                e.to_string(),
            );
        }
        Ok(m)
    }

    /// A Lambertian material of reflectance `rho` (shared between objects with the same value).
    fn reflectance_material(&mut self, si: usize, rho: f64, offset: usize) -> R<MaterialId> {
        if !(0.0..=1.0).contains(&rho) {
            return self.invalid(
                si,
                offset,
                "reflectance",
                format!("reflectance must be within 0…1, got {rho}"),
            );
        }
        let name = format!("diffuse-{rho}");
        if let Some(&id) = self.material_ids.get(&name) {
            return Ok(id);
        }
        Ok(self.push_material(Material::diffuse(&name, rho)))
    }

    fn push_mesh(&mut self, m: Mesh) -> Option<usize> {
        if m.indices.is_empty() {
            return None;
        }
        self.triangles += m.indices.len() as u64;
        self.scene.meshes.push(m);
        Some(self.scene.meshes.len() - 1)
    }

    /// The triangle budget, checked after each part of the scene is built.
    fn check_triangles(&self, si: usize, key: &str) -> R<()> {
        if self.triangles > self.limits.max_triangles {
            let message = over_budget(
                "triangles",
                self.triangles as f64,
                "max_triangles",
                self.limits.max_triangles,
            );
            return self.invalid(si, 0, key, message);
        }
        Ok(())
    }

    /// `count` pieces of one procedural item, refused above the budget before they are made.
    fn check_pieces(&self, si: usize, key: &str, what: &str, count: f64) -> R<()> {
        if !(count <= self.limits.max_pieces as f64) {
            let message = over_budget(what, count, "max_pieces", self.limits.max_pieces);
            return self.invalid(si, 0, key, message);
        }
        Ok(())
    }
}

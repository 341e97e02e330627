//! Camera rendering of a [`scene::Scene`]: per pixel one primary ray through the pixel centre →
//! closest hit → per lamp E⊥ = I/r² with a shadow ray → luminance toward the eye through the
//! scene's one material model ([`scene::Material::luminance_cd_m2`]), plus emission and ambient.
//!
//! - Illuminance image: E = Σ_k E⊥,k · cos_i,k (lx, from the lamps) on the visible surface; 0
//!   where a pixel sees the sky. The environment's ambient illuminance only enters luminance.
//! - Luminance image: L = Σ_k L_k + L_emitted + ρ_d · E_ambient / π (cd/m²); the sky luminance where
//!   nothing is hit. Colour: rgb = Σ_k lamp.rgb ⊙ tint · L_k + emission_rgb · L_e + (tint·ρ_d E_a/π),
//!   luminance-normalised working-space RGB (so its Rec. 709 luminance equals L).
//! - Normal: the interpolated vertex normal (smooth meshes), turned to the side the eye is on
//!   (surfaces are two-sided); the geometric normal where a mesh has none. The observation angle of
//!   retroreflectors is the angle between the lamp and the eye at the hit point.
//! - A driver's-eye or lamp view riding on a vehicle does not see that vehicle's own meshes (the
//!   eye sits inside the cabin box; the body is a coarse stand-in that is not modelled from
//!   inside). A lamp's own vehicle never shadows that lamp (see [`PreparedScene`]).
//! - Rows are rendered in parallel (rayon); each pixel depends only on its own rays, so the output
//!   is bit-for-bit deterministic whatever the thread count.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use glam::{DAffine3, DMat3, DVec3};
use rayon::prelude::*;
use scene::{Material, Scene, ShadingGeometry, View};

use crate::geometry::{Geometry, Triangle};
use crate::light::PointLamp;

/// Which photometric quantity an image holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// cd/m² toward the eye.
    Luminance,
    /// lx on the visible surface.
    Illuminance,
}

impl Quantity {
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Luminance => "luminance",
            Quantity::Illuminance => "illuminance",
        }
    }

    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Luminance => "cd/m^2",
            Quantity::Illuminance => "lx",
        }
    }
}

/// What to render.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    pub width: u32,
    pub height: u32,
    /// Shadow rays on (true) or every lamp unoccluded (false).
    pub shadows: bool,
    /// Also return one image per lamp (the chosen quantity from that lamp alone).
    pub per_lamp: bool,
}

/// A rendered frame; images are row-major from the top-left pixel.
#[derive(Clone, Debug)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// Luminance toward the eye, cd/m².
    pub luminance_cd_m2: Vec<f32>,
    /// Illuminance on the visible surface, lx.
    pub illuminance_lx: Vec<f32>,
    /// Linear working-space RGB of the luminance (same scale as `luminance_cd_m2`).
    pub rgb: Vec<[f32; 3]>,
    /// Per lamp (name, luminance cd/m², illuminance lx), when asked for.
    pub per_lamp: Vec<LampImages>,
    pub stats: RenderStats,
}

impl Frame {
    /// The image of one quantity.
    pub fn quantity(&self, q: Quantity) -> &[f32] {
        match q {
            Quantity::Luminance => &self.luminance_cd_m2,
            Quantity::Illuminance => &self.illuminance_lx,
        }
    }
}

/// One lamp's contribution.
#[derive(Clone, Debug)]
pub struct LampImages {
    pub name: String,
    pub luminance_cd_m2: Vec<f32>,
    pub illuminance_lx: Vec<f32>,
}

/// Work counters of one render.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderStats {
    pub primary_rays: u64,
    pub shadow_rays: u64,
    pub seconds: f64,
}

impl RenderStats {
    /// All rays (primary + shadow) per second.
    pub fn rays_per_second(&self) -> f64 {
        (self.primary_rays + self.shadow_rays) as f64 / self.seconds.max(1e-12)
    }
}

/// What one ray sees.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// The surface hit (None: sky).
    pub hit: Option<crate::geometry::Hit>,
    pub luminance_cd_m2: f64,
    pub illuminance_lx: f64,
    pub rgb: [f64; 3],
    pub shadow_rays: u32,
}

/// Where [`PreparedScene::shade`] writes per-lamp values: lamp k at `k * stride + index`.
pub struct LampSlots<'a> {
    pub stride: usize,
    pub index: usize,
    pub luminance: &'a mut [f32],
    pub illuminance: &'a mut [f32],
}

const NO_VEHICLE: u32 = u32::MAX;

/// A scene prepared for ray casting: one BVH over every mesh's triangles.
///
/// Shadow rule: a lamp's own vehicle never shadows that lamp. The photometric centre sits inside
/// the body and behind the lens (the measured distribution already includes the lens and
/// housing), so every shadow ray toward it would otherwise end on the car's own front.
pub struct PreparedScene {
    pub geometry: Geometry,
    /// Per triangle: material id, mesh index and the triangle's vertex indices.
    tri_material: Vec<u32>,
    tri_normals: Vec<[DVec3; 3]>,
    /// Per triangle: the vehicle its mesh moves with (`NO_VEHICLE` for the world).
    tri_vehicle: Vec<u32>,
    /// Per lamp: the vehicle carrying it (`NO_VEHICLE` for a fixed luminaire).
    lamp_vehicle: Vec<u32>,
    pub materials: Vec<Material>,
    pub lamps: Vec<PointLamp>,
    /// Luminance-normalised RGB of each lamp.
    pub lamp_rgb: Vec<[f64; 3]>,
    pub sky_luminance_cd_m2: f64,
    pub ambient_illuminance_lx: f64,
}

/// Where the eye is, for the luminance of lamp lenses (`scene::LampLens`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Eye {
    /// A perspective camera's eye (world, m).
    Point(DVec3),
    /// Orthographic: the unit direction toward the eye (world).
    Direction(DVec3),
}

/// `PointLamp` of a scene lamp: position from `world_from_lamp`, directions through
/// `photometric_from_world` (includes the file's photometric-frame mapping), scale =
/// `intensity_scale()` (dim · tilt factor when on, 0 when off); an adaptive lamp keeps its model
/// and its current state.
pub fn point_lamp(l: &scene::LampInstance) -> PointLamp {
    let position = l.world_from_lamp().w_axis.truncate();
    let photometric_from_world = DMat3::from_mat4(l.photometric_from_world());
    let world_from_photometric = photometric_from_world.inverse();
    let mut p = PointLamp::new(
        l.name.clone(),
        DAffine3::from_mat3_translation(world_from_photometric, position),
        l.distribution.clone(),
        l.intensity_scale(),
    );
    p.lamp_from_world = photometric_from_world;
    p.adaptive = l.adaptive().cloned();
    p
}

impl PreparedScene {
    /// Builds the BVH (all meshes) and the lamp list (all lamps; off lamps have scale 0).
    pub fn new(scene: &Scene) -> Self {
        let n: usize = scene.triangle_count();
        let mut tris = Vec::with_capacity(n);
        let mut tri_material = Vec::with_capacity(n);
        let mut tri_normals = Vec::with_capacity(n);
        let mut tri_vehicle = Vec::with_capacity(n);
        for mesh in &scene.meshes {
            for idx in &mesh.indices {
                let p = idx.map(|i| mesh.positions_m[i as usize]);
                tris.push(Triangle::new(p[0], p[1], p[2]));
                tri_material.push(mesh.material as u32);
                tri_vehicle.push(mesh.vehicle.map_or(NO_VEHICLE, |v| v as u32));
                let nn = if mesh.normals.len() == mesh.positions_m.len() {
                    idx.map(|i| mesh.normals[i as usize])
                } else {
                    [DVec3::ZERO; 3]
                };
                tri_normals.push(nn);
            }
        }
        // A mesh naming a material the scene does not have (the loader prevents this; programmatic
        // scenes may not) renders black instead of panicking.
        let mut materials = scene.materials.clone();
        if tri_material.iter().any(|&m| m as usize >= materials.len()) {
            let black = materials.len() as u32;
            materials.push(Material::diffuse("missing-material", 0.0));
            tri_material
                .iter_mut()
                .filter(|m| **m >= black)
                .for_each(|m| *m = black);
        }
        Self {
            geometry: Geometry::new(tris),
            tri_material,
            tri_normals,
            tri_vehicle,
            lamp_vehicle: scene
                .lamps
                .iter()
                .map(|l| l.vehicle.map_or(NO_VEHICLE, |v| v as u32))
                .collect(),
            materials,
            lamps: scene.lamps.iter().map(point_lamp).collect(),
            lamp_rgb: scene.lamps.iter().map(|l| l.rgb()).collect(),
            sky_luminance_cd_m2: scene.environment.sky_luminance_cd_m2,
            ambient_illuminance_lx: scene.environment.ambient_illuminance_lx,
        }
    }

    /// Shading normal at a hit: interpolated vertex normal, else geometric; both turned to the
    /// side of the face the eye is on.
    fn shading_normal(&self, tri: u32, b1: f64, b2: f64, geometric: DVec3, to_eye: DVec3) -> DVec3 {
        let g = if geometric.dot(to_eye) < 0.0 {
            -geometric
        } else {
            geometric
        };
        let [n0, n1, n2] = self.tri_normals[tri as usize];
        let n = (n0 * (1.0 - b1 - b2) + n1 * b1 + n2 * b2).normalize_or_zero();
        if n == DVec3::ZERO {
            g
        } else if n.dot(g) < 0.0 {
            -n
        } else {
            n
        }
    }

    /// Whether the segment from `p` to lamp `k` is blocked (ignoring `skip` and the lamp's own
    /// vehicle).
    pub fn occluded(&self, k: usize, p: DVec3, skip: Option<u32>) -> bool {
        let own = self.lamp_vehicle[k];
        self.geometry
            .occluded_except(p, self.lamps[k].position_m, |t| {
                Some(t) == skip || (own != NO_VEHICLE && self.tri_vehicle[t as usize] == own)
            })
    }

    /// Shades one ray: what a pixel looking along `dir` from `origin` (unit direction) shows.
    pub fn shade(
        &self,
        origin: DVec3,
        dir: DVec3,
        shadows: bool,
        per_lamp: Option<&mut LampSlots<'_>>,
    ) -> Sample {
        let lens_cd = self.lens_intensities_cd(Eye::Point(origin));
        self.shade_from(origin, dir, shadows, None, &lens_cd, per_lamp)
    }

    /// Per material: the intensity (cd, scale included) its lens's lamp sends toward `eye`, 0 for
    /// materials that are not lamp lenses. Once per frame, as `scene::LampLens` defines `d`.
    pub fn lens_intensities_cd(&self, eye: Eye) -> Vec<f64> {
        self.materials
            .iter()
            .map(|m| match m.lens {
                Some(lens) if lens.lamp < self.lamps.len() => {
                    let lamp = &self.lamps[lens.lamp];
                    lamp.intensity_toward_cd(match eye {
                        Eye::Point(e) => e - lamp.position_m,
                        Eye::Direction(d) => d,
                    })
                }
                _ => 0.0,
            })
            .collect()
    }

    /// [`Self::shade`] for a camera riding inside `hidden_vehicle`: that vehicle's triangles are
    /// invisible to the primary ray (they still cast shadows of other lamps).
    /// `lens_cd` is [`Self::lens_intensities_cd`] for the frame's eye.
    pub fn shade_from(
        &self,
        origin: DVec3,
        dir: DVec3,
        shadows: bool,
        hidden_vehicle: Option<u32>,
        lens_cd: &[f64],
        mut per_lamp: Option<&mut LampSlots<'_>>,
    ) -> Sample {
        let mut out = Sample::default();
        let hidden = hidden_vehicle.unwrap_or(NO_VEHICLE);
        let hit = if hidden == NO_VEHICLE {
            self.geometry.closest_hit(origin, dir, 0.0, f64::INFINITY)
        } else {
            self.geometry
                .closest_hit_except(origin, dir, 0.0, f64::INFINITY, |t| {
                    self.tri_vehicle[t as usize] == hidden
                })
        };
        let Some(hit) = hit else {
            let s = self.sky_luminance_cd_m2;
            out.luminance_cd_m2 = s;
            out.rgb = [s; 3];
            return out;
        };
        out.hit = Some(hit);
        let to_eye = -dir;
        let n = self.shading_normal(hit.triangle, hit.b1, hit.b2, hit.normal, to_eye);
        let mat_id = self.tri_material[hit.triangle as usize] as usize;
        let mat = &self.materials[mat_id];
        let p = hit.point;
        let ambient_l =
            mat.diffuse_reflectance * self.ambient_illuminance_lx / std::f64::consts::PI;
        let emitted = mat.emitted_luminance_cd_m2(&ShadingGeometry {
            normal: n,
            to_light: n,
            to_eye,
        });
        // A lamp lens shows its lamp's luminance toward the eye (`LampLens`), in the lamp's colour.
        let (lens_l, lens_rgb) = match mat.lens {
            Some(lens) if lens.lamp < self.lamps.len() => (
                lens.luminance_cd_m2(lens_cd[mat_id], n.dot(to_eye)),
                self.lamp_rgb[lens.lamp],
            ),
            _ => (0.0, [0.0; 3]),
        };
        let mut l_sum = emitted + lens_l + ambient_l;
        let mut e_sum = 0.0;
        let mut c = [0.0f64; 3];
        for i in 0..3 {
            c[i] =
                mat.emission_rgb[i] * emitted + lens_rgb[i] * lens_l + mat.tint_rgb[i] * ambient_l;
        }
        for (k, lamp) in self.lamps.iter().enumerate() {
            if lamp.scale == 0.0 {
                continue;
            }
            let to_lamp = lamp.position_m - p;
            let r2 = to_lamp.length_squared();
            if !(r2 > 0.0) {
                continue;
            }
            let l_dir = to_lamp / r2.sqrt();
            let cos_i = n.dot(l_dir);
            // Light from behind the shading normal, or from behind the geometric face the eye
            // sees, cannot reach the visible side.
            if cos_i <= 0.0 || hit.normal.dot(l_dir) * hit.normal.dot(to_eye) <= 0.0 {
                continue;
            }
            let i_cd = lamp.intensity_toward_cd(-to_lamp);
            if i_cd <= 0.0 {
                continue;
            }
            if shadows {
                out.shadow_rays += 1;
                if self.occluded(k, p, Some(hit.triangle)) {
                    continue;
                }
            }
            let e_perp = i_cd / r2;
            let g = ShadingGeometry {
                normal: n,
                to_light: l_dir,
                to_eye,
            };
            let l_k = mat.luminance_cd_m2(e_perp, &g);
            let e_k = e_perp * cos_i;
            e_sum += e_k;
            l_sum += l_k;
            let lc = self.lamp_rgb[k];
            for i in 0..3 {
                c[i] += lc[i] * mat.tint_rgb[i] * l_k;
            }
            if let Some(slots) = per_lamp.as_deref_mut() {
                let at = k * slots.stride + slots.index;
                slots.luminance[at] = l_k as f32;
                slots.illuminance[at] = e_k as f32;
            }
        }
        out.luminance_cd_m2 = l_sum;
        out.illuminance_lx = e_sum;
        out.rgb = c;
        out
    }

    /// Renders `view` (its pose and projection; `opts` sets the image size). `progress` is called
    /// with the number of finished rows after each row (from worker threads).
    pub fn render(
        &self,
        view: &View,
        opts: &RenderOptions,
        progress: Option<&(dyn Fn(usize) + Sync)>,
    ) -> Frame {
        let start = Instant::now();
        let (w, h) = (opts.width.max(1) as usize, opts.height.max(1) as usize);
        let mut view = view.clone();
        view.image_size = [w as u32, h as u32];
        let nl = self.lamps.len();
        let per_lamp = opts.per_lamp;
        // A camera inside its vehicle (driver's eye, lamp view) looks through that vehicle's body.
        let hidden_vehicle = match view.kind {
            scene::ViewKind::Driver | scene::ViewKind::Lamp => view.vehicle.map(|v| v as u32),
            _ => None,
        };
        // Lamp lenses are evaluated toward the camera's eye, once per frame (`LampLens`).
        let lens_cd = self.lens_intensities_cd(match view.projection {
            scene::Projection::Perspective { .. } => Eye::Point(view.eye_m()),
            scene::Projection::Orthographic { .. } => {
                Eye::Direction(-view.ray(w as f64 / 2.0, h as f64 / 2.0).1)
            }
        });
        let rows_done = AtomicUsize::new(0);
        let shadow_rays = AtomicUsize::new(0);
        // Per row: (L, E, rgb, per-lamp L, per-lamp E).
        type Row = (Vec<f32>, Vec<f32>, Vec<[f32; 3]>, Vec<f32>, Vec<f32>);
        let rows: Vec<Row> = (0..h)
            .into_par_iter()
            .map(|y| {
                let mut lum = vec![0f32; w];
                let mut ill = vec![0f32; w];
                let mut rgb = vec![[0f32; 3]; w];
                let (mut pl, mut pe) = if per_lamp {
                    (vec![0f32; w * nl], vec![0f32; w * nl])
                } else {
                    (Vec::new(), Vec::new())
                };
                let mut shadows = 0usize;
                for x in 0..w {
                    let (origin, dir) = view.ray(x as f64 + 0.5, y as f64 + 0.5);
                    let mut lamp_out = per_lamp.then_some(LampSlots {
                        stride: w,
                        index: x,
                        luminance: &mut pl,
                        illuminance: &mut pe,
                    });
                    let s = self.shade_from(
                        origin,
                        dir,
                        opts.shadows,
                        hidden_vehicle,
                        &lens_cd,
                        lamp_out.as_mut(),
                    );
                    shadows += s.shadow_rays as usize;
                    lum[x] = s.luminance_cd_m2 as f32;
                    ill[x] = s.illuminance_lx as f32;
                    rgb[x] = s.rgb.map(|v| v as f32);
                }
                shadow_rays.fetch_add(shadows, Ordering::Relaxed);
                let done = rows_done.fetch_add(1, Ordering::Relaxed) + 1;
                if let Some(cb) = progress {
                    cb(done);
                }
                (lum, ill, rgb, pl, pe)
            })
            .collect();
        let mut frame = Frame {
            width: w as u32,
            height: h as u32,
            luminance_cd_m2: Vec::with_capacity(w * h),
            illuminance_lx: Vec::with_capacity(w * h),
            rgb: Vec::with_capacity(w * h),
            per_lamp: Vec::new(),
            stats: RenderStats::default(),
        };
        if per_lamp {
            frame.per_lamp = self
                .lamps
                .iter()
                .map(|l| LampImages {
                    name: l.name.clone(),
                    luminance_cd_m2: Vec::with_capacity(w * h),
                    illuminance_lx: Vec::with_capacity(w * h),
                })
                .collect();
        }
        for (lum, ill, rgb, pl, pe) in rows {
            frame.luminance_cd_m2.extend_from_slice(&lum);
            frame.illuminance_lx.extend_from_slice(&ill);
            frame.rgb.extend_from_slice(&rgb);
            if per_lamp {
                for (k, img) in frame.per_lamp.iter_mut().enumerate() {
                    img.luminance_cd_m2
                        .extend_from_slice(&pl[k * w..(k + 1) * w]);
                    img.illuminance_lx
                        .extend_from_slice(&pe[k * w..(k + 1) * w]);
                }
            }
        }
        frame.stats = RenderStats {
            primary_rays: (w * h) as u64,
            shadow_rays: shadow_rays.into_inner() as u64,
            seconds: start.elapsed().as_secs_f64(),
        };
        frame
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::DMat4;
    use photometry::{IntensityDistribution, PhotometricType, Symmetry};
    use scene::{Euler, LampInstance, Mesh, PhotometricFrame, Projection, View, ViewKind};

    use super::*;
    use crate::grid::GridPlane;

    fn isotropic(i_cd: f64) -> Arc<IntensityDistribution> {
        Arc::new(
            IntensityDistribution::new(
                PhotometricType::C,
                vec![0.0],
                vec![0.0, 180.0],
                vec![i_cd; 2],
                Symmetry::Rotational,
            )
            .unwrap(),
        )
    }

    fn lamp(name: &str, i_cd: f64, pos: DVec3, vehicle: Option<usize>) -> LampInstance {
        LampInstance::new(
            name,
            isotropic(i_cd),
            pos,
            Euler::default(),
            PhotometricFrame::default(),
            vehicle,
            &DMat4::IDENTITY,
        )
    }

    /// Ground 100 m square (ρ = 0.5) and two isotropic lamps; an orthographic view straight down.
    fn plane_scene() -> (Scene, View) {
        let mut ground = Mesh::new("ground", 0);
        let h = 50.0;
        ground.push_quad(
            DVec3::new(-h, -h, 0.0),
            DVec3::new(h, -h, 0.0),
            DVec3::new(h, h, 0.0),
            DVec3::new(-h, h, 0.0),
        );
        let sc = Scene {
            meshes: vec![ground],
            materials: vec![Material::diffuse("grey", 0.5)],
            lamps: vec![
                lamp("a", 1000.0, DVec3::new(0.0, 0.0, 5.0), None),
                lamp("b", 300.0, DVec3::new(4.0, -2.0, 2.0), None),
            ],
            ..Default::default()
        };
        let world_from_camera =
            scene::view::look_at(DVec3::new(0.0, 0.0, 10.0), DVec3::ZERO, DVec3::Y);
        let view = View {
            name: "top".into(),
            kind: ViewKind::Free,
            projection: Projection::Orthographic { height_m: 20.0 },
            image_size: [160, 90],
            vehicle: None,
            parent_from_camera: world_from_camera,
            world_from_camera,
        };
        (sc, view)
    }

    fn opts(per_lamp: bool) -> RenderOptions {
        RenderOptions {
            width: 160,
            height: 90,
            shadows: true,
            per_lamp,
        }
    }

    /// Worst relative error of E and L = ρE/π (ρ = 0.5) over the top view of `plane_scene`
    /// against the sum of `I · cos α / r²` over `lamps` (isotropic intensity cd, position m).
    fn worst_against_closed_form(sc: &Scene, view: &View, lamps: &[(f64, DVec3)]) -> f64 {
        let f = PreparedScene::new(sc).render(view, &opts(false), None);
        let mut worst = 0.0f64;
        for y in 0..90 {
            for x in 0..160 {
                let (o, d) = view.ray(x as f64 + 0.5, y as f64 + 0.5);
                let p = o + d * (-o.z / d.z);
                let e: f64 = lamps
                    .iter()
                    .map(|&(i, l)| {
                        let r = (p - l).length();
                        i * l.z / (r * r * r)
                    })
                    .sum();
                let k = y * 160 + x;
                worst = worst.max((f.illuminance_lx[k] as f64 - e).abs() / e);
                worst = worst.max(
                    (f.luminance_cd_m2[k] as f64 - 0.5 * e / std::f64::consts::PI).abs()
                        / (0.5 * e / std::f64::consts::PI),
                );
            }
        }
        worst
    }

    #[test]
    fn every_pixel_matches_the_closed_form() {
        let (sc, view) = plane_scene();
        let lamps = [
            (1000.0, DVec3::new(0.0, 0.0, 5.0)),
            (300.0, DVec3::new(4.0, -2.0, 2.0)),
        ];
        // f32 storage of the images: ≈ 6e-8 relative.
        let worst = worst_against_closed_form(&sc, &view, &lamps);
        assert!(worst < 1e-6, "worst relative error {worst}");
    }

    #[test]
    fn a_tilted_luminaire_is_scaled_by_its_tilt_factor() {
        // Lamp a pitched 30° with factors 1 at 0°, 0.5 at 90°: f = 1 − 0.5 · 30/90. The
        // isotropic distribution is the same in every direction, so only f changes E.
        let (mut sc, view) = plane_scene();
        sc.lamps[0].tilt = Some(Arc::new(
            photometry::TiltTable::new(
                photometry::LampToLuminaire::Vertical,
                vec![0.0, 90.0],
                vec![1.0, 0.5],
            )
            .unwrap(),
        ));
        sc.set_lamp_aim(0, Euler::new(0.0, 30f64.to_radians(), 0.0));
        let f = 1.0 - 0.5 * 30.0 / 90.0;
        let lamps = [
            (1000.0 * f, DVec3::new(0.0, 0.0, 5.0)),
            (300.0, DVec3::new(4.0, -2.0, 2.0)),
        ];
        let worst = worst_against_closed_form(&sc, &view, &lamps);
        assert!(worst < 1e-6, "worst relative error {worst}");
    }

    #[test]
    fn output_is_identical_whatever_the_thread_count() {
        let (sc, view) = plane_scene();
        let ps = PreparedScene::new(&sc);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let three = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        let a = one.install(|| ps.render(&view, &opts(false), None));
        let b = three.install(|| ps.render(&view, &opts(false), None));
        assert_eq!(a.luminance_cd_m2, b.luminance_cd_m2);
        assert_eq!(a.illuminance_lx, b.illuminance_lx);
        assert_eq!(a.rgb, b.rgb);
    }

    #[test]
    fn per_lamp_images_add_up_to_the_total() {
        let (sc, view) = plane_scene();
        let f = PreparedScene::new(&sc).render(&view, &opts(true), None);
        assert_eq!(f.per_lamp.len(), 2);
        for k in 0..f.illuminance_lx.len() {
            let sum: f32 = f.per_lamp.iter().map(|l| l.illuminance_lx[k]).sum();
            assert!(
                (sum - f.illuminance_lx[k]).abs() <= 1e-6 * f.illuminance_lx[k],
                "pixel {k}"
            );
            assert!(f.per_lamp.iter().all(|l| l.illuminance_lx[k] > 0.0));
        }
    }

    #[test]
    fn an_off_lamp_and_dimming_scale_the_light() {
        let (mut sc, view) = plane_scene();
        sc.lamps[1].on = false;
        sc.lamps[0].dim = 0.5;
        let f = PreparedScene::new(&sc).render(&view, &opts(false), None);
        let (o, d) = view.ray(80.5, 45.5);
        let p = o + d * (-o.z / d.z);
        let r = (p - DVec3::new(0.0, 0.0, 5.0)).length();
        let e = 0.5 * 1000.0 * 5.0 / (r * r * r);
        assert!((f.illuminance_lx[45 * 160 + 80] as f64 - e).abs() < 1e-6 * e);
    }

    /// A box around the lamp blocks it unless the box belongs to the lamp's own vehicle.
    #[test]
    fn own_vehicle_body_does_not_shadow_its_lamps() {
        let (mut sc, view) = plane_scene();
        sc.lamps.truncate(1);
        let mut body = Mesh::new("body", 0);
        body.push_box(
            &DMat4::from_translation(DVec3::new(0.0, 0.0, 5.0)),
            DVec3::splat(0.5),
            false,
        );
        sc.meshes.push(body);
        // The camera looks down from z = 10, the box hides the middle; look at a corner pixel.
        let k = 5 * 160 + 5;
        let dark = PreparedScene::new(&sc).render(&view, &opts(false), None);
        assert_eq!(dark.illuminance_lx[k], 0.0, "a world box shadows");
        sc.meshes[1].vehicle = Some(0);
        sc.lamps[0].vehicle = Some(0);
        let lit = PreparedScene::new(&sc).render(&view, &opts(false), None);
        assert!(lit.illuminance_lx[k] > 0.0, "the lamp's own body does not");
        // Another vehicle's body still does.
        sc.lamps[0].vehicle = Some(1);
        let other = PreparedScene::new(&sc).render(&view, &opts(false), None);
        assert_eq!(other.illuminance_lx[k], 0.0);
    }

    /// A driver's-eye view inside its own vehicle's body box sees out through it; a free camera
    /// at the same place sees the inside of the box.
    #[test]
    fn driver_view_looks_through_its_own_vehicle() {
        let (mut sc, mut view) = plane_scene();
        let mut body = Mesh::new("body", 0);
        body.push_box(
            &DMat4::from_translation(DVec3::new(0.0, 0.0, 10.0)),
            DVec3::new(30.0, 30.0, 1.0),
            false,
        );
        body.vehicle = Some(0);
        sc.meshes.push(body);
        let ps = PreparedScene::new(&sc);
        let free = ps.render(&view, &opts(false), None);
        assert!(
            free.illuminance_lx.iter().all(|&e| e == 0.0),
            "free camera sees the box's inside"
        );
        view.kind = ViewKind::Driver;
        view.vehicle = Some(0);
        let driver = ps.render(&view, &opts(false), None);
        assert!(
            driver.illuminance_lx.iter().all(|&e| e > 0.0),
            "driver sees the lit ground"
        );
    }

    #[test]
    fn grid_nodes_match_the_closed_form() {
        let (sc, _) = plane_scene();
        let ps = PreparedScene::new(&sc);
        let (o, u, v) = (
            DVec3::new(-10.0, -5.0, 0.0),
            DVec3::new(20.0, 0.0, 0.0),
            DVec3::new(0.0, 10.0, 0.0),
        );
        let plane = |origin_m, u_m, v_m, nu, nv| GridPlane {
            origin_m,
            u_m,
            v_m,
            nu,
            nv,
        };
        let g = ps.grid_illuminance_lx(&plane(o, u, v, 21, 11));
        assert_eq!(g.len(), 231);
        for j in 0..11 {
            for i in 0..21 {
                let p = o + u * (i as f64 / 20.0) + v * (j as f64 / 10.0);
                let e: f64 = [
                    (1000.0, DVec3::new(0.0, 0.0, 5.0)),
                    (300.0, DVec3::new(4.0, -2.0, 2.0)),
                ]
                .iter()
                .map(|&(i_cd, l): &(f64, DVec3)| {
                    let r = (p - l).length();
                    i_cd * l.z / (r * r * r)
                })
                .sum();
                assert!((g[j * 21 + i] - e).abs() < 1e-12 * e, "node {i},{j}");
            }
        }
        // The plane seen from below (V × U) receives nothing from lamps above it.
        assert!(
            ps.grid_illuminance_lx(&plane(o, v, u, 3, 3))
                .iter()
                .all(|&e| e == 0.0)
        );
    }
}

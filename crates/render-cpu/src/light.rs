//! Point-source illuminance (thesis eq. 9, 15–17): E = Σ_lamps s · I(M⁻¹ v) · cos α / r², with v
//! from the lamp's photometric centre to the surface point, r = |v|, cos α = n·(−v)/r, M the
//! lamp's `world_from_lamp`, s its dimming factor; a shadow ray per lamp. An adaptive (matrix or
//! pixel) lamp's I is its model under its current state (`photometry::adaptive`).

use std::sync::Arc;

use glam::{DAffine3, DMat3, DVec3};
use photometry::IntensityDistribution;
use photometry::sample::Sampler;

use crate::geometry::Geometry;

/// One lamp as the renderer sees it: a point source at its photometric centre.
#[derive(Clone, Debug)]
pub struct PointLamp {
    /// Name for per-lamp outputs.
    pub name: String,
    /// Photometric centre in world coordinates, m.
    pub position_m: DVec3,
    /// Rotation part of `lamp_from_world` (directions only; orthonormal).
    pub lamp_from_world: DMat3,
    /// Absolute candela in the lamp frame (x forward, y left, z up).
    pub distribution: Arc<IntensityDistribution>,
    /// `photometry`'s prepared bilinear sampler of `distribution` (O(1) lookups).
    pub sampler: Arc<Sampler>,
    /// Photometric scale (dimming, 0 when off); multiplies the candela values.
    pub scale: f64,
    /// A matrix or pixel module and its state: when given, I is the model's, not `sampler`'s
    /// (`distribution` is then the module fully on).
    pub adaptive: Option<scene::Adaptive>,
}

impl PointLamp {
    /// A lamp from its `world_from_lamp` transform (rotation + translation; any scale is ignored
    /// because directions are normalised before sampling).
    pub fn new(
        name: impl Into<String>,
        world_from_lamp: DAffine3,
        distribution: Arc<IntensityDistribution>,
        scale: f64,
    ) -> Self {
        let m = world_from_lamp.matrix3;
        // The inverse of a rotation is its transpose; use the true inverse in case of scale.
        Self {
            name: name.into(),
            position_m: world_from_lamp.translation,
            lamp_from_world: m.inverse(),
            sampler: Arc::new(distribution.sampler()),
            distribution,
            scale,
            adaptive: None,
        }
    }

    /// Intensity in candela toward the world-space direction `dir_world` (need not be unit),
    /// including the lamp's scale.
    #[inline]
    pub fn intensity_toward_cd(&self, dir_world: DVec3) -> f64 {
        let d = (self.lamp_from_world * dir_world).normalize();
        let i_cd = match &self.adaptive {
            Some(a) => a.sampler.intensity_cd(&a.state, d),
            None => self.sampler.intensity_cd(d),
        };
        self.scale * i_cd
    }
}

/// Where and how to evaluate illuminance.
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint {
    /// Point in world coordinates, m.
    pub point_m: DVec3,
    /// Unit normal of the receiving side: light arriving from behind it counts zero.
    pub normal: DVec3,
    /// Triangle the point lies on, ignored by its shadow rays (None for free points).
    pub triangle: Option<u32>,
}

/// Illuminance in lux from one lamp at a surface point; `occluders` = None means no shadows.
#[inline]
pub fn lamp_illuminance_lx(
    lamp: &PointLamp,
    at: &SurfacePoint,
    occluders: Option<&Geometry>,
) -> f64 {
    if lamp.scale == 0.0 {
        return 0.0;
    }
    let v = at.point_m - lamp.position_m; // lamp → point
    let r2 = v.length_squared();
    if !(r2 > 0.0) {
        return 0.0;
    }
    let r = r2.sqrt();
    let cos_alpha = -at.normal.dot(v) / r;
    if cos_alpha <= 0.0 {
        return 0.0;
    }
    let i_cd = lamp.intensity_toward_cd(v);
    if i_cd == 0.0 {
        return 0.0;
    }
    if let Some(g) = occluders
        && g.occluded(at.point_m, lamp.position_m, at.triangle)
    {
        return 0.0;
    }
    i_cd * cos_alpha / r2
}

/// Total illuminance in lux at a surface point from all lamps; when `per_lamp` is given it
/// receives each lamp's share (same order as `lamps`, length must match).
pub fn illuminance_lx(
    lamps: &[PointLamp],
    at: &SurfacePoint,
    occluders: Option<&Geometry>,
    mut per_lamp: Option<&mut [f64]>,
) -> f64 {
    let mut total = 0.0;
    for (k, lamp) in lamps.iter().enumerate() {
        let e = lamp_illuminance_lx(lamp, at, occluders);
        if let Some(out) = per_lamp.as_deref_mut() {
            out[k] = e;
        }
        total += e;
    }
    total
}

//! Shadow-map projections: one perspective depth map per lamp cluster, looking along the x axis
//! of the cluster's first lamp, with an asymmetric frustum fitted to where the members'
//! distributions are non-zero.
//!
//! **Clusters** ([`cluster_lamps`]). Lamps of one housing sit centimetres apart, and the issue
//! allows one shadow map per lamp or per lamp cluster. A lit lamp joins the first cluster of the
//! same vehicle whose first lamp is within the cluster radius (`RenderConfig::shadow_cluster_m`);
//! the cluster's map is rendered from the centroid of its members, and every member's visibility
//! is read from it. For a member at offset `o` from the centroid, a shadow edge cast by an occluder
//! at distance `a` onto a receiver at distance `b` from the lamp moves by at most
//! `|o| · (b − a) / a` (similar triangles); with the 0.25 m default and an occluder 10 m ahead, a
//! shadow edge 5 m behind it moves by ≤ 0.25 · 5 / 10 m ≈ 13 cm. Radius 0 gives one map per lamp
//! position (exact).
//! Away from shadow edges the result is the same as with per-lamp maps.
//!
//! Lamp-frame coordinates (x forward, y left, z up) map to tangent-plane coordinates
//! `u = −y/x` (right) and `w = z/x` (up). The frustum covers `u ∈ [l, r]`, `w ∈ [b, t]`, clamped to
//! ±tan 80°. Depth is reversed and infinite, `depth = near / x` (near = [`NEAR_M`]), so float
//! depth has the same relative precision at any distance:
//!
//! ```text
//! clip = ( (2u − (r + l)) x / (r − l),  (2w − (t + b)) x / (t − b),  near,  x )
//! ```
//!
//! Points outside the frustum (behind the lamp, or beyond 80° off axis where a few files still
//! have light) are treated as unshadowed; the renderer's docs say so.

use glam::{DAffine3, DMat4, DVec3, DVec4};
use photometry::IntensityDistribution;

use crate::LampState;

/// Near plane of the shadow projection, m.
pub const NEAR_M: f64 = 0.05;
/// Largest half-angle covered by a shadow map, degrees.
pub const MAX_HALF_ANGLE_DEG: f64 = 80.0;

/// Tangent-plane extents `[l, r, b, t]` of the non-zero part of a distribution (with one grid
/// cell of margin), clamped to ±tan 80°.
pub fn lit_extent(dist: &IntensityDistribution) -> [f64; 4] {
    let lim = MAX_HALF_ANGLE_DEG.to_radians().tan();
    let min_x = MAX_HALF_ANGLE_DEG.to_radians().cos();
    let (nh, nv) = (dist.horizontal_deg.len(), dist.vertical_deg.len());
    let mut e = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    let mut wide = false;
    for ih in 0..nh {
        for iv in 0..nv {
            // a node counts if it or any neighbour is lit (covers the interpolated cell edges)
            let lit = (ih.saturating_sub(1)..(ih + 2).min(nh)).any(|a| {
                (iv.saturating_sub(1)..(iv + 2).min(nv)).any(|b| dist.at_node(a, b) > 0.0)
            });
            if !lit {
                continue;
            }
            let d = photometry::frame::direction_from_native(
                dist.photometric_type,
                dist.horizontal_deg[ih],
                dist.vertical_deg[iv],
            );
            if d.x <= min_x {
                wide = true;
                continue;
            }
            let (u, w) = (-d.y / d.x, d.z / d.x);
            e = [e[0].min(u), e[1].max(u), e[2].min(w), e[3].max(w)];
        }
    }
    if wide || !e[0].is_finite() {
        // light beyond 80° off axis (or no light at all): take the whole ±80° square
        if !e[0].is_finite() || wide {
            return [-lim, lim, -lim, lim];
        }
    }
    // at least a small frustum, clamped
    let c = |v: f64| v.clamp(-lim, lim);
    let (mut l, mut r, mut b, mut t) = (c(e[0]), c(e[1]), c(e[2]), c(e[3]));
    if r - l < 0.02 {
        l -= 0.01;
        r += 0.01;
    }
    if t - b < 0.02 {
        b -= 0.01;
        t += 0.01;
    }
    [l, r, b, t]
}

/// Distance scale of the parallax margin, m: the extents grow by `|o|max / this` (tangent units),
/// so points in a member's lit cone a few metres or more from the lamps are inside the cluster's
/// frustum; nearer points at the cone's edge may fall outside (then unshadowed, as beyond 80°).
pub const CLUSTER_PARALLAX_NEAR_M: f64 = 2.0;

/// Lamps sharing one shadow map (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowCluster {
    /// Indices into the lamp list; the first is the seed the others were within the radius of.
    pub members: Vec<usize>,
    /// The map's viewpoint: the centroid of the member positions, axes of the seed lamp.
    pub world_from_shadow: DAffine3,
    /// Tangent extents `[l, r, b, t]` in that frame covering every member's lit extent, plus the
    /// parallax margin, clamped to ±tan 80°.
    pub extent: [f64; 4],
}

/// Groups the lit lamps (`scale ≠ 0`) into shadow clusters (module doc); `profile_extents[k]` is
/// [`lit_extent`] of profile k. Lamps that are off are in no cluster (they add no light).
pub fn cluster_lamps(
    lamps: &[LampState],
    profile_extents: &[[f64; 4]],
    radius_m: f64,
) -> Vec<ShadowCluster> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (i, l) in lamps.iter().enumerate() {
        if l.scale == 0.0 {
            continue;
        }
        let p = l.world_from_lamp.translation;
        let joined = groups.iter_mut().find(|g| {
            let seed = &lamps[g[0]];
            seed.vehicle == l.vehicle && seed.world_from_lamp.translation.distance(p) <= radius_m
        });
        match joined {
            Some(g) => g.push(i),
            None => groups.push(vec![i]),
        }
    }
    groups
        .into_iter()
        .map(|members| {
            let seed = &lamps[members[0]];
            let centroid = members
                .iter()
                .map(|&i| lamps[i].world_from_lamp.translation)
                .sum::<DVec3>()
                / members.len() as f64;
            let world_from_shadow =
                DAffine3::from_mat3_translation(seed.world_from_lamp.matrix3, centroid);
            let extent = cluster_extent(lamps, &members, profile_extents, &world_from_shadow);
            ShadowCluster {
                members,
                world_from_shadow,
                extent,
            }
        })
        .collect()
}

/// Largest lamp group of the lighting pass (1, 2, 4 or 8) that divides every cluster's size: the
/// pass reads one shadow lookup per group of that many consecutive lamps (all of one cluster),
/// with the group as a pipeline constant, so its inner loop has a fixed count. (A loop over each
/// cluster's own size did not beat a lookup per lamp on a software rasteriser:
/// docs/performance.md.)
pub fn lamp_group(clusters: &[ShadowCluster]) -> u32 {
    [8u32, 4, 2]
        .into_iter()
        .find(|&g| {
            !clusters.is_empty() && clusters.iter().all(|c| c.members.len() % g as usize == 0)
        })
        .unwrap_or(1)
}

/// The union of the members' lit extents seen in the cluster frame (a tangent-plane rectangle
/// maps to a quadrilateral under a rotation, so its corners bound it), grown by the parallax margin.
fn cluster_extent(
    lamps: &[LampState],
    members: &[usize],
    profile_extents: &[[f64; 4]],
    world_from_shadow: &DAffine3,
) -> [f64; 4] {
    let lim = MAX_HALF_ANGLE_DEG.to_radians().tan();
    let full = [-lim, lim, -lim, lim];
    let min_cos = MAX_HALF_ANGLE_DEG.to_radians().cos();
    let shadow_from_world = world_from_shadow.matrix3.inverse();
    let mut e = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    let mut offset_max: f64 = 0.0;
    for &i in members {
        let l = &lamps[i];
        offset_max = offset_max.max(
            l.world_from_lamp
                .translation
                .distance(world_from_shadow.translation),
        );
        let [el, er, eb, et] = profile_extents[l.profile];
        for (u, w) in [(el, eb), (el, et), (er, eb), (er, et)] {
            let d = shadow_from_world * (l.world_from_lamp.matrix3 * DVec3::new(1.0, -u, w));
            if d.x <= min_cos * d.length() {
                return full;
            }
            let (u2, w2) = (-d.y / d.x, d.z / d.x);
            e = [e[0].min(u2), e[1].max(u2), e[2].min(w2), e[3].max(w2)];
        }
    }
    let m = offset_max / CLUSTER_PARALLAX_NEAR_M;
    let c = |v: f64| v.clamp(-lim, lim);
    [c(e[0] - m), c(e[1] + m), c(e[2] - m), c(e[3] + m)]
}

/// `shadow_clip_from_lamp` for extents `[l, r, b, t]` (module doc).
pub fn clip_from_lamp(ext: [f64; 4]) -> DMat4 {
    let [l, r, b, t] = ext;
    // rows: clip.x = (−2y − (r+l)x)/(r−l), clip.y = (2z − (t+b)x)/(t−b), clip.z = near, clip.w = x
    DMat4::from_cols(
        DVec4::new(-(r + l) / (r - l), -(t + b) / (t - b), 0.0, 1.0),
        DVec4::new(-2.0 / (r - l), 0.0, 0.0, 0.0),
        DVec4::new(0.0, 2.0 / (t - b), 0.0, 0.0),
        DVec4::new(0.0, 0.0, NEAR_M, 0.0),
    )
}

/// Angular size of one shadow texel (tangent units, the larger axis) for extents and resolution.
pub fn texel_tan(ext: [f64; 4], resolution: u32) -> f64 {
    ((ext[1] - ext[0]).max(ext[3] - ext[2])) / resolution as f64
}

/// Normalised device coordinates of a lamp-frame point (for tests).
pub fn ndc(ext: [f64; 4], p_lamp: DVec3) -> DVec3 {
    let c = clip_from_lamp(ext) * p_lamp.extend(1.0);
    c.truncate() / c.w
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DMat3;

    fn lamp_at(y: f64, yaw_deg: f64, profile: usize, vehicle: Option<u32>) -> LampState {
        LampState {
            world_from_lamp: DAffine3::from_mat3_translation(
                DMat3::from_rotation_z(yaw_deg.to_radians()),
                DVec3::new(0.0, y, 0.6),
            ),
            profile,
            rgb: [1.0; 3],
            scale: 1.0,
            vehicle,
            mask: None,
        }
    }

    #[test]
    fn clusters_join_by_radius_and_vehicle_and_skip_lamps_that_are_off() {
        let ext = [[-0.3, 0.4, -0.2, 0.05], [-0.1, 0.1, -0.1, 0.1]];
        let mut lamps = vec![
            lamp_at(0.70, 0.0, 0, Some(0)),
            lamp_at(0.75, 2.0, 1, Some(0)),
            lamp_at(-0.70, 0.0, 0, Some(0)),
            lamp_at(0.72, 0.0, 1, Some(1)), // near lamp 0, but on another vehicle
            lamp_at(0.80, -2.0, 0, Some(0)),
            lamp_at(-0.66, 0.0, 1, Some(0)),
        ];
        lamps[5].scale = 0.0;
        let c = cluster_lamps(&lamps, &ext, 0.25);
        let members: Vec<Vec<usize>> = c.iter().map(|c| c.members.clone()).collect();
        assert_eq!(members, vec![vec![0, 1, 4], vec![2], vec![3]]);
        // centroid viewpoint, seed axes
        let centroid = (0.70 + 0.75 + 0.80) / 3.0;
        assert!((c[0].world_from_shadow.translation.y - centroid).abs() < 1e-12);
        assert_eq!(
            c[0].world_from_shadow.matrix3,
            lamps[0].world_from_lamp.matrix3
        );
        // a cluster of one is the lamp's own frustum
        assert_eq!(c[1].extent, ext[0]);
        assert_eq!(c[1].world_from_shadow, lamps[2].world_from_lamp);
        // radius 0: one cluster per position
        assert_eq!(cluster_lamps(&lamps, &ext, 0.0).len(), 5);
    }

    #[test]
    fn lamp_group_divides_every_cluster() {
        let c = |n: usize| ShadowCluster {
            members: (0..n).collect(),
            world_from_shadow: DAffine3::IDENTITY,
            extent: [-1.0, 1.0, -1.0, 1.0],
        };
        assert_eq!(lamp_group(&[c(4), c(4)]), 4);
        assert_eq!(lamp_group(&[c(8), c(16)]), 8);
        assert_eq!(lamp_group(&[c(4), c(6)]), 2);
        assert_eq!(lamp_group(&[c(4), c(3)]), 1);
        assert_eq!(lamp_group(&[c(1)]), 1);
        assert_eq!(lamp_group(&[]), 1);
    }

    #[test]
    fn cluster_extent_covers_every_members_lit_cone_from_far_away() {
        let ext = [[-0.3, 0.4, -0.2, 0.05], [-0.1, 0.1, -0.1, 0.1]];
        let lamps = [
            lamp_at(0.70, 0.0, 0, None),
            lamp_at(0.78, 9.0, 1, None),
            lamp_at(0.62, -7.0, 0, None),
        ];
        let c = &cluster_lamps(&lamps, &ext, 0.25)[0];
        let shadow_from_world = c.world_from_shadow.inverse();
        // points a few metres and more along every member's lit-extent corners (and centre) fall
        // inside
        for l in &lamps {
            let [el, er, eb, et] = ext[l.profile];
            for (u, w) in [
                (el, eb),
                (el, et),
                (er, eb),
                (er, et),
                (0.5 * (el + er), 0.5 * (eb + et)),
            ] {
                for dist in [1.5 * CLUSTER_PARALLAX_NEAR_M, 10.0, 200.0] {
                    let dir = l.world_from_lamp.matrix3 * DVec3::new(1.0, -u, w).normalize();
                    let p = shadow_from_world
                        .transform_point3(l.world_from_lamp.translation + dir * dist);
                    let n = ndc(c.extent, p);
                    assert!(
                        n.x.abs() <= 1.0 + 1e-9 && n.y.abs() <= 1.0 + 1e-9,
                        "corner ({u}, {w}) at {dist} m: ndc {n}"
                    );
                }
            }
        }
        // and it is not much larger than the union (the members turn by ±9°, margin 0.04)
        assert!(
            c.extent[1] - c.extent[0] < 0.7 + 2.0 * 0.2 + 0.1,
            "{:?}",
            c.extent
        );
    }

    #[test]
    fn frustum_corners_map_to_ndc_corners() {
        let ext = [-0.5, 1.0, -0.3, 0.1];
        // right edge: u = −y/x = 1 → y = −x
        let p = ndc(ext, DVec3::new(10.0, -10.0, 1.0));
        assert!((p.x - 1.0).abs() < 1e-12);
        let p = ndc(ext, DVec3::new(10.0, 5.0, -3.0));
        assert!((p.x + 1.0).abs() < 1e-12 && (p.y + 1.0).abs() < 1e-12);
        let p = ndc(ext, DVec3::new(2.0, 0.0, 0.2));
        assert!((p.y - 1.0).abs() < 1e-12);
        assert!((p.z - NEAR_M / 2.0).abs() < 1e-15);
    }
}

//! Illuminance on a grid of nodes spanning a plane: the reference behind `nightdrive grid` and
//! the isolux plots.

use std::ops::Range;

use glam::DVec3;
use rayon::prelude::*;

use crate::light::{SurfacePoint, lamp_illuminance_lx};
use crate::render::PreparedScene;

/// A rectangular grid on a plane: node (i, j) is at `origin + i/(nu−1)·u + j/(nv−1)·v`
/// (a count of 1 puts the nodes on the origin edge), and the receiving side is along u × v.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridPlane {
    /// Node (0, 0), world, m.
    pub origin_m: DVec3,
    /// Edge from node (0, 0) to node (nu−1, 0), m.
    pub u_m: DVec3,
    /// Edge from node (0, 0) to node (0, nv−1), m.
    pub v_m: DVec3,
    /// Nodes along u.
    pub nu: usize,
    /// Nodes along v.
    pub nv: usize,
}

impl GridPlane {
    /// The world position of node (i, j), m.
    pub fn node_m(&self, i: usize, j: usize) -> DVec3 {
        let frac = |k: usize, n: usize| {
            if n > 1 {
                k as f64 / (n - 1) as f64
            } else {
                0.0
            }
        };
        self.origin_m + self.u_m * frac(i, self.nu) + self.v_m * frac(j, self.nv)
    }

    /// The unit normal of the receiving side, u × v normalised (zero for a degenerate plane).
    pub fn normal(&self) -> DVec3 {
        self.u_m.cross(self.v_m).normalize_or_zero()
    }

    /// Number of nodes, nu · nv.
    pub fn node_count(&self) -> usize {
        self.nu * self.nv
    }
}

impl PreparedScene {
    /// Illuminance (lx, all lamps, shadows on) at every node of `plane`, row-major in j (v) then
    /// i (u): `out[j * nu + i]`. See [`PreparedScene::grid_rows_illuminance_lx`].
    pub fn grid_illuminance_lx(&self, plane: &GridPlane) -> Vec<f64> {
        self.grid_rows_illuminance_lx(plane, 0..plane.nv)
    }

    /// Illuminance (lx) at the nodes of rows `rows` (j) of `plane`, row-major, nodes in
    /// parallel, so that a caller can stream a large grid a band of rows at a time. No triangle
    /// is skipped by the shadow rays: a node on a scene surface still sees past it (the shadow
    /// ray starts 1e-9 relative away), a node inside a solid is occluded. Same shadow rule as the
    /// renderer (a lamp's own vehicle does not shadow it).
    pub fn grid_rows_illuminance_lx(&self, plane: &GridPlane, rows: Range<usize>) -> Vec<f64> {
        let normal = plane.normal();
        let nu = plane.nu;
        (rows.start * nu..rows.end.min(plane.nv) * nu)
            .into_par_iter()
            .map(|k| {
                let p = plane.node_m(k % nu, k / nu);
                let sp = SurfacePoint {
                    point_m: p,
                    normal,
                    triangle: None,
                };
                let mut e = 0.0;
                for (l, lamp) in self.lamps.iter().enumerate() {
                    let e_l = lamp_illuminance_lx(lamp, &sp, None);
                    if e_l > 0.0 && !self.occluded(l, p, None) {
                        e += e_l;
                    }
                }
                e
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use photometry::adaptive::{AdaptiveModel, AdaptiveState};
    use photometry::frame::hv_deg_from_direction;

    use super::*;

    /// Mounting height of the test lamp above the road plane z = 0, m.
    const HEIGHT_M: f64 = 0.68;

    /// A luminaire `file` at (0, 0, 0.68 m) aimed along +x, loaded as a file of
    /// `examples/scenes/` (so the bundled lamps are `../lamps/…`).
    fn lamp_scene(file: &str) -> scene::Scene {
        let text = format!(
            "[[luminaire]]\nname = \"m\"\nfile = {file:?}\nposition_m = [0.0, 0.0, {HEIGHT_M:?}]\n"
        );
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes/t.toml");
        scene::load_str(&text, &path).unwrap()
    }

    /// The road ahead: x 5…105 m, y −12…12 m, 101 × 49 nodes, lit from above.
    fn road() -> GridPlane {
        GridPlane {
            origin_m: DVec3::new(5.0, -12.0, 0.0),
            u_m: DVec3::new(100.0, 0.0, 0.0),
            v_m: DVec3::new(0.0, 24.0, 0.0),
            nu: 101,
            nv: 49,
        }
    }

    #[test]
    fn a_matrix_lamp_fully_on_lights_the_road_as_its_plain_file() {
        let matrix = PreparedScene::new(&lamp_scene("../lamps/matrix-84.toml"));
        let plain = PreparedScene::new(&lamp_scene("../lamps/matrix-84.ies"));
        assert!(matrix.lamps[0].adaptive.is_some() && plain.lamps[0].adaptive.is_none());
        let a = matrix.grid_illuminance_lx(&road());
        let b = plain.grid_illuminance_lx(&road());
        let worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs() / y.max(1e-300))
            .fold(0.0, f64::max);
        assert!(worst <= 1e-12, "largest relative difference {worst}");
        assert!(
            b.iter().filter(|e| **e > 1.0).count() > 100,
            "the road is lit"
        );
    }

    #[test]
    fn a_dimmed_segment_darkens_exactly_its_part_of_the_road() {
        let mut s = lamp_scene("../lamps/matrix-84.toml");
        let model = s.lamps[0].adaptive().unwrap().sampler.model().clone();
        let AdaptiveModel::Segmented(segments) = &model else {
            panic!("not segmented");
        };
        // r3c15: the bottom row's column just right of V-V, H 0…0.894°, V −10…−1°.
        let k = segments.iter().position(|g| g.name == "r3c15").unwrap();
        let w = segments[k].window.unwrap();
        assert_eq!((w.h_min_deg, w.v_min_deg, w.v_max_deg), (0.0, -10.0, -1.0));
        let mut levels = vec![1.0f32; segments.len()];
        levels[k] = 0.25;
        s.set_lamp_adaptive_state(0, AdaptiveState::Levels(levels))
            .unwrap();
        let dimmed = PreparedScene::new(&s);
        let full = PreparedScene::new(&lamp_scene("../lamps/matrix-84.toml"));

        // Hand-worked point: H 0.45° right, V 1.5° down from a lamp 0.68 m high meets the road
        // d = 0.68 / tan 1.5° = 25.968 m away, at (d cos 0.45°, −d sin 0.45°, 0) =
        // (25.9674, −0.20395, 0). The synthetic beam there (photometry::synth::high_beam_model_cd)
        // is 50 000·g(0.45, 3)·g(−1.5, 1.5) + 10 000·g(0.45, 10)·g(−1.5, 3)
        // + 800·g(0.45, 30)·g(0.5, 8) = 39 601.7 cd, g(x, σ) = exp(−x²/2σ²); with
        // r = √(d² + 0.68²) = 25.9771 m and cos α = 0.68 / r, E = I·0.68 / r³ = 1.5362 lx at
        // level 1, 0.38405 lx at a quarter.
        let d_m = HEIGHT_M / 1.5f64.to_radians().tan();
        let h = 0.45f64.to_radians();
        let p = SurfacePoint {
            point_m: DVec3::new(d_m * h.cos(), -d_m * h.sin(), 0.0),
            normal: DVec3::Z,
            triangle: None,
        };
        let e_dimmed = lamp_illuminance_lx(&dimmed.lamps[0], &p, None);
        let e_full = lamp_illuminance_lx(&full.lamps[0], &p, None);
        // The file is the model rounded to 0.1 cd on a 0.2° grid, bilinear between: 0.1 %.
        assert!(
            (e_dimmed - 0.38405).abs() < 1e-3 * 0.38405,
            "dimmed {e_dimmed} lx, hand-worked 0.38405 lx"
        );
        assert!((e_full - 1.5362).abs() < 1e-3 * 1.5362, "full {e_full} lx");

        // Every node of the road around the segment's footprint (x 5…40 m, y −2…0.5 m, every
        // 0.5 m × 0.05 m): a quarter inside the segment's window, unchanged outside.
        let plane = GridPlane {
            origin_m: DVec3::new(5.0, -2.0, 0.0),
            u_m: DVec3::new(35.0, 0.0, 0.0),
            v_m: DVec3::new(0.0, 2.5, 0.0),
            nu: 71,
            nv: 51,
        };
        let a = dimmed.grid_illuminance_lx(&plane);
        let b = full.grid_illuminance_lx(&plane);
        let (mut inside, mut outside) = (0, 0);
        for j in 0..plane.nv {
            for i in 0..plane.nu {
                let n = j * plane.nu + i;
                let v = plane.node_m(i, j) - DVec3::new(0.0, 0.0, HEIGHT_M);
                let (h_deg, v_deg) = hv_deg_from_direction(v);
                // Nodes within 1e-9° of an edge could fall either side after rounding.
                let near_edge = [w.h_min_deg, w.h_max_deg]
                    .iter()
                    .any(|e| (h_deg - e).abs() < 1e-9)
                    || [w.v_min_deg, w.v_max_deg]
                        .iter()
                        .any(|e| (v_deg - e).abs() < 1e-9);
                if near_edge {
                    continue;
                }
                let want = if w.contains(h_deg, v_deg) {
                    inside += 1;
                    0.25 * b[n]
                } else {
                    outside += 1;
                    b[n]
                };
                assert!(
                    (a[n] - want).abs() <= 1e-12 * want,
                    "node ({i}, {j}) at H {h_deg:.3}° V {v_deg:.3}°: {} lx, expected {want} lx",
                    a[n]
                );
            }
        }
        assert!(
            inside >= 100 && outside >= 1000,
            "{inside} inside, {outside} outside"
        );
    }

    #[test]
    fn a_pixel_lamp_lights_the_road_through_its_image() {
        let mut s = lamp_scene("../lamps/pixel-dmd.toml");
        // Clear everywhere but a block of pixels: columns 800…879 (H 0…0.7°), rows 560…639
        // (V −1.4…−2.1°), which a road 0.68 m below sees 18.5…27.8 m ahead.
        let (w, h) = (1600usize, 800usize);
        let mut pixels = vec![1.0f32; w * h];
        for j in 560..640 {
            for i in 800..880 {
                pixels[j * w + i] = 0.0;
            }
        }
        s.set_lamp_adaptive_state(0, AdaptiveState::Pixels(pixels.into()))
            .unwrap();
        let lamp = &PreparedScene::new(&s).lamps[0];
        let e = |x: f64, y: f64| {
            let p = SurfacePoint {
                point_m: DVec3::new(x, y, 0.0),
                normal: DVec3::Z,
                triangle: None,
            };
            lamp_illuminance_lx(lamp, &p, None)
        };
        // Uniform 50 000 cd inside the window: E = 50 000 · cos α / r² with cos α = 0.68 / r.
        let closed = |x: f64, y: f64| {
            let r = (x * x + y * y + HEIGHT_M * HEIGHT_M).sqrt();
            50_000.0 * HEIGHT_M / r.powi(3)
        };
        // 22 m ahead, 0.1 m right: H 0.26°, V −1.77°, inside the dark block.
        assert_eq!(e(22.0, -0.1), 0.0);
        // 0.1 m left (H −0.26°), nearer (V −3.24°) and farther (V −1.30°): lit, exactly.
        for (x, y) in [(22.0, 0.1), (12.0, -0.1), (30.0, -0.1)] {
            let (got, want) = (e(x, y), closed(x, y));
            assert!(
                (got - want).abs() <= 1e-12 * want,
                "({x}, {y}): {got} lx, closed form {want} lx"
            );
        }
        // Below the window (V −3.89° at 10 m, the window ends at −3.5°): dark.
        assert_eq!(e(10.0, 0.0), 0.0);
    }
}

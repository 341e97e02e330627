//! Adaptive lamps: matrix (segmented) and pixel headlamps whose light is shaped at run time.
//!
//! Both are evaluated in the lamp's photometric frame, in the automotive H-V angles of
//! `docs/conventions.md` §4 (H plan-view, positive right; V true elevation, positive up):
//!
//! - a **segmented** lamp is N segments, each its own distribution (a file of its own, or an
//!   angular [`HvWindow`] of one shared file), each with a level 0–1 set at run time:
//!   `I(d) = Σ_k level_k · I_k(d) · [hv(d) ∈ W_k]` (no window: the whole sphere);
//! - a **pixel** lamp is a base (a distribution, or a uniform intensity) times a W × H
//!   transmission image over an H-V window: `I(d) = I_base(d) · T(hv(d))`, 0 outside the window.
//!
//! The pixel grid is uniform in H and V: pixel column `i` (0 at the left, H = `h_min_deg`) and row
//! `j` (0 at the top, V = `v_max_deg`, as in a PNG) covers
//! `H ∈ [h_min + i·ΔH, h_min + (i+1)·ΔH)`, `V ∈ (v_max − (j+1)·ΔV, v_max − j·ΔV]`,
//! `ΔH = (h_max − h_min)/W`, `ΔV = (v_max − v_min)/H`. [`PixelFilter::Nearest`] takes the
//! pixel a direction falls in; [`PixelFilter::Bilinear`] interpolates between pixel centres,
//! clamped to the edge pixels inside the window.

use std::sync::Arc;

use glam::DVec3;

use crate::IntensityDistribution;
use crate::frame::hv_deg_from_direction;
use crate::sample::Sampler;

/// Why an adaptive lamp or its run-time state is refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AdaptiveError {
    #[error(
        "window H {h_min}…{h_max}°, V {v_min}…{v_max}° is empty or not finite \
         (expected h_min < h_max and v_min < v_max, within −180…180° and −90…90°)"
    )]
    BadWindow {
        h_min: f64,
        h_max: f64,
        v_min: f64,
        v_max: f64,
    },
    #[error("a segmented lamp needs at least one segment")]
    NoSegments,
    #[error("pixel grid {width} × {height} is empty or larger than {max} pixels a side")]
    BadPixelGrid { width: u32, height: u32, max: u32 },
    #[error("uniform base intensity {0} cd is not a finite number ≥ 0")]
    BadUniform(f64),
    #[error("expected {expected} segment levels, found {found}")]
    LevelCount { expected: usize, found: usize },
    #[error("expected {expected} pixel values ({width} × {height}), found {found}")]
    PixelCount {
        expected: usize,
        found: usize,
        width: u32,
        height: u32,
    },
    #[error("{what} {index} is {value}: expected a number from 0 to 1")]
    OutOfRange {
        what: &'static str,
        index: usize,
        value: f32,
    },
    #[error("this lamp takes {expected}, not {found}")]
    WrongControl {
        expected: &'static str,
        found: &'static str,
    },
}

/// A rectangle of automotive H-V angles (degrees, photometric frame): `h_min ≤ H < h_max`,
/// `v_min ≤ V < v_max`. Half-open, so windows that tile an area count every direction once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HvWindow {
    pub h_min_deg: f64,
    pub h_max_deg: f64,
    pub v_min_deg: f64,
    pub v_max_deg: f64,
}

impl HvWindow {
    /// A window after checking that it is non-empty and on the sphere.
    pub fn new(h_deg: [f64; 2], v_deg: [f64; 2]) -> Result<Self, AdaptiveError> {
        let ok = h_deg.iter().chain(&v_deg).all(|x| x.is_finite())
            && h_deg[0] < h_deg[1]
            && v_deg[0] < v_deg[1]
            && h_deg[0] >= -180.0
            && h_deg[1] <= 180.0
            && v_deg[0] >= -90.0
            && v_deg[1] <= 90.0;
        if !ok {
            return Err(AdaptiveError::BadWindow {
                h_min: h_deg[0],
                h_max: h_deg[1],
                v_min: v_deg[0],
                v_max: v_deg[1],
            });
        }
        Ok(Self {
            h_min_deg: h_deg[0],
            h_max_deg: h_deg[1],
            v_min_deg: v_deg[0],
            v_max_deg: v_deg[1],
        })
    }

    /// Whether the direction at (H, V) degrees lies in the window.
    #[inline]
    pub fn contains(&self, h_deg: f64, v_deg: f64) -> bool {
        h_deg >= self.h_min_deg
            && h_deg < self.h_max_deg
            && v_deg >= self.v_min_deg
            && v_deg < self.v_max_deg
    }

    /// Width in H, degrees.
    pub fn width_deg(&self) -> f64 {
        self.h_max_deg - self.h_min_deg
    }

    /// Height in V, degrees.
    pub fn height_deg(&self) -> f64 {
        self.v_max_deg - self.v_min_deg
    }
}

/// How a pixel lamp's transmission image is sampled between pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PixelFilter {
    /// The pixel the direction falls in (a DMD mirror is on or off over its whole footprint).
    #[default]
    Nearest,
    /// Bilinear between pixel centres, clamped to the edge pixels inside the window.
    Bilinear,
}

/// The pixel grid of a pixel lamp: its H-V window, size and filter (the module docs give the
/// mapping of pixels to angles).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelGrid {
    pub window: HvWindow,
    pub width: u32,
    pub height: u32,
    pub filter: PixelFilter,
}

impl PixelGrid {
    /// Largest accepted side in pixels (a 4K DMD is 4096 wide).
    pub const MAX_SIDE: u32 = 8192;

    /// A grid after checking its size.
    pub fn new(
        window: HvWindow,
        width: u32,
        height: u32,
        filter: PixelFilter,
    ) -> Result<Self, AdaptiveError> {
        if width == 0 || height == 0 || width > Self::MAX_SIDE || height > Self::MAX_SIDE {
            return Err(AdaptiveError::BadPixelGrid {
                width,
                height,
                max: Self::MAX_SIDE,
            });
        }
        Ok(Self {
            window,
            width,
            height,
            filter,
        })
    }

    /// Number of pixels.
    pub fn len(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// Whether the grid has no pixels (never, once built by [`Self::new`]).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Continuous pixel coordinates (column, row; pixel `(i, j)` spans `[i, i+1) × [j, j+1)`) of
    /// the direction at (H, V), or None outside the window.
    #[inline]
    pub fn pixel_coords(&self, h_deg: f64, v_deg: f64) -> Option<(f64, f64)> {
        let w = &self.window;
        if !w.contains(h_deg, v_deg) {
            return None;
        }
        let x = (h_deg - w.h_min_deg) / w.width_deg() * self.width as f64;
        let y = (w.v_max_deg - v_deg) / w.height_deg() * self.height as f64;
        Some((x, y))
    }

    /// Transmission 0–1 of `pixels` (row-major, row 0 at the top) at (H, V); 0 outside.
    #[inline]
    pub fn transmission(&self, pixels: &[f32], h_deg: f64, v_deg: f64) -> f64 {
        let Some((x, y)) = self.pixel_coords(h_deg, v_deg) else {
            return 0.0;
        };
        let (w, h) = (self.width as usize, self.height as usize);
        let at = |i: usize, j: usize| pixels.get(j * w + i).copied().unwrap_or(0.0) as f64;
        match self.filter {
            PixelFilter::Nearest => {
                let i = (x as usize).min(w - 1);
                let j = (y as usize).min(h - 1);
                at(i, j)
            }
            PixelFilter::Bilinear => {
                let (sx, sy) = (
                    (x - 0.5).clamp(0.0, (w - 1) as f64),
                    (y - 0.5).clamp(0.0, (h - 1) as f64),
                );
                let (i0, j0) = (sx.floor() as usize, sy.floor() as usize);
                let (i1, j1) = ((i0 + 1).min(w - 1), (j0 + 1).min(h - 1));
                let (tx, ty) = (sx - i0 as f64, sy - j0 as f64);
                let top = at(i0, j0) * (1.0 - tx) + at(i1, j0) * tx;
                let bottom = at(i0, j1) * (1.0 - tx) + at(i1, j1) * tx;
                top * (1.0 - ty) + bottom * ty
            }
        }
    }
}

/// One segment of a matrix module.
#[derive(Clone, Debug)]
pub struct Segment {
    /// Name for the scene file, the protocol and reports ("s07").
    pub name: String,
    /// The segment's light at level 1 (absolute cd, the lamp's photometric frame).
    pub distribution: Arc<IntensityDistribution>,
    /// The part of `distribution` this segment owns; None: all of it.
    pub window: Option<HvWindow>,
}

/// The base of a pixel lamp.
#[derive(Clone, Debug)]
pub enum PixelBase {
    /// A measured or synthetic distribution (the module with every pixel on).
    Distribution(Arc<IntensityDistribution>),
    /// The same intensity (cd) in every direction of the window.
    UniformCd(f64),
}

/// What an adaptive lamp is made of (fixed when the scene is loaded).
#[derive(Clone, Debug)]
pub enum AdaptiveModel {
    Segmented(Vec<Segment>),
    Pixel { base: PixelBase, grid: PixelGrid },
}

/// The run-time command of an adaptive lamp.
#[derive(Clone, Debug, PartialEq)]
pub enum AdaptiveState {
    /// One level 0–1 per segment, in the model's order.
    Levels(Vec<f32>),
    /// Transmission 0–1 per pixel, row-major, row 0 at the top. Shared: a frame is set once
    /// and read by every renderer.
    Pixels(Arc<[f32]>),
}

impl AdaptiveState {
    fn kind(&self) -> &'static str {
        match self {
            AdaptiveState::Levels(_) => "segment levels",
            AdaptiveState::Pixels(_) => "a pixel image",
        }
    }
}

impl AdaptiveModel {
    /// A segmented model after checking it has segments.
    pub fn segmented(segments: Vec<Segment>) -> Result<Self, AdaptiveError> {
        if segments.is_empty() {
            return Err(AdaptiveError::NoSegments);
        }
        Ok(Self::Segmented(segments))
    }

    /// A pixel model after checking the uniform base.
    pub fn pixel(base: PixelBase, grid: PixelGrid) -> Result<Self, AdaptiveError> {
        if let PixelBase::UniformCd(cd) = base
            && !(cd.is_finite() && cd >= 0.0)
        {
            return Err(AdaptiveError::BadUniform(cd));
        }
        Ok(Self::Pixel { base, grid })
    }

    /// "segmented" or "pixel" (the `lamp_kind` of benchmark rows and reports).
    pub fn kind(&self) -> &'static str {
        match self {
            AdaptiveModel::Segmented(_) => "segmented",
            AdaptiveModel::Pixel { .. } => "pixel",
        }
    }

    /// Every segment or pixel fully on.
    pub fn full_state(&self) -> AdaptiveState {
        match self {
            AdaptiveModel::Segmented(s) => AdaptiveState::Levels(vec![1.0; s.len()]),
            AdaptiveModel::Pixel { grid, .. } => {
                AdaptiveState::Pixels(vec![1.0f32; grid.len()].into())
            }
        }
    }

    /// Checks that `state` commands this model: the right kind, count, and values in 0–1.
    pub fn check_state(&self, state: &AdaptiveState) -> Result<(), AdaptiveError> {
        let (values, what) = match (self, state) {
            (AdaptiveModel::Segmented(s), AdaptiveState::Levels(l)) => {
                if l.len() != s.len() {
                    return Err(AdaptiveError::LevelCount {
                        expected: s.len(),
                        found: l.len(),
                    });
                }
                (&l[..], "segment level")
            }
            (AdaptiveModel::Pixel { grid, .. }, AdaptiveState::Pixels(p)) => {
                if p.len() != grid.len() {
                    return Err(AdaptiveError::PixelCount {
                        expected: grid.len(),
                        found: p.len(),
                        width: grid.width,
                        height: grid.height,
                    });
                }
                (&p[..], "pixel")
            }
            (AdaptiveModel::Segmented(_), s) => {
                return Err(AdaptiveError::WrongControl {
                    expected: "segment levels",
                    found: s.kind(),
                });
            }
            (AdaptiveModel::Pixel { .. }, s) => {
                return Err(AdaptiveError::WrongControl {
                    expected: "a pixel image",
                    found: s.kind(),
                });
            }
        };
        match values.iter().position(|v| !(0.0..=1.0).contains(v)) {
            Some(index) => Err(AdaptiveError::OutOfRange {
                what,
                index,
                value: values[index],
            }),
            None => Ok(()),
        }
    }

    /// A prepared evaluator (bilinear samplers of every distribution) for hot loops. Segments
    /// that share one distribution (windows of one file) share one sampler.
    pub fn sampler(&self) -> AdaptiveSampler {
        let samplers = match self {
            AdaptiveModel::Segmented(s) => {
                let mut out: Vec<Arc<Sampler>> = Vec::with_capacity(s.len());
                for (k, g) in s.iter().enumerate() {
                    let shared = s[..k]
                        .iter()
                        .position(|e| Arc::ptr_eq(&e.distribution, &g.distribution));
                    out.push(match shared {
                        Some(j) => out[j].clone(),
                        None => Arc::new(g.distribution.sampler()),
                    });
                }
                out
            }
            AdaptiveModel::Pixel {
                base: PixelBase::Distribution(d),
                ..
            } => vec![Arc::new(d.sampler())],
            AdaptiveModel::Pixel { .. } => Vec::new(),
        };
        let h_index = match self {
            AdaptiveModel::Segmented(s) => HIndex::new(s),
            AdaptiveModel::Pixel { .. } => HIndex::default(),
        };
        AdaptiveSampler {
            model: self.clone(),
            samplers,
            h_index,
        }
    }

    /// Intensity (cd) toward the photometric-frame direction `dir` (any length > 0) under
    /// `state` (checked by [`Self::check_state`]; a state of the other kind gives 0). Slow path:
    /// builds samplers; use [`Self::sampler`] in loops.
    pub fn intensity_cd(&self, state: &AdaptiveState, dir: DVec3) -> f64 {
        self.sampler().intensity_cd(state, dir)
    }

    /// The lamp as commanded, tabulated as a Type A (H-V) distribution on the given angles (for
    /// the regulation checks, plots and anything else that reads a plain distribution).
    pub fn tabulate(
        &self,
        state: &AdaptiveState,
        h_deg: &[f64],
        v_deg: &[f64],
    ) -> Result<IntensityDistribution, crate::GridError> {
        let s = self.sampler();
        let mut cd = Vec::with_capacity(h_deg.len() * v_deg.len());
        for &h in h_deg {
            for &v in v_deg {
                cd.push(s.intensity_at_hv(state, h, v));
            }
        }
        IntensityDistribution::new(
            crate::PhotometricType::A,
            h_deg.to_vec(),
            v_deg.to_vec(),
            cd,
            crate::Symmetry::None,
        )
    }
}

/// [`AdaptiveModel`] with its samplers prepared.
#[derive(Clone, Debug)]
pub struct AdaptiveSampler {
    model: AdaptiveModel,
    samplers: Vec<Arc<Sampler>>,
    h_index: HIndex,
}

/// The segments that can hold a direction, by its H, so that an evaluation tests a few windows
/// instead of all: `edges` are the windows' distinct H edges, sorted; `bins[i]` the segments (in
/// model order) whose window spans `[edges[i], edges[i+1])` or that have no window; `outside`
/// those without a window, for H before the first edge or from the last one on. A window that
/// holds H spans H's bin, because both its edges are among `edges`.
#[derive(Clone, Debug, Default)]
struct HIndex {
    edges: Vec<f64>,
    bins: Vec<Vec<u32>>,
    outside: Vec<u32>,
}

impl HIndex {
    fn new(segments: &[Segment]) -> Self {
        let mut edges: Vec<f64> = segments
            .iter()
            .filter_map(|s| s.window)
            .flat_map(|w| [w.h_min_deg, w.h_max_deg])
            .collect();
        edges.sort_by(f64::total_cmp);
        edges.dedup();
        let all = 0..segments.len() as u32;
        let outside = all
            .clone()
            .filter(|&k| segments[k as usize].window.is_none())
            .collect();
        let bins = edges
            .windows(2)
            .map(|e| {
                all.clone()
                    .filter(|&k| {
                        segments[k as usize]
                            .window
                            .is_none_or(|w| w.h_min_deg <= e[0] && w.h_max_deg >= e[1])
                    })
                    .collect()
            })
            .collect();
        Self {
            edges,
            bins,
            outside,
        }
    }

    /// The segments to test at `h_deg`, in model order.
    #[inline]
    fn candidates(&self, h_deg: f64) -> &[u32] {
        let i = self.edges.partition_point(|e| *e <= h_deg);
        if i == 0 || i >= self.edges.len() {
            &self.outside
        } else {
            &self.bins[i - 1]
        }
    }
}

impl AdaptiveSampler {
    /// The model evaluated.
    pub fn model(&self) -> &AdaptiveModel {
        &self.model
    }

    /// As [`AdaptiveModel::intensity_cd`].
    pub fn intensity_cd(&self, state: &AdaptiveState, dir: DVec3) -> f64 {
        let (h, v) = hv_deg_from_direction(dir);
        self.combine(state, h, v, |s| s.intensity_cd(dir))
    }

    /// Intensity (cd) at the automotive angles (H, V) in degrees under `state`; exact on a Type A
    /// file's own nodes (no round trip through a direction).
    pub fn intensity_at_hv(&self, state: &AdaptiveState, h_deg: f64, v_deg: f64) -> f64 {
        self.combine(state, h_deg, v_deg, |s| s.intensity_at_hv(h_deg, v_deg))
    }

    /// The model's sum or product at (H, V), with `sample` giving a distribution's intensity
    /// toward the same direction.
    #[inline]
    fn combine(
        &self,
        state: &AdaptiveState,
        h_deg: f64,
        v_deg: f64,
        sample: impl Fn(&Sampler) -> f64,
    ) -> f64 {
        match (&self.model, state) {
            (AdaptiveModel::Segmented(segments), AdaptiveState::Levels(levels)) => self
                .h_index
                .candidates(h_deg)
                .iter()
                .map(|&k| k as usize)
                .filter_map(|k| {
                    let l = *levels.get(k)?;
                    (l > 0.0 && segments[k].window.is_none_or(|w| w.contains(h_deg, v_deg)))
                        .then(|| l as f64 * sample(&self.samplers[k]))
                })
                .sum(),
            (AdaptiveModel::Pixel { base, grid }, AdaptiveState::Pixels(pixels)) => {
                let t = grid.transmission(pixels, h_deg, v_deg);
                if t == 0.0 {
                    return 0.0;
                }
                t * match base {
                    PixelBase::UniformCd(cd) => *cd,
                    PixelBase::Distribution(_) => sample(&self.samplers[0]),
                }
            }
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::direction_from_hv_deg;

    fn window(h: [f64; 2], v: [f64; 2]) -> HvWindow {
        HvWindow::new(h, v).unwrap()
    }

    /// A Type A lamp of 3000 cd + 100 cd per degree of H over −20…20° × −10…10°.
    fn ramp() -> Arc<IntensityDistribution> {
        let h: Vec<f64> = (-20..=20).map(f64::from).collect();
        let v: Vec<f64> = (-10..=10).map(f64::from).collect();
        let cd = h
            .iter()
            .flat_map(|&h| v.iter().map(move |_| 3000.0 + 100.0 * h))
            .collect();
        Arc::new(
            IntensityDistribution::new(crate::PhotometricType::A, h, v, cd, crate::Symmetry::None)
                .unwrap(),
        )
    }

    #[test]
    fn windows_that_tile_a_file_at_level_one_are_the_file() {
        let file = ramp();
        // Four columns of 10° over the file's whole H range, each the full V range.
        let segments = (0..4)
            .map(|k| Segment {
                name: format!("s{k}"),
                distribution: file.clone(),
                // The last column reaches past the file's 20° so that H = 20° is inside it.
                window: Some(window(
                    [
                        -20.0 + 10.0 * k as f64,
                        if k == 3 {
                            20.5
                        } else {
                            -10.0 + 10.0 * k as f64
                        },
                    ],
                    [-10.0, 10.5],
                )),
            })
            .collect();
        let model = AdaptiveModel::segmented(segments).unwrap();
        let full = model.full_state();
        let s = model.sampler();
        for h in [-20.0, -19.5, -10.0, -0.25, 0.0, 7.3, 20.0] {
            for v in [-10.0, 0.0, 4.5, 10.0] {
                let d = direction_from_hv_deg(h, v);
                let plain = file.intensity_cd(d);
                let lamp = s.intensity_cd(&full, d);
                assert!(
                    (lamp - plain).abs() <= 1e-9 * plain,
                    "H {h} V {v}: {lamp} vs {plain}"
                );
            }
        }
    }

    #[test]
    fn a_dimmed_segment_scales_only_its_window() {
        let file = ramp();
        let seg = |k: usize, h: [f64; 2]| Segment {
            name: format!("s{k}"),
            distribution: file.clone(),
            window: Some(window(h, [-10.0, 10.0])),
        };
        let model =
            AdaptiveModel::segmented(vec![seg(0, [-20.0, 0.0]), seg(1, [0.0, 20.0])]).unwrap();
        let state = AdaptiveState::Levels(vec![1.0, 0.25]);
        model.check_state(&state).unwrap();
        // H = 5° right: 3500 cd at a quarter; H = −5°: 2500 cd in full.
        let right = model.intensity_cd(&state, direction_from_hv_deg(5.0, 0.0));
        let left = model.intensity_cd(&state, direction_from_hv_deg(-5.0, 0.0));
        assert!((right - 0.25 * 3500.0).abs() < 1e-9, "{right}");
        assert!((left - 2500.0).abs() < 1e-9, "{left}");
    }

    #[test]
    fn pixels_map_to_angles_as_documented() {
        // 4 × 2 pixels over H −2…2°, V −1…1°: pixel (i, j) spans H [−2 + i, −1 + i), row 0 on top.
        let grid =
            PixelGrid::new(window([-2.0, 2.0], [-1.0, 1.0]), 4, 2, PixelFilter::Nearest).unwrap();
        let mut pixels = vec![0.0f32; 8];
        pixels[1] = 1.0; // column 1, top row: H −1…0°, V 0…1°
        let model = AdaptiveModel::pixel(PixelBase::UniformCd(50_000.0), grid).unwrap();
        let state = AdaptiveState::Pixels(pixels.into());
        model.check_state(&state).unwrap();
        let at = |h, v| model.intensity_cd(&state, direction_from_hv_deg(h, v));
        assert_eq!(at(-0.5, 0.5), 50_000.0);
        assert_eq!(at(-1.0, 0.999), 50_000.0); // left edge belongs to the pixel
        assert_eq!(at(0.0, 0.5), 0.0); // right edge belongs to the next pixel
        assert_eq!(at(-0.5, -0.5), 0.0); // bottom row
        assert_eq!(at(-2.5, 0.5), 0.0); // outside the window
    }

    #[test]
    fn bilinear_pixels_interpolate_between_centres() {
        let grid =
            PixelGrid::new(window([0.0, 2.0], [0.0, 1.0]), 2, 1, PixelFilter::Bilinear).unwrap();
        let state = AdaptiveState::Pixels(vec![0.0f32, 1.0].into());
        let model = AdaptiveModel::pixel(PixelBase::UniformCd(100.0), grid).unwrap();
        // Centres at H 0.5° (0) and 1.5° (1): H = 1° is halfway; before the first centre, 0.
        let at = |h| model.intensity_cd(&state, direction_from_hv_deg(h, 0.5));
        assert!((at(1.0) - 50.0).abs() < 1e-9, "{}", at(1.0));
        assert!((at(1.25) - 75.0).abs() < 1e-9);
        assert_eq!(at(0.2), 0.0);
        assert_eq!(at(1.9), 100.0);
    }

    #[test]
    fn bad_states_are_refused_with_what_was_expected() {
        let grid =
            PixelGrid::new(window([-1.0, 1.0], [-1.0, 1.0]), 2, 2, PixelFilter::Nearest).unwrap();
        let model = AdaptiveModel::pixel(PixelBase::UniformCd(1.0), grid).unwrap();
        let short = AdaptiveState::Pixels(vec![1.0f32; 3].into());
        assert!(matches!(
            model.check_state(&short),
            Err(AdaptiveError::PixelCount { .. })
        ));
        let nan = AdaptiveState::Pixels(vec![1.0, f32::NAN, 0.0, 0.0].into());
        assert!(matches!(
            model.check_state(&nan),
            Err(AdaptiveError::OutOfRange { index: 1, .. })
        ));
        let wrong = AdaptiveState::Levels(vec![1.0]);
        assert!(matches!(
            model.check_state(&wrong),
            Err(AdaptiveError::WrongControl { .. })
        ));
        assert!(HvWindow::new([1.0, 1.0], [0.0, 1.0]).is_err());
        assert!(HvWindow::new([0.0, f64::NAN], [0.0, 1.0]).is_err());
        assert!(
            PixelGrid::new(window([0.0, 1.0], [0.0, 1.0]), 0, 4, PixelFilter::Nearest).is_err()
        );
        assert!(AdaptiveModel::pixel(PixelBase::UniformCd(-1.0), grid).is_err());
        assert!(AdaptiveModel::segmented(Vec::new()).is_err());
    }

    #[test]
    fn the_h_index_finds_every_window_that_holds_a_direction() {
        // Overlapping windows, a window-less segment, gaps, and windows beyond the file: the sum
        // through the index is the sum over every segment, to the bit.
        let file = ramp();
        let seg = |k: usize, w: Option<HvWindow>| Segment {
            name: format!("s{k}"),
            distribution: file.clone(),
            window: w,
        };
        let segments = vec![
            seg(0, Some(window([-20.0, 5.0], [-10.0, 0.0]))),
            seg(1, Some(window([-3.0, 2.0], [-5.0, 10.0]))),
            seg(2, None),
            seg(3, Some(window([2.0, 30.0], [-10.0, 10.0]))),
            seg(4, Some(window([-40.0, -25.0], [-10.0, 10.0]))),
            seg(5, Some(window([-3.0, 2.0], [-10.0, -5.0]))),
        ];
        let levels = vec![1.0f32, 0.5, 0.25, 0.75, 1.0, 0.0];
        let model = AdaptiveModel::segmented(segments.clone()).unwrap();
        let state = AdaptiveState::Levels(levels.clone());
        let s = model.sampler();
        for i in 0..=130 {
            for j in 0..=24 {
                let (h, v) = (-45.0 + 0.7 * i as f64, -12.0 + j as f64);
                let want: f64 = segments
                    .iter()
                    .zip(&levels)
                    .filter(|(g, l)| **l > 0.0 && g.window.is_none_or(|w| w.contains(h, v)))
                    .map(|(g, l)| *l as f64 * g.distribution.intensity_at_hv(h, v))
                    .sum();
                let got = s.intensity_at_hv(&state, h, v);
                assert_eq!(
                    got.to_bits(),
                    want.to_bits(),
                    "H {h} V {v}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn tabulating_the_full_state_reproduces_the_lamp() {
        let file = ramp();
        let model = AdaptiveModel::segmented(vec![Segment {
            name: "all".into(),
            distribution: file.clone(),
            window: None,
        }])
        .unwrap();
        let h: Vec<f64> = (-20..=20).map(f64::from).collect();
        let v: Vec<f64> = (-10..=10).map(f64::from).collect();
        let t = model.tabulate(&model.full_state(), &h, &v).unwrap();
        assert_eq!(t.candela_cd, file.candela_cd);
    }
}

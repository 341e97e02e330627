//! Adaptive lamps on the GPU (matrix and pixel headlamps, `photometry::adaptive`): a base profile
//! times a per-lamp transmission mask over an H-V window of the lamp's photometric frame,
//! sampled in the lighting pass after the profile lookup (lighting.wgsl `mask_transmission`).
//!
//! - **Pixel lamp**: the base is the model's distribution (or, for a uniform base, a Type A
//!   profile of that intensity over the window and 1° around it, so that the map's bilinear edge
//!   lies outside the window); the mask is the pixel image at native resolution in one layer of
//!   an `R32Float` texture array, mapped to angles and filtered (nearest or bilinear, clamped to
//!   the edge pixels) exactly as `photometry::adaptive::PixelGrid::transmission`.
//! - **Segmented lamp whose segments share one file** (windows of one distribution, or no
//!   window): the base is the file; the mask is piecewise constant over the cells of the
//!   rectilinear grid made of every window edge (a window without bounds spans the sphere).
//!   Cell (i, j) = `[h_i, h_i+1) × [v_j, v_j+1)` holds the sum of the levels of the segments
//!   whose windows contain it, so `base · mask = Σ level_k · I · [hv ∈ W_k]` exactly, whatever
//!   the windows (overlapping, with gaps, of any size). The shader finds a cell with the bin
//!   tables of the `direct` variant (`light_data::angle_bins`: one load and a short scan per
//!   axis). The levels are rasterised into the cells (a few hundred values) when they change.
//! - **Segments with files of their own** are not a product of one base and a mask: they render
//!   as one renderer lamp per segment ([`GpuAdaptive::per_segment`]), each with the segment's
//!   file as its profile, its window as a window mask (no values, no texture layer) and
//!   `level · scale` as its scale, so a
//!   new set of levels is a write of the lamp records only, and a segment at level 0 is not
//!   drawn (lamps that are off are not uploaded). Exact in every variant; the cost is one lamp
//!   lookup per pixel per lit segment, and one profile per distinct segment file (in map2d a
//!   32 MiB candela map each with the default map). The live path does this
//!   (`live_scene::LiveScene`); [`GpuAdaptive::from_model`] refuses such a model.
//!
//! The mask multiplies the profile lookup of every variant (direct, map2d, volume3d), so each
//! variant's accuracy is that of its plain lamps. Its cost per pixel and masked lamp: a window
//! test and one texel load (nearest), four (bilinear), or two bin-table brackets and one load
//! (cells); lamps without a mask pay nothing, and a renderer without masks compiles the code out
//! (`MASK_KINDS`). Measured against plain lamps: docs/performance.md, "Adaptive lamps". A new command reaches the GPU through
//! [`crate::Renderer::set_adaptive_state`], a `queue.write_texture` of the changed layer (5 MB
//! for 1600 × 800 pixels; levels a few hundred bytes), never a rebuild; a state identical to the
//! last one (the same pixel image, equal levels) is not uploaded again.

use std::borrow::Cow;
use std::sync::Arc;

use photometry::IntensityDistribution;
use photometry::adaptive::{
    AdaptiveModel, AdaptiveState, HvWindow, PixelBase, PixelFilter, PixelGrid,
};

use crate::GpuError;
use crate::bindings::{self, Binding};
use crate::records::{MASK_BILINEAR, MASK_CELLS, MASK_NEAREST, MASK_WINDOW};

/// Edges of a window without bounds: past every H in (−180°, 180°] and V in [−90°, 90°].
const OPEN_H_DEG: [f64; 2] = [-180.0, 181.0];
const OPEN_V_DEG: [f64; 2] = [-90.0, 91.0];

/// Margin of a uniform base's profile around its window, degrees: more than a candela-map texel
/// anywhere on the sphere (≤ 0.35°, `map`), so the window sees the constant.
const UNIFORM_MARGIN_DEG: f64 = 1.0;

/// How a lamp's mask maps H-V angles (photometric frame, degrees) to its values.
#[derive(Clone, Debug, PartialEq)]
pub enum MaskShape {
    /// A pixel image (row-major, row 0 at the top) over the grid's window.
    Pixels(PixelGrid),
    /// Piecewise constant over the cells of increasing edges (module doc); values row-major,
    /// row j = `[v_j, v_j+1)`, column i = `[h_i, h_i+1)`.
    Cells {
        h_edges_deg: Vec<f64>,
        v_edges_deg: Vec<f64>,
        /// Per segment, the cells its window covers: columns `[c0, c1)`, rows `[r0, r1)`.
        segments: Vec<[usize; 4]>,
    },
    /// 1 inside the window, 0 outside: a segment's window ([`GpuAdaptive::per_segment`]). It
    /// has no values, takes no layer of the mask array and no command.
    Window(HvWindow),
}

/// An adaptive lamp as the GPU renderer holds it: a profile and a mask over it.
#[derive(Clone, Debug)]
pub struct GpuAdaptive {
    /// The profile the mask multiplies (the lamp's profile on the GPU).
    pub base: Arc<IntensityDistribution>,
    pub mask: MaskShape,
}

impl GpuAdaptive {
    /// The base and mask of `model` (module doc); an error for segments with files of their own.
    pub fn from_model(model: &AdaptiveModel) -> Result<Self, GpuError> {
        match model {
            AdaptiveModel::Pixel { base, grid } => Ok(Self {
                base: match base {
                    PixelBase::Distribution(d) => d.clone(),
                    PixelBase::UniformCd(cd) => Arc::new(uniform_profile(&grid.window, *cd)?),
                },
                mask: MaskShape::Pixels(*grid),
            }),
            AdaptiveModel::Segmented(segments) => {
                let file = &segments[0].distribution;
                if let Some(s) = segments
                    .iter()
                    .find(|s| !(Arc::ptr_eq(&s.distribution, file) || *s.distribution == **file))
                {
                    return Err(GpuError::Config(format!(
                        "segment {:?} has a photometry file of its own: a mask takes segments \
                         that are windows of one file (render such a lamp as one lamp per \
                         segment, GpuAdaptive::per_segment)",
                        s.name
                    )));
                }
                // [H edges, V edges] of each segment's window
                let bounds = |s: &photometry::adaptive::Segment| match s.window {
                    Some(w) => [[w.h_min_deg, w.h_max_deg], [w.v_min_deg, w.v_max_deg]],
                    None => [OPEN_H_DEG, OPEN_V_DEG],
                };
                let edges = |axis: usize| {
                    let mut e: Vec<f64> = segments.iter().flat_map(|s| bounds(s)[axis]).collect();
                    e.sort_by(f64::total_cmp);
                    e.dedup();
                    e
                };
                let (h_edges_deg, v_edges_deg) = (edges(0), edges(1));
                let at = |edges: &[f64], x: f64| {
                    edges
                        .iter()
                        .position(|&e| e == x)
                        .expect("every window edge is an edge")
                };
                let cells = segments
                    .iter()
                    .map(|s| {
                        let [h, v] = bounds(s);
                        [
                            at(&h_edges_deg, h[0]),
                            at(&h_edges_deg, h[1]),
                            at(&v_edges_deg, v[0]),
                            at(&v_edges_deg, v[1]),
                        ]
                    })
                    .collect();
                Ok(Self {
                    base: file.clone(),
                    mask: MaskShape::Cells {
                        h_edges_deg,
                        v_edges_deg,
                        segments: cells,
                    },
                })
            }
        }
    }
}

/// One renderer lamp of a segment with a photometry file of its own
/// ([`GpuAdaptive::per_segment`]).
#[derive(Clone, Debug)]
pub struct SegmentLamp {
    /// The segment's light at level 1 (its profile).
    pub distribution: Arc<IntensityDistribution>,
    /// Its window ([`MaskShape::Window`]); None: the whole file.
    pub window: Option<MaskShape>,
}

impl GpuAdaptive {
    /// A segmented lamp whose segments do not share one file, as one renderer lamp per segment
    /// (module doc): the segment's file as its profile, its window as a window mask and its
    /// level times the lamp's scale as its scale. None for a model that
    /// [`GpuAdaptive::from_model`] renders as one masked lamp.
    pub fn per_segment(model: &AdaptiveModel) -> Option<Vec<SegmentLamp>> {
        let AdaptiveModel::Segmented(segments) = model else {
            return None;
        };
        if GpuAdaptive::from_model(model).is_ok() {
            return None;
        }
        Some(
            segments
                .iter()
                .map(|s| SegmentLamp {
                    distribution: s.distribution.clone(),
                    window: s.window.map(MaskShape::Window),
                })
                .collect(),
        )
    }
}

/// A Type A profile of `cd` over `window` and [`UNIFORM_MARGIN_DEG`] around it, 0 beyond.
fn uniform_profile(window: &HvWindow, cd: f64) -> Result<IntensityDistribution, GpuError> {
    let m = UNIFORM_MARGIN_DEG;
    let h = vec![
        (window.h_min_deg - m).max(-180.0),
        (window.h_max_deg + m).min(180.0),
    ];
    let v = vec![
        (window.v_min_deg - m).max(-90.0),
        (window.v_max_deg + m).min(90.0),
    ];
    IntensityDistribution::new(
        photometry::PhotometricType::A,
        h,
        v,
        vec![cd; 4],
        photometry::Symmetry::None,
    )
    .map_err(|e| GpuError::Config(format!("uniform pixel-lamp base: {e}")))
}

impl MaskShape {
    /// Columns and rows of the mask's values (none for a window).
    pub fn size(&self) -> [u32; 2] {
        match self {
            MaskShape::Pixels(g) => [g.width, g.height],
            MaskShape::Window(_) => [0, 0],
            MaskShape::Cells {
                h_edges_deg,
                v_edges_deg,
                ..
            } => [
                (h_edges_deg.len() - 1) as u32,
                (v_edges_deg.len() - 1) as u32,
            ],
        }
    }

    /// The window the mask covers (0 outside it), degrees: H min, H max, V min, V max.
    pub fn window_deg(&self) -> [f64; 4] {
        let of = |w: &HvWindow| [w.h_min_deg, w.h_max_deg, w.v_min_deg, w.v_max_deg];
        match self {
            MaskShape::Pixels(g) => of(&g.window),
            MaskShape::Window(w) => of(w),
            MaskShape::Cells {
                h_edges_deg: h,
                v_edges_deg: v,
                ..
            } => [h[0], h[h.len() - 1], v[0], v[v.len() - 1]],
        }
    }

    /// [`crate::records::LampGpu::mask_kind`] of this shape.
    pub(crate) fn kind(&self) -> u32 {
        match self {
            MaskShape::Pixels(g) => match g.filter {
                PixelFilter::Nearest => MASK_NEAREST,
                PixelFilter::Bilinear => MASK_BILINEAR,
            },
            MaskShape::Cells { .. } => MASK_CELLS,
            MaskShape::Window(_) => MASK_WINDOW,
        }
    }

    /// The values `state` gives this mask, row-major ([`Self::size`]); an error when the state
    /// is of the other kind or of the wrong length.
    pub fn values<'a>(&self, state: &'a AdaptiveState) -> Result<Cow<'a, [f32]>, GpuError> {
        match (self, state) {
            (MaskShape::Pixels(g), AdaptiveState::Pixels(p)) if p.len() == g.len() => {
                Ok(Cow::Borrowed(&p[..]))
            }
            (MaskShape::Cells { segments, .. }, AdaptiveState::Levels(levels))
                if levels.len() == segments.len() =>
            {
                let [w, h] = self.size().map(|x| x as usize);
                let mut cells = vec![0.0f32; w * h];
                for (&[c0, c1, r0, r1], &l) in segments.iter().zip(levels) {
                    for row in cells.chunks_mut(w).take(r1).skip(r0) {
                        for c in &mut row[c0..c1] {
                            *c += l;
                        }
                    }
                }
                Ok(Cow::Owned(cells))
            }
            (MaskShape::Window(_), _) => Ok(Cow::Borrowed(&[])),
            _ => Err(GpuError::Config(format!(
                "an adaptive state that does not fit the lamp's mask ({} values expected)",
                match self {
                    MaskShape::Pixels(g) => format!("{} pixels", g.len()),
                    MaskShape::Cells { segments, .. } =>
                        format!("{} segment levels", segments.len()),
                    MaskShape::Window(_) => unreachable!("a window takes any command"),
                }
            ))),
        }
    }

    /// Transmission at (H, V) degrees under `state` (the CPU twin of lighting.wgsl's
    /// `mask_transmission`, for the lamp lenses' intensity toward the eye); 0 for a state that
    /// does not fit.
    pub fn transmission(&self, state: &AdaptiveState, h_deg: f64, v_deg: f64) -> f64 {
        match (self, state) {
            (MaskShape::Pixels(g), AdaptiveState::Pixels(p)) => g.transmission(p, h_deg, v_deg),
            (
                MaskShape::Cells {
                    h_edges_deg: he,
                    v_edges_deg: ve,
                    segments,
                },
                AdaptiveState::Levels(levels),
            ) => segments
                .iter()
                .zip(levels)
                .filter(|&(&[c0, c1, r0, r1], _)| {
                    h_deg >= he[c0] && h_deg < he[c1] && v_deg >= ve[r0] && v_deg < ve[r1]
                })
                .map(|(_, &l)| l as f64)
                .sum(),
            (MaskShape::Window(w), _) => w.contains(h_deg, v_deg) as u32 as f64,
            _ => 0.0,
        }
    }
}

/// A lamp mask on the GPU: its shape, its layer, where its cell edges are in the grid buffer,
/// and the state last uploaded.
pub(crate) struct MaskSlot {
    pub shape: MaskShape,
    /// Its layer of the mask array (None for a window, which has no values).
    pub layer: Option<u32>,
    /// `[h offset, h count, h bins offset, h bins]` and the same for V (cells only).
    pub h_grid: [u32; 4],
    pub v_grid: [u32; 4],
    pub last: Option<AdaptiveState>,
}

impl MaskSlot {
    /// Whether `state` is what was uploaded last (the same pixel image, equal levels).
    fn is_current(&self, state: &AdaptiveState) -> bool {
        match (&self.last, state) {
            (Some(AdaptiveState::Pixels(a)), AdaptiveState::Pixels(b)) => Arc::ptr_eq(a, b),
            (Some(AdaptiveState::Levels(a)), AdaptiveState::Levels(b)) => a == b,
            _ => false,
        }
    }
}

/// Every lamp mask of a renderer: one `R32Float` array layer for each with values (as large as
/// the largest mask; each uses its top-left corner), and the cells' edges with their bin tables.
pub(crate) struct MaskData {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    grid: wgpu::Buffer,
    pub slots: Vec<MaskSlot>,
    /// Bytes of the texture and the grid buffer (0 without masks).
    pub bytes: u64,
    /// Bit `kind` set for every mask kind present (the lighting pass's `MASK_KINDS` constant).
    pub kinds: u32,
}

impl MaskData {
    pub fn new(
        device: &wgpu::Device,
        shapes: &[MaskShape],
        max_side: u32,
        max_layers: u32,
    ) -> Result<Self, GpuError> {
        use wgpu::util::DeviceExt;
        let mut size = [1u32, 1u32];
        for s in shapes {
            let [w, h] = s.size();
            if w > max_side || h > max_side {
                return Err(GpuError::Config(format!(
                    "a lamp mask of {w} × {h} values exceeds this adapter's largest texture, \
                     {max_side} × {max_side}"
                )));
            }
            size = [size[0].max(w), size[1].max(h)];
        }
        let valued = shapes
            .iter()
            .filter(|s| !matches!(s, MaskShape::Window(_)))
            .count();
        if valued > max_layers as usize {
            return Err(GpuError::Config(format!(
                "{valued} adaptive lamps exceed this adapter's {max_layers} texture-array layers"
            )));
        }
        let mut grid: Vec<f32> = Vec::new();
        let mut table = |edges: &[f64]| -> [u32; 4] {
            let e: Vec<f32> = edges.iter().map(|&x| x as f32).collect();
            let bins = crate::light_data::angle_bins(&e);
            let at = grid.len() as u32;
            grid.extend(&e);
            let bins_at = grid.len() as u32;
            grid.extend(bins.iter().map(|&b| b as f32));
            [at, e.len() as u32, bins_at, bins.len() as u32]
        };
        let mut next_layer = 0u32;
        let slots: Vec<MaskSlot> = shapes
            .iter()
            .map(|shape| {
                let (h_grid, v_grid) = match shape {
                    MaskShape::Cells {
                        h_edges_deg,
                        v_edges_deg,
                        ..
                    } => (table(h_edges_deg), table(v_edges_deg)),
                    MaskShape::Pixels(_) | MaskShape::Window(_) => ([0; 4], [0; 4]),
                };
                let layer = (!matches!(shape, MaskShape::Window(_))).then(|| {
                    next_layer += 1;
                    next_layer - 1
                });
                MaskSlot {
                    shape: shape.clone(),
                    layer,
                    h_grid,
                    v_grid,
                    last: None,
                }
            })
            .collect();
        if grid.is_empty() {
            grid.push(0.0);
        }
        let layers = next_layer.max(1);
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("lamp masks"),
            size: wgpu::Extent3d {
                width: size[0],
                height: size[1],
                depth_or_array_layers: layers,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::R32Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let grid_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("lamp mask cells"),
            contents: bytemuck::cast_slice(&grid),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let kinds = shapes.iter().fold(0, |k, s| k | (1 << s.kind()));
        Ok(Self {
            // the one texel and value bound when there are no masks are not counted
            bytes: if valued == 0 {
                0
            } else {
                size[0] as u64 * size[1] as u64 * layers as u64 * 4 + grid.len() as u64 * 4
            },
            texture,
            view,
            grid: grid_buffer,
            slots,
            kinds,
        })
    }

    /// Uploads mask `index`'s values for `state` unless they are the ones uploaded last.
    pub fn set_state(
        &mut self,
        queue: &wgpu::Queue,
        index: usize,
        state: &AdaptiveState,
    ) -> Result<(), GpuError> {
        let count = self.slots.len();
        let slot = self.slots.get_mut(index).ok_or_else(|| {
            GpuError::Config(format!(
                "lamp mask {index} out of range ({count} adaptive lamps)"
            ))
        })?;
        let Some(layer) = slot.layer else {
            return Ok(()); // a window: nothing to upload
        };
        if slot.is_current(state) {
            return Ok(());
        }
        let values = slot.shape.values(state)?;
        let [w, h] = slot.shape.size();
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: 0,
                    z: layer,
                },
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(&values),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * w),
                rows_per_image: Some(h),
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        slot.last = Some(state.clone());
        Ok(())
    }

    /// The lighting pass's mask bindings, in order (lamp_lookup.wgsl names).
    pub fn bindings() -> Vec<Binding> {
        vec![
            Binding::new(
                "var lamp_masks: texture_2d_array<f32>",
                bindings::texture(wgpu::TextureViewDimension::D2Array),
            ),
            Binding::new(
                "var<storage, read> mask_grid: array<f32>",
                bindings::storage_read_only(),
            ),
        ]
    }

    /// The resources of [`Self::bindings`], in order.
    pub fn resources(&self) -> [wgpu::BindingResource<'_>; 2] {
        [
            wgpu::BindingResource::TextureView(&self.view),
            self.grid.as_entire_binding(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use photometry::adaptive::Segment;

    fn window(h: [f64; 2], v: [f64; 2]) -> Option<HvWindow> {
        Some(HvWindow::new(h, v).unwrap())
    }

    fn ramp() -> Arc<IntensityDistribution> {
        let h: Vec<f64> = (-20..=20).map(f64::from).collect();
        let v: Vec<f64> = (-10..=10).map(f64::from).collect();
        let cd = h
            .iter()
            .flat_map(|&h| v.iter().map(move |_| 3000.0 + 100.0 * h))
            .collect();
        Arc::new(
            IntensityDistribution::new(
                photometry::PhotometricType::A,
                h,
                v,
                cd,
                photometry::Symmetry::None,
            )
            .unwrap(),
        )
    }

    /// Overlapping windows, a gap and a window without bounds: base · cells equals the model
    /// (photometry::adaptive) at points inside, on the edges of, between and outside windows.
    #[test]
    fn cells_times_the_file_are_the_segmented_model() {
        let file = ramp();
        let seg = |name: &str, w| Segment {
            name: name.into(),
            distribution: file.clone(),
            window: w,
        };
        let model = AdaptiveModel::segmented(vec![
            seg("a", window([-10.0, 0.0], [-2.0, 3.0])),
            seg("b", window([-4.0, 6.0], [0.0, 1.5])),
            seg("c", window([8.0, 12.0], [-5.0, 5.0])),
            seg("all", None),
        ])
        .unwrap();
        let gpu = GpuAdaptive::from_model(&model).unwrap();
        assert!(Arc::ptr_eq(&gpu.base, &file));
        let state = AdaptiveState::Levels(vec![0.5, 0.25, 1.0, 0.125]);
        let values = gpu.mask.values(&state).unwrap();
        let MaskShape::Cells {
            h_edges_deg,
            v_edges_deg,
            ..
        } = &gpu.mask
        else {
            panic!("cells expected");
        };
        let s = model.sampler();
        let mut checked = 0;
        for h in [
            -15.0, -10.0, -7.0, -4.0, -0.1, 0.0, 3.0, 6.0, 7.0, 8.0, 11.9, 12.0, 19.0,
        ] {
            for v in [
                -8.0, -5.0, -2.0, -0.5, 0.0, 1.0, 1.5, 2.9, 3.0, 4.99, 5.0, 9.0,
            ] {
                // the cell lookup the shader makes, on the rasterised values
                let i = h_edges_deg.iter().rposition(|&e| e <= h).unwrap();
                let j = v_edges_deg.iter().rposition(|&e| e <= v).unwrap();
                let t = values[j * (h_edges_deg.len() - 1) + i] as f64;
                let got = t * gpu.base.intensity_at_hv(h, v);
                let want = s.intensity_at_hv(&state, h, v);
                assert!(
                    (got - want).abs() <= 1e-9 * want.abs().max(1.0),
                    "H {h} V {v}: {got} vs {want}"
                );
                let twin = gpu.mask.transmission(&state, h, v);
                assert!(
                    (twin - t).abs() < 1e-7,
                    "H {h} V {v}: twin {twin}, cell {t}"
                );
                checked += 1;
            }
        }
        assert_eq!(checked, 13 * 12);
    }

    #[test]
    fn segments_with_files_of_their_own_are_refused_by_name() {
        let seg = |name: &str, d| Segment {
            name: name.into(),
            distribution: d,
            window: None,
        };
        let other = Arc::new(ramp().scaled(0.5));
        let model = AdaptiveModel::segmented(vec![seg("s0", ramp()), seg("s1", other)]).unwrap();
        let e = GpuAdaptive::from_model(&model).unwrap_err().to_string();
        assert!(e.contains("\"s1\"") && e.contains("one file"), "{e}");
        // ... and render as one lamp per segment, a window as a window mask
        let lamps = GpuAdaptive::per_segment(&model).expect("per segment");
        assert_eq!(lamps.len(), 2);
        assert!(lamps.iter().all(|l| l.window.is_none()));
        let windowed = AdaptiveModel::segmented(vec![
            Segment {
                window: window([-2.0, 3.0], [-1.0, 1.0]),
                ..seg("w", ramp())
            },
            seg("s1", ramp().scaled(0.5).into()),
        ])
        .unwrap();
        let lamps = GpuAdaptive::per_segment(&windowed).unwrap();
        let mask = lamps[0].window.as_ref().unwrap();
        assert_eq!(mask.kind(), MASK_WINDOW);
        assert_eq!(mask.size(), [0, 0]);
        let any = AdaptiveState::Levels(vec![]);
        assert_eq!(mask.transmission(&any, 2.9, 0.5), 1.0);
        assert_eq!(mask.transmission(&any, 3.0, 0.5), 0.0);
        // equal files that are separate allocations count as one file: one masked lamp
        let model = AdaptiveModel::segmented(vec![seg("s0", ramp()), seg("s1", ramp())]).unwrap();
        assert!(GpuAdaptive::from_model(&model).is_ok());
        assert!(GpuAdaptive::per_segment(&model).is_none());
    }

    #[test]
    fn a_uniform_base_is_constant_over_its_window_and_a_margin() {
        let grid = PixelGrid::new(
            HvWindow::new([-7.0, 7.0], [-3.5, 3.5]).unwrap(),
            16,
            8,
            PixelFilter::Bilinear,
        )
        .unwrap();
        let model = AdaptiveModel::pixel(PixelBase::UniformCd(50_000.0), grid).unwrap();
        let gpu = GpuAdaptive::from_model(&model).unwrap();
        for (h, v) in [(-7.9, 0.0), (7.9, 4.4), (0.0, -4.4), (3.0, 1.0)] {
            assert_eq!(gpu.base.intensity_at_hv(h, v), 50_000.0, "H {h} V {v}");
        }
        assert_eq!(gpu.base.intensity_at_hv(9.0, 0.0), 0.0);
        assert_eq!(gpu.mask.kind(), MASK_BILINEAR);
        assert!(gpu.mask.values(&AdaptiveState::Levels(vec![1.0])).is_err());
        let ok = AdaptiveState::Pixels(vec![0.5f32; 128].into());
        assert_eq!(gpu.mask.values(&ok).unwrap().len(), 128);
    }
}

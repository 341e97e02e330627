//! Adaptive lamp modules: the `.toml` description that a lamp's `file` may name instead of a
//! photometry file — a segmented (matrix) lamp or a pixel lamp (`photometry::adaptive`, syntax in
//! `docs/scene-format.md`). The module is read once per scene; its `distribution` is the module
//! fully on (every segment at 1, every pixel clear), for the analyses that read a plain lamp.

use std::io::Cursor;

use photometry::PhotometricType;
use photometry::adaptive::{
    AdaptiveError, AdaptiveModel, AdaptiveSampler, AdaptiveState, HvWindow, PixelBase, PixelFilter,
    PixelGrid, Segment,
};
use serde::Deserialize;

use super::*;

/// Most segments a module may have (a fixed bound: matrix modules have tens, the largest about a
/// hundred).
pub const MAX_SEGMENTS: usize = 1024;

/// Largest transmission image file read (a 8192 × 8192 16-bit PNG stays well below).
pub const MAX_IMAGE_FILE_BYTES: u64 = 256 << 20;

/// Whether a lamp `file` names an adaptive module (`.toml`) rather than a photometry file.
pub(super) fn is_module_path(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
}

/// A module as the scene keeps it: the prepared model, shared by every lamp that names it, and
/// the state each such lamp starts in.
#[derive(Debug)]
pub(super) struct LoadedModule {
    pub sampler: Arc<AdaptiveSampler>,
    pub initial: AdaptiveState,
}

/// A module file as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModuleFile {
    adaptive: Spanned<ModuleDef>,
    #[serde(default, rename = "segment")]
    segments: Vec<Spanned<SegmentDef>>,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum ModuleKind {
    Segmented,
    Pixel,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum FilterDef {
    Nearest,
    Bilinear,
}

/// `[adaptive]`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModuleDef {
    kind: ModuleKind,
    #[serde(default)]
    #[allow(dead_code)]
    description: Option<String>,
    /// Segmented: the file the segments' windows cut (a segment's own `file` overrides it).
    /// Pixel: the base distribution (excludes `uniform_cd`).
    #[serde(default)]
    file: Option<Spanned<String>>,
    /// Pixel: a uniform base intensity, cd.
    #[serde(default)]
    uniform_cd: Option<Spanned<f64>>,
    /// Pixel: the window, degrees.
    #[serde(default)]
    h_deg: Option<Spanned<[f64; 2]>>,
    #[serde(default)]
    v_deg: Option<Spanned<[f64; 2]>>,
    /// Pixel: [width, height].
    #[serde(default)]
    pixels: Option<Spanned<[u32; 2]>>,
    #[serde(default)]
    filter: Option<FilterDef>,
    /// Pixel: the initial transmission image (PNG 8/16-bit grey, or EXR); default all clear.
    #[serde(default)]
    image: Option<Spanned<String>>,
}

/// `[[segment]]`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SegmentDef {
    name: Spanned<String>,
    #[serde(default)]
    file: Option<Spanned<String>>,
    #[serde(default)]
    h_deg: Option<Spanned<[f64; 2]>>,
    #[serde(default)]
    v_deg: Option<Spanned<[f64; 2]>>,
    /// Initial level 0–1 (default 1).
    #[serde(default)]
    level: Option<Spanned<f64>>,
}

/// A module file's text, for located errors.
struct ModuleText<'a> {
    path: &'a Path,
    text: String,
}

impl ModuleText<'_> {
    fn loc(&self, offset: usize, key: &str) -> Location {
        Location::at_offset(self.path, &self.text, offset, Some(key.to_string()))
    }

    fn invalid<T>(&self, offset: usize, key: &str, message: impl Into<String>) -> R<T> {
        Err(SceneError::Invalid {
            at: self.loc(offset, key),
            message: message.into(),
            suggestion: None,
        })
    }

    fn relative(&self, rel: &str) -> PathBuf {
        self.path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default()
            .join(rel)
    }
}

impl Builder {
    /// The module at `path` (named at `at`), read once per scene.
    pub(super) fn adaptive_module(&mut self, at: Location, path: &Path) -> R<LoadedLamp> {
        if let Some(d) = self.lamp_cache.get(path) {
            return Ok(d.clone());
        }
        let text = user_files::read_to_string(path, MAX_SCENE_FILE_BYTES).map_err(|e| {
            SceneError::Invalid {
                at: at.clone(),
                message: format!("cannot read the adaptive module: {e}"),
                suggestion: None,
            }
        })?;
        let file: ModuleFile = super::parse_file(&text, path)?;
        let m = ModuleText { path, text };
        let (model, initial, full) = match file.adaptive.get_ref().kind {
            ModuleKind::Segmented => self.segmented(&m, &file)?,
            ModuleKind::Pixel => self.pixel(&m, &file)?,
        };
        let loaded = LoadedLamp {
            distribution: full,
            tilt: None,
            adaptive: Some(Arc::new(LoadedModule {
                sampler: Arc::new(model.sampler()),
                initial,
            })),
        };
        self.lamp_cache.insert(path.to_path_buf(), loaded.clone());
        self.scene.files.push(path.to_path_buf());
        Ok(loaded)
    }

    fn segmented(
        &mut self,
        m: &ModuleText,
        file: &ModuleFile,
    ) -> R<(AdaptiveModel, AdaptiveState, Arc<IntensityDistribution>)> {
        let def = file.adaptive.get_ref();
        let start = file.adaptive.span().start;
        for (key, given) in [
            ("uniform_cd", def.uniform_cd.is_some()),
            ("h_deg", def.h_deg.is_some()),
            ("v_deg", def.v_deg.is_some()),
            ("pixels", def.pixels.is_some()),
            ("filter", def.filter.is_some()),
            ("image", def.image.is_some()),
        ] {
            if given {
                return m.invalid(
                    start,
                    &format!("adaptive.{key}"),
                    format!(
                        "`{key}` belongs to a pixel lamp; a segmented lamp has `file` and \
                         [[segment]]s"
                    ),
                );
            }
        }
        if file.segments.is_empty() {
            return m.invalid(
                start,
                "segment",
                "a segmented lamp needs at least one [[segment]] (name, and a file or an H-V \
                 window h_deg / v_deg of the module's file)",
            );
        }
        if file.segments.len() > MAX_SEGMENTS {
            return m.invalid(
                file.segments[MAX_SEGMENTS].span().start,
                "segment",
                format!(
                    "{} segments: a module has at most {MAX_SEGMENTS}",
                    file.segments.len()
                ),
            );
        }
        let shared = match &def.file {
            Some(f) => {
                let at = m.loc(f.span().start, "adaptive.file");
                Some(self.segment_file(at, &m.relative(f.get_ref()))?)
            }
            None => None,
        };
        let mut segments = Vec::with_capacity(file.segments.len());
        let mut levels = Vec::with_capacity(file.segments.len());
        for s in &file.segments {
            let seg = s.get_ref();
            let name = seg.name.get_ref().clone();
            let key = format!("segment `{name}`");
            if segments.iter().any(|g: &Segment| g.name == name) {
                return m.invalid(
                    seg.name.span().start,
                    &key,
                    format!("segment `{name}` is defined twice"),
                );
            }
            let distribution = match (&seg.file, &shared) {
                (Some(f), _) => {
                    let at = m.loc(f.span().start, &format!("{key}.file"));
                    self.segment_file(at, &m.relative(f.get_ref()))?
                }
                (None, Some(d)) => d.clone(),
                (None, None) => {
                    return m.invalid(
                        s.span().start,
                        &key,
                        "no photometry: give the segment a `file`, or the module one \
                         ([adaptive] file) that its window cuts",
                    );
                }
            };
            let window = match (&seg.h_deg, &seg.v_deg) {
                (None, None) if seg.file.is_none() => {
                    return m.invalid(
                        s.span().start,
                        &key,
                        "a segment of the module's file needs its window: h_deg = [from, to] \
                         and / or v_deg = [from, to]",
                    );
                }
                (None, None) => None,
                (h, v) => {
                    let offset = h.as_ref().or(v.as_ref()).map_or(0, |x| x.span().start);
                    let hh = h.as_ref().map_or([-180.0, 180.0], |x| *x.get_ref());
                    let vv = v.as_ref().map_or([-90.0, 90.0], |x| *x.get_ref());
                    match HvWindow::new(hh, vv) {
                        Ok(w) => Some(w),
                        Err(e) => return m.invalid(offset, &key, e.to_string()),
                    }
                }
            };
            let level = match &seg.level {
                None => 1.0,
                Some(l) => {
                    let x = *l.get_ref();
                    if !(0.0..=1.0).contains(&x) {
                        return m.invalid(
                            l.span().start,
                            &format!("{key}.level"),
                            format!("level must be within 0…1, got {x}"),
                        );
                    }
                    x as f32
                }
            };
            segments.push(Segment {
                name,
                distribution,
                window,
            });
            levels.push(level);
        }
        let model = AdaptiveModel::segmented(segments)
            .or_else(|e| m.invalid(start, "segment", e.to_string()))?;
        let full =
            full_segmented(&model).or_else(|e| m.invalid(start, "adaptive", e.to_string()))?;
        Ok((model, AdaptiveState::Levels(levels), full))
    }

    /// A segment's or a pixel base's photometry file; TILT tables are refused (a module is one
    /// optical unit: its tilt belongs to the lamp, not to a segment).
    fn segment_file(&mut self, at: Location, path: &Path) -> R<Arc<IntensityDistribution>> {
        if is_module_path(path) {
            return Err(SceneError::Invalid {
                at,
                message: format!(
                    "{} is a module description: a module's segments and base are \
                     photometry files (IES or EULUMDAT)",
                    path.display()
                ),
                suggestion: None,
            });
        }
        let loaded = self.photometry_file(at.clone(), path)?;
        if loaded.tilt.is_some() {
            return Err(SceneError::Invalid {
                at,
                message: format!(
                    "{} has TILT factors, which a segment or pixel base cannot take (write the \
                     file with TILT=NONE)",
                    path.display()
                ),
                suggestion: None,
            });
        }
        Ok(loaded.distribution)
    }

    fn pixel(
        &mut self,
        m: &ModuleText,
        file: &ModuleFile,
    ) -> R<(AdaptiveModel, AdaptiveState, Arc<IntensityDistribution>)> {
        let def = file.adaptive.get_ref();
        let start = file.adaptive.span().start;
        if let Some(s) = file.segments.first() {
            return m.invalid(
                s.span().start,
                "segment",
                "a pixel lamp has no [[segment]]s (its image is the control)",
            );
        }
        let base = match (&def.file, &def.uniform_cd) {
            (Some(_), Some(u)) => {
                return m.invalid(
                    u.span().start,
                    "adaptive.uniform_cd",
                    "give the base as `file` or as `uniform_cd`, not both",
                );
            }
            (Some(f), None) => {
                let at = m.loc(f.span().start, "adaptive.file");
                PixelBase::Distribution(self.segment_file(at, &m.relative(f.get_ref()))?)
            }
            (None, Some(u)) => PixelBase::UniformCd(*u.get_ref()),
            (None, None) => {
                return m.invalid(
                    start,
                    "adaptive",
                    "a pixel lamp needs its base: `file` (a photometry file) or `uniform_cd`",
                );
            }
        };
        let (Some(h), Some(v), Some(px)) = (&def.h_deg, &def.v_deg, &def.pixels) else {
            return m.invalid(
                start,
                "adaptive",
                "a pixel lamp needs h_deg = [from, to], v_deg = [from, to] and pixels = \
                 [width, height]",
            );
        };
        let window = HvWindow::new(*h.get_ref(), *v.get_ref())
            .or_else(|e| m.invalid(h.span().start, "adaptive.h_deg", e.to_string()))?;
        let [width, height] = *px.get_ref();
        let filter = match def.filter {
            None | Some(FilterDef::Nearest) => PixelFilter::Nearest,
            Some(FilterDef::Bilinear) => PixelFilter::Bilinear,
        };
        let grid = PixelGrid::new(window, width, height, filter)
            .or_else(|e| m.invalid(px.span().start, "adaptive.pixels", e.to_string()))?;
        if grid.len() as u64 > self.limits.max_pixels {
            let message = over_budget(
                "pixels of a pixel lamp",
                grid.len() as f64,
                "max_pixels",
                self.limits.max_pixels,
            );
            return m.invalid(px.span().start, "adaptive.pixels", message);
        }
        let model = AdaptiveModel::pixel(base, grid).or_else(|e| {
            let offset = def.uniform_cd.as_ref().map_or(start, |u| u.span().start);
            m.invalid(offset, "adaptive.uniform_cd", e.to_string())
        })?;
        let initial = match &def.image {
            None => model.full_state(),
            Some(img) => {
                let at = m.loc(img.span().start, "adaptive.image");
                let path = m.relative(img.get_ref());
                let pixels = read_transmission(&at, &path, width, height)?;
                let state = AdaptiveState::Pixels(pixels.into());
                if let Err(e) = model.check_state(&state) {
                    let message = match e {
                        AdaptiveError::OutOfRange { index, value, .. } => format!(
                            "{}: pixel (column {}, row {}) is {value}: expected a transmission \
                             from 0 to 1",
                            path.display(),
                            index % width as usize,
                            index / width as usize
                        ),
                        e => format!("{}: {e}", path.display()),
                    };
                    return Err(SceneError::Invalid {
                        at,
                        message,
                        suggestion: None,
                    });
                }
                self.scene.files.push(path);
                state
            }
        };
        let full = full_pixel(&model).or_else(|e| m.invalid(start, "adaptive", e.to_string()))?;
        Ok((model, initial, full))
    }

    /// `lamp` made adaptive with `module`, within the scene's pixel budget.
    pub(super) fn make_adaptive(
        &mut self,
        si: usize,
        at: usize,
        key: &str,
        lamp: LampInstance,
        module: &LoadedModule,
    ) -> R<LampInstance> {
        if let AdaptiveModel::Pixel { grid, .. } = module.sampler.model() {
            self.pixels += grid.len() as u64;
            if self.pixels > self.limits.max_pixels {
                let message = over_budget(
                    "pixels of every pixel lamp together",
                    self.pixels as f64,
                    "max_pixels",
                    self.limits.max_pixels,
                );
                return self.invalid(si, at, key, message);
            }
        }
        lamp.with_adaptive_sampler(module.sampler.clone(), module.initial.clone())
            .or_else(|e| self.invalid(si, at, key, e.to_string()))
    }
}

/// A transmission image of `width` × `height` pixels, 0–1, row-major from the top: an 8- or
/// 16-bit greyscale PNG (value / 255 or / 65535) or an EXR (its `Y` channel, or its only one).
/// The size is checked from the header before any pixel is decoded.
fn read_transmission(at: &Location, path: &Path, width: u32, height: u32) -> R<Vec<f32>> {
    let fail = |message: String| SceneError::Invalid {
        at: at.clone(),
        message: format!("transmission image {}: {message}", path.display()),
        suggestion: None,
    };
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    if !matches!(ext.as_deref(), Some("png" | "exr")) {
        return Err(fail(
            "expected a .png (8- or 16-bit grey) or an .exr file".into(),
        ));
    }
    let bytes = user_files::read(path, MAX_IMAGE_FILE_BYTES).map_err(|e| fail(e.to_string()))?;
    let size_error = |w: usize, h: usize| {
        fail(format!(
            "is {w} × {h} pixels; the lamp's grid is {width} × {height}"
        ))
    };
    match ext.as_deref() {
        Some("png") => {
            let reader =
                || image::ImageReader::with_format(Cursor::new(&bytes), image::ImageFormat::Png);
            let (w, h) = reader()
                .into_dimensions()
                .map_err(|e| fail(e.to_string()))?;
            if (w, h) != (width, height) {
                return Err(size_error(w as usize, h as usize));
            }
            match reader().decode().map_err(|e| fail(e.to_string()))? {
                image::DynamicImage::ImageLuma8(img) => {
                    Ok(img.into_raw().iter().map(|&v| v as f32 / 255.0).collect())
                }
                image::DynamicImage::ImageLuma16(img) => {
                    Ok(img.into_raw().iter().map(|&v| v as f32 / 65535.0).collect())
                }
                other => Err(fail(format!(
                    "is {:?}: expected an 8- or 16-bit greyscale PNG",
                    other.color()
                ))),
            }
        }
        _ => {
            use exr::prelude::*;
            let meta = exr::meta::MetaData::read_from_buffered(Cursor::new(&bytes), false)
                .map_err(|e| fail(e.to_string()))?;
            let Some(header) = meta.headers.first() else {
                return Err(fail("has no layer".into()));
            };
            let size = header.layer_size;
            if (size.width(), size.height()) != (width as usize, height as usize) {
                return Err(size_error(size.width(), size.height()));
            }
            let image = read()
                .no_deep_data()
                .largest_resolution_level()
                .all_channels()
                .first_valid_layer()
                .all_attributes()
                .from_buffered(Cursor::new(&bytes))
                .map_err(|e| fail(e.to_string()))?;
            let layer = &image.layer_data;
            let list = &layer.channel_data.list;
            let channel = list
                .iter()
                .find(|c| c.name.eq("Y"))
                .or(if list.len() == 1 { list.first() } else { None })
                .ok_or_else(|| fail("has no channel named Y and more than one channel".into()))?;
            let values: Vec<f32> = channel.sample_data.values_as_f32().collect();
            if (layer.size.width(), layer.size.height()) != (width as usize, height as usize)
                || values.len() != width as usize * height as usize
            {
                return Err(size_error(layer.size.width(), layer.size.height()));
            }
            Ok(values)
        }
    }
}

/// Builds a sorted, duplicate-free axis from `(from, to, step)` pieces and extra nodes (degrees).
fn axis(pieces: &[(f64, f64, f64)], extra: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = extra.into_iter().filter(|x| x.is_finite()).collect();
    for &(from, to, step) in pieces {
        let n = ((to - from) / step).round() as i64;
        out.extend((0..=n).map(|k| from + k as f64 * step));
    }
    out.sort_by(f64::total_cmp);
    out.dedup_by(|b, a| *b - *a < 1e-7);
    out
}

/// Most node × segment evaluations spent on tabulating a module fully on, or on deciding
/// whether its windows tile its file (about a second).
const MAX_TABULATION_WORK: f64 = 2e8;

/// Width of the node that ends a window's inside before its (excluded) upper edge, degrees.
const EDGE_EPS_DEG: f64 = 1e-6;

/// The segmented module fully on: the shared file itself when every segment is a window of one
/// Type A file and the windows tile its measured range exactly once (so the sum is the file, to
/// the bit), else the model tabulated as Type A on 0.25° within H ±30°, V ±20° (2.5° outside)
/// plus a node on each side of every window edge.
fn full_segmented(model: &AdaptiveModel) -> Result<Arc<IntensityDistribution>, String> {
    let AdaptiveModel::Segmented(segments) = model else {
        return Err("not a segmented module".into());
    };
    if let Some(d) = tiled_file(segments) {
        return Ok(d);
    }
    let edges = |f: fn(&HvWindow) -> [f64; 2]| {
        segments
            .iter()
            .filter_map(|s| s.window.as_ref())
            .flat_map(move |w| {
                let [a, b] = f(w);
                [a, a - EDGE_EPS_DEG, b, b - EDGE_EPS_DEG]
            })
            .collect::<Vec<_>>()
    };
    const H_PIECES: [(f64, f64, f64); 3] = [
        (-180.0, -30.0, 2.5),
        (-30.0, 30.0, 0.25),
        (30.0, 180.0, 2.5),
    ];
    const V_PIECES: [(f64, f64, f64); 3] =
        [(-90.0, -20.0, 2.5), (-20.0, 20.0, 0.25), (20.0, 90.0, 2.5)];
    let mut h = axis(
        &H_PIECES,
        edges(|w| [w.h_min_deg, w.h_max_deg])
            .into_iter()
            .filter(|x| (-180.0..=180.0).contains(x)),
    );
    let mut v = axis(
        &V_PIECES,
        edges(|w| [w.v_min_deg, w.v_max_deg])
            .into_iter()
            .filter(|x| (-90.0..=90.0).contains(x)),
    );
    // Each node costs a window test per segment: with many distinct edges, the edge nodes are
    // left out rather than let a module take minutes to load (the table is then sharp to 0.25°).
    if (h.len() * v.len()) as f64 * segments.len() as f64 > MAX_TABULATION_WORK {
        h = axis(&H_PIECES, []);
        v = axis(&V_PIECES, []);
    }
    model
        .tabulate(&model.full_state(), &h, &v)
        .map(Arc::new)
        .map_err(|e| format!("cannot tabulate the module fully on: {e}"))
}

/// The one Type A file every segment is a window of, when the windows tile its measured range
/// (every point of it in exactly one window). Windows are half-open rectangles whose edges are
/// among the breakpoints, so testing every pair of breakpoints (the file's range ends included)
/// decides every cell between them.
fn tiled_file(segments: &[Segment]) -> Option<Arc<IntensityDistribution>> {
    let file = &segments.first()?.distribution;
    if file.photometric_type != PhotometricType::A
        || !segments
            .iter()
            .all(|s| Arc::ptr_eq(&s.distribution, file) && s.window.is_some())
    {
        return None;
    }
    let windows: Vec<HvWindow> = segments.iter().filter_map(|s| s.window).collect();
    let (h0, h1) = (*file.horizontal_deg.first()?, *file.horizontal_deg.last()?);
    let (v0, v1) = (*file.vertical_deg.first()?, *file.vertical_deg.last()?);
    let breakpoints = |lo: f64, hi: f64, f: &dyn Fn(&HvWindow) -> [f64; 2]| {
        let mut b: Vec<f64> = windows
            .iter()
            .flat_map(f)
            .filter(|x| *x > lo && *x < hi)
            .chain([lo, hi])
            .collect();
        b.sort_by(f64::total_cmp);
        b.dedup();
        b
    };
    let hs = breakpoints(h0, h1, &|w| [w.h_min_deg, w.h_max_deg]);
    let vs = breakpoints(v0, v1, &|w| [w.v_min_deg, w.v_max_deg]);
    if (hs.len() * vs.len()) as f64 * windows.len() as f64 > MAX_TABULATION_WORK {
        return None;
    }
    let once = hs.iter().all(|&h| {
        vs.iter()
            .all(|&v| windows.iter().filter(|w| w.contains(h, v)).count() == 1)
    });
    once.then(|| file.clone())
}

/// The pixel module fully on (every pixel clear), tabulated as Type A over its window only (so
/// it is 0 outside, as the model is): the window's edges (the upper ones just inside) and, for a
/// Type A base, the base's own nodes inside; for another type of base, at most 1000 nodes a side
/// (0.1° or coarser).
fn full_pixel(model: &AdaptiveModel) -> Result<Arc<IntensityDistribution>, String> {
    let AdaptiveModel::Pixel { base, grid } = model else {
        return Err("not a pixel module".into());
    };
    let w = grid.window;
    let inside = |lo: f64, hi: f64, nodes: Option<&[f64]>| {
        let hi_in = hi - EDGE_EPS_DEG;
        let step = ((hi - lo) / 1000.0).max(0.1);
        let mut out: Vec<f64> = match nodes {
            Some(n) => n
                .iter()
                .copied()
                .filter(|x| *x > lo && *x < hi_in)
                .collect(),
            None => {
                let n = ((hi - lo) / step).floor() as usize;
                (1..n)
                    .map(|k| lo + k as f64 * step)
                    .filter(|x| *x < hi_in)
                    .collect()
            }
        };
        out.push(lo);
        out.push(hi_in);
        out.sort_by(f64::total_cmp);
        out.dedup_by(|b, a| *b - *a < 1e-7);
        out
    };
    let (h, v) = match base {
        PixelBase::UniformCd(_) => (
            inside(w.h_min_deg, w.h_max_deg, Some(&[])),
            inside(w.v_min_deg, w.v_max_deg, Some(&[])),
        ),
        PixelBase::Distribution(d) if d.photometric_type == PhotometricType::A => (
            inside(w.h_min_deg, w.h_max_deg, Some(&d.horizontal_deg)),
            inside(w.v_min_deg, w.v_max_deg, Some(&d.vertical_deg)),
        ),
        PixelBase::Distribution(_) => (
            inside(w.h_min_deg, w.h_max_deg, None),
            inside(w.v_min_deg, w.v_max_deg, None),
        ),
    };
    model
        .tabulate(&model.full_state(), &h, &v)
        .map(Arc::new)
        .map_err(|e| format!("cannot tabulate the module fully on: {e}"))
}

//! One-shot headless render of a scene view (what `nightdrive render --backend gpu` calls).

use std::time::Instant;

use crate::{
    Camera, FrameImages, GpuContext, GpuError, RenderConfig, Renderer, SceneInput, Variant,
    from_scene,
};

/// Images of one view in physical units, row-major from the top-left pixel.
pub struct ViewImages {
    pub width: u32,
    pub height: u32,
    /// Illuminance on the visible surface, lx (lamps only, 0 on the sky).
    pub illuminance_lx: Vec<f32>,
    /// Photopic luminance toward the eye, cd/m² (sky luminance where nothing is hit).
    pub luminance_cd_m2: Vec<f32>,
    /// Linear working-space RGB of the luminance (same scale).
    pub rgb: Vec<[f32; 3]>,
    /// Adapter that rendered it.
    pub adapter: String,
    /// Wall time from building the renderer to the read-back images, s.
    pub seconds: f64,
}

/// Renders `view` of `scene` at `width`×`height` with the given lighting variant.
/// Fails with [`GpuError::NoAdapter`] when no GPU adapter exists.
pub fn render_view(
    scene: &scene::Scene,
    view: &scene::View,
    width: u32,
    height: u32,
    shadows: bool,
    variant: Variant,
) -> Result<ViewImages, GpuError> {
    let ctx = GpuContext::new()?;
    let start = Instant::now();
    let input = from_scene(scene);
    if input.profiles.is_empty() {
        // no lamps: a single dark profile keeps the pipeline uniform
        return render_dark(scene, view, width, height, &ctx, start);
    }
    let img = render_input_frame(&ctx, scene, &input, view, width, height, shadows, variant)?;
    Ok(view_images(img, &ctx, start))
}

/// Builds a renderer for `scene` on `ctx` and renders `view` once: the raw 32-bit images
/// (what [`render_view`], the golden-image and the parity tests share).
pub fn render_scene_frame(
    ctx: &GpuContext,
    scene: &scene::Scene,
    view: &scene::View,
    width: u32,
    height: u32,
    shadows: bool,
    variant: Variant,
) -> Result<FrameImages, GpuError> {
    render_input_frame(
        ctx,
        scene,
        &from_scene(scene),
        view,
        width,
        height,
        shadows,
        variant,
    )
}

#[allow(clippy::too_many_arguments)]
fn render_input_frame(
    ctx: &GpuContext,
    scene: &scene::Scene,
    input: &SceneInput,
    view: &scene::View,
    width: u32,
    height: u32,
    shadows: bool,
    variant: Variant,
) -> Result<FrameImages, GpuError> {
    let cfg = RenderConfig {
        width,
        height,
        variant,
        shadows,
        ..Default::default()
    };
    let mut r = Renderer::new(
        ctx,
        cfg,
        &input.triangles,
        &input.materials,
        &input.profiles,
        input.lamps.len(),
    )?;
    r.set_environment(scene.environment);
    r.set_camera(Camera::from_view(view, width, height));
    r.set_lamps(&input.lamps)?;
    r.render_and_read()
}

fn render_dark(
    scene: &scene::Scene,
    view: &scene::View,
    width: u32,
    height: u32,
    ctx: &GpuContext,
    start: Instant,
) -> Result<ViewImages, GpuError> {
    let input = from_scene(scene);
    let dark = photometry::IntensityDistribution::new(
        photometry::PhotometricType::A,
        vec![0.0],
        vec![0.0],
        vec![0.0],
        photometry::Symmetry::None,
    )
    .map_err(|e| GpuError::Config(e.to_string()))?;
    let cfg = RenderConfig {
        width,
        height,
        variant: Variant::Direct,
        shadows: false,
        ..Default::default()
    };
    let mut r = Renderer::new(ctx, cfg, &input.triangles, &input.materials, &[dark], 0)?;
    r.set_environment(scene.environment);
    r.set_camera(Camera::from_view(view, width, height));
    r.set_lamps(&[])?;
    let img = r.render_and_read()?;
    Ok(view_images(img, ctx, start))
}

/// The CLI's images of one read-back frame.
fn view_images(img: FrameImages, ctx: &GpuContext, start: Instant) -> ViewImages {
    ViewImages {
        width: img.width,
        height: img.height,
        illuminance_lx: img.illuminance_lx,
        luminance_cd_m2: img.luminance.iter().map(|p| p[3]).collect(),
        rgb: img.luminance.iter().map(|p| [p[0], p[1], p[2]]).collect(),
        adapter: ctx.adapter_name.clone(),
        seconds: start.elapsed().as_secs_f64(),
    }
}

//! `nightdrive scene check FILE [--json]`: validate a scene file (and everything it includes) and
//! print a summary: objects, lamps with their flux and aim, materials, views.
//!
//! JSON keys (a contract): `name`, `file`, `files`, `triangles`, `objects` [{name, material,
//! triangles, vehicle}], `materials` [{name, kind, reflectance, gloss_f0, gloss_roughness,
//! rl_mcd_m2_lx, ra_cd_lx_m2, luminance_cd_m2}], `vehicles` [{name, position_m, yaw_deg,
//! pitch_deg, roll_deg, dynamic_pitch_deg, lamps}], `lamps` [{name, group, vehicle, file, on,
//! dim, flux_lm, max_cd, position_m (world), aim_yaw_deg, aim_pitch_deg, aim_roll_deg,
//! aim_pitch_percent, axis_heading_deg, axis_elevation_deg (world), color, rgb,
//! mounting_height_m (vehicle lamps: the photometric centre above the vehicle's ground; null for
//! luminaires), cutoff (null: none found, or a luminaire; else {v_deg, inclination_percent,
//! sharpness_g, scan_h_deg}: the horizontal part of the installed cut-off in the vehicle frame),
//! r48_initial_aim (dipped beams only, else null: {height_band, ranges_percent [[upper, lower]],
//! limits_percent [[upper, lower]], inside, source}), lamp_kind (`plain`, `segmented` or
//! `pixel`), segments (a segmented lamp's count, else null), pixels ([width, height] of a pixel
//! lamp, else null)}], `views` [{name, kind, vehicle,
//! projection, vfov_deg | ortho_height_m, image, eye_m}], `warnings` (also a dipped beam whose
//! installed cut-off is outside UN R48's initial aim for its mounting height).

use std::path::PathBuf;
use std::process::ExitCode;

use photometry::adaptive::{AdaptiveModel, AdaptiveState, PixelBase, PixelFilter};
use scene::transform::{euler_from_rotation, percent_from_angle};

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub command: SceneCommand,
}

#[derive(clap::Subcommand)]
pub enum SceneCommand {
    /// Validate a scene file and print a summary (objects, lamps with flux and aim, materials, views)
    Check {
        /// Scene file (.toml)
        file: PathBuf,
        /// Print JSON instead of tables
        #[arg(long)]
        json: bool,
    },
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match args.command {
        SceneCommand::Check { file, json } => check(file, json),
    }
}

fn r3(v: glam::DVec3) -> [f64; 3] {
    [round(v.x, 4), round(v.y, 4), round(v.z, 4)]
}

/// Rounded to `digits` decimals, with −0 printed as 0.
fn round(v: f64, digits: i32) -> f64 {
    let f = 10f64.powi(digits);
    (v * f).round() / f + 0.0
}

/// Degrees of an angle in radians, with −0 printed as 0.
fn deg(rad: f64) -> f64 {
    rad.to_degrees() + 0.0
}

/// One line on an adaptive lamp's model and its current state.
fn describe_adaptive(a: &scene::Adaptive) -> String {
    match (a.sampler.model(), &a.state) {
        (AdaptiveModel::Segmented(segments), AdaptiveState::Levels(levels)) => {
            let full = levels.iter().filter(|l| **l == 1.0).count();
            let off = levels.iter().filter(|l| **l == 0.0).count();
            format!(
                "segmented: {} segments ({full} at level 1, {off} off, {} between)",
                segments.len(),
                levels.len() - full - off
            )
        }
        (AdaptiveModel::Pixel { base, grid }, AdaptiveState::Pixels(pixels)) => {
            let w = &grid.window;
            let clear = pixels.iter().filter(|p| **p == 1.0).count();
            format!(
                "pixel: {} × {} over H {}…{}°, V {}…{}°, {}, base {}; {clear} of {} pixels clear",
                grid.width,
                grid.height,
                w.h_min_deg,
                w.h_max_deg,
                w.v_min_deg,
                w.v_max_deg,
                match grid.filter {
                    PixelFilter::Nearest => "nearest",
                    PixelFilter::Bilinear => "bilinear",
                },
                match base {
                    PixelBase::UniformCd(cd) => format!("uniform {cd} cd"),
                    PixelBase::Distribution(_) => "from a file".to_string(),
                },
                pixels.len()
            )
        }
        (m, _) => format!("{}: state of the other kind", m.kind()),
    }
}

fn check(file: PathBuf, json: bool) -> anyhow::Result<ExitCode> {
    let s = scene::load(&file).map_err(|e| anyhow::anyhow!("{e}"))?;
    let vehicle_name = |v: Option<usize>| v.map(|i| s.vehicles[i].name.clone());
    let installed = analysis::installation::installed_lamps(&s);
    let installed_of = |name: &str| installed.iter().find(|i| i.lamp == name);
    let lamp_rows: Vec<serde_json::Value> = s
        .lamps
        .iter()
        .map(|l| {
            let axis = l.world_axis();
            let inst = installed_of(&l.name);
            let cutoff = inst.and_then(|i| i.cutoff).map(|c| {
                serde_json::json!({
                    "v_deg": round(c.v_deg, 4),
                    "inclination_percent": round(c.inclination_percent, 4),
                    "sharpness_g": round(c.sharpness_g, 4),
                    "scan_h_deg": c.scan_h_deg,
                })
            });
            let r48 = inst.and_then(|i| {
                let r = i.r48.as_ref()?;
                let pairs = |v: &[analysis::installation::InclinationRange]| {
                    v.iter()
                        .map(|x| [x.upper_percent, x.lower_percent])
                        .collect::<Vec<_>>()
                };
                Some(serde_json::json!({
                    "height_band": r.height_band,
                    "ranges_percent": pairs(&r.initial),
                    "limits_percent": pairs(&r.limits),
                    "inside": i.cutoff.is_some() && i.r48_warning().is_none(),
                    "source": analysis::installation::R48_SOURCE,
                }))
            });
            serde_json::json!({
                "mounting_height_m": inst.map(|i| round(i.mounting_height_m, 4)),
                "cutoff": cutoff,
                "r48_initial_aim": r48,
                "name": l.name,
                "group": l.group,
                "vehicle": vehicle_name(l.vehicle),
                "file": l.file.display().to_string(),
                "on": l.on,
                "dim": l.dim,
                // The file's TILT factor at the installed tilt (null without tilt data).
                "tilt_deg": l.tilt.as_ref().map(|_| round(l.tilt_deg(), 4)),
                "tilt_factor": l.tilt.as_ref().map(|_| round(l.tilt_factor(), 6)),
                "flux_lm": l.flux_lm.map(|f| round(f, 2)),
                "max_cd": round(l.distribution.max_candela(), 2),
                "position_m": r3(l.world_position_m()),
                "aim_yaw_deg": round(l.aim().yaw_rad.to_degrees(), 4),
                "aim_pitch_deg": round(l.aim().pitch_rad.to_degrees(), 4),
                "aim_roll_deg": round(l.aim().roll_rad.to_degrees(), 4),
                "aim_pitch_percent": round(percent_from_angle(l.aim().pitch_rad), 4),
                "axis_heading_deg": round(axis.y.atan2(axis.x).to_degrees(), 4),
                "axis_elevation_deg": round(axis.z.clamp(-1.0, 1.0).asin().to_degrees(), 4),
                "color": scene::lamp::describe_color(l.color()),
                "rgb": l.rgb().map(|c| round(c, 4)),
                "lamp_kind": l.adaptive().map_or("plain", |a| a.sampler.model().kind()),
                "segments": l.adaptive().and_then(|a| match a.sampler.model() {
                    AdaptiveModel::Segmented(s) => Some(s.len()),
                    AdaptiveModel::Pixel { .. } => None,
                }),
                "pixels": l.adaptive().and_then(|a| match a.sampler.model() {
                    AdaptiveModel::Pixel { grid, .. } => Some([grid.width, grid.height]),
                    AdaptiveModel::Segmented(_) => None,
                }),
            })
        })
        .collect();
    let materials: Vec<serde_json::Value> = s
        .materials
        .iter()
        .map(|m| {
            serde_json::json!({
                "name": m.name,
                "kind": m.kind.name(),
                "reflectance": m.diffuse_reflectance,
                "gloss_f0": m.gloss_f0,
                "gloss_roughness": m.gloss_roughness,
                "rl_mcd_m2_lx": round(m.retro_rl_cd_m2_lx * 1000.0, 6),
                "ra_cd_lx_m2": m.retro_ra_cd_lx_m2,
                "luminance_cd_m2": m.emitted_luminance_cd_m2,
            })
        })
        .collect();
    let objects: Vec<serde_json::Value> = s
        .meshes
        .iter()
        .map(|m| {
            serde_json::json!({
                "name": m.name,
                "material": s.materials[m.material].name,
                "triangles": m.triangle_count(),
                "vehicle": vehicle_name(m.vehicle),
            })
        })
        .collect();
    let vehicles: Vec<serde_json::Value> = s
        .vehicles
        .iter()
        .map(|v| {
            let e = v.pose.attitude.to_deg();
            serde_json::json!({
                "name": v.name,
                "position_m": r3(v.pose.position_m),
                "yaw_deg": round(e[0], 4),
                "pitch_deg": round(e[1], 4),
                "roll_deg": round(e[2], 4),
                "dynamic_pitch_deg": round(v.pose.dynamic_pitch_rad.to_degrees(), 4),
                "lamps": v.lamps.iter().map(|&l| s.lamps[l].name.clone()).collect::<Vec<_>>(),
            })
        })
        .collect();
    let views: Vec<serde_json::Value> = s
        .views
        .iter()
        .map(|v| {
            let mut o = serde_json::json!({
                "name": v.name,
                "kind": v.kind.name(),
                "vehicle": vehicle_name(v.vehicle),
                "image": v.image_size,
                "eye_m": r3(v.eye_m()),
            });
            match v.projection {
                scene::Projection::Perspective { vertical_fov_rad } => {
                    o["projection"] = "perspective".into();
                    o["vfov_deg"] = round(vertical_fov_rad.to_degrees(), 4).into();
                }
                scene::Projection::Orthographic { height_m } => {
                    o["projection"] = "orthographic".into();
                    o["ortho_height_m"] = height_m.into();
                }
            }
            o
        })
        .collect();
    let mut warnings: Vec<String> = s
        .warnings
        .iter()
        .map(|w| format!("{}: {}", w.at, w.message))
        .collect();
    warnings.extend(installed.iter().filter_map(|i| i.r48_warning()));
    warnings.extend(
        installed
            .iter()
            .filter(|i| i.r48.is_some() && i.cutoff.is_none())
            .map(|i| {
                format!(
                    "lamp `{}`: a dipped beam without a cut-off the vertical scan can find; \
                     its aim cannot be checked against UN R48",
                    i.lamp
                )
            }),
    );
    if json {
        let v = serde_json::json!({
            "name": s.name,
            "file": file.display().to_string(),
            "files": s.files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
            "triangles": s.triangle_count(),
            "objects": objects,
            "materials": materials,
            "vehicles": vehicles,
            "lamps": lamp_rows,
            "views": views,
            "warnings": warnings,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!("scene {} ({}): OK", s.name, file.display());
    if !s.description.is_empty() {
        println!("  {}", s.description);
    }
    println!(
        "  {} files, {} objects, {} triangles",
        s.files.len(),
        s.meshes.len(),
        s.triangle_count()
    );
    println!("\nobjects:");
    for m in &s.meshes {
        let veh = m
            .vehicle
            .map(|v| format!("  [on {}]", s.vehicles[v].name))
            .unwrap_or_default();
        println!(
            "  {:36} {:>7} tri  {}{}",
            m.name,
            m.triangle_count(),
            s.materials[m.material].name,
            veh
        );
    }
    println!("\nvehicles:");
    if s.vehicles.is_empty() {
        println!("  (none)");
    }
    for v in &s.vehicles {
        let [y, p, r] = v.pose.attitude.to_deg();
        let p0 = v.pose.position_m;
        println!(
            "  {:16} at ({:.2}, {:.2}, {:.2}) m  yaw {:.2}°  pitch {:.2}°  roll {:.2}°  dynamic pitch {:.2}°  {} lamps",
            v.name,
            p0.x,
            p0.y,
            p0.z,
            y,
            p,
            r,
            v.pose.dynamic_pitch_rad.to_degrees(),
            v.lamps.len()
        );
    }
    println!("\nlamps:");
    for l in &s.lamps {
        let p = l.world_position_m();
        let a = l.world_axis();
        // World attitude of the lamp frame, for the summary (yaw, pitch, roll of world_from_lamp).
        let w = euler_from_rotation(&glam::DMat3::from_mat4(l.world_from_lamp())).to_deg();
        println!(
            "  {:26} {:>4} dim {:.2}  {:>8.1} lm  max {:>8.0} cd  at ({:.2}, {:.2}, {:.2}) m",
            l.name,
            if l.on { "on" } else { "off" },
            l.dim,
            l.flux_lm.unwrap_or(f64::NAN),
            l.distribution.max_candela(),
            p.x,
            p.y,
            p.z
        );
        println!(
            "  {:26} aim yaw {:+.3}° pitch {:+.3}° ({:+.2} %) roll {:+.3}°; world axis heading {:.3}° elevation {:+.3}° (world yaw/pitch/roll {:.3}/{:.3}/{:.3}°); {}; {}",
            "",
            deg(l.aim().yaw_rad),
            deg(l.aim().pitch_rad),
            percent_from_angle(l.aim().pitch_rad) + 0.0,
            deg(l.aim().roll_rad),
            a.y.atan2(a.x).to_degrees(),
            a.z.clamp(-1.0, 1.0).asin().to_degrees(),
            w[0] + 0.0,
            w[1] + 0.0,
            w[2] + 0.0,
            scene::lamp::describe_color(l.color()),
            l.file.display()
        );
        if let Some(i) = installed_of(&l.name) {
            let mut line = format!("mounted {:.2} m high", i.mounting_height_m);
            match &i.cutoff {
                Some(c) => {
                    line += &format!(
                        "; installed cut-off {:+.2} % (V {:+.3}°, G {:.2}, scan at {:.1}°{})",
                        c.inclination_percent + 0.0,
                        c.v_deg,
                        c.sharpness_g,
                        c.scan_h_deg.abs(),
                        if c.scan_h_deg < 0.0 { "L" } else { "R" }
                    );
                    if let Some(r) = &i.r48 {
                        line += &format!(
                            "; UN R48 initial aim ({}): {}: {}",
                            r.height_band,
                            r.describe_initial(),
                            if i.r48_warning().is_none() {
                                "inside"
                            } else {
                                "OUTSIDE"
                            }
                        );
                    }
                }
                None => line += "; no cut-off",
            }
            println!("  {:26} {line}", "");
        }
        if let Some(a) = l.adaptive() {
            println!("  {:26} {}", "", describe_adaptive(a));
        }
        if let Some(t) = &l.tilt {
            println!(
                "  {:26} TILT: installed tilt {:.3}° → factor {:.4} ({}, {} angles {}…{}°)",
                "",
                l.tilt_deg(),
                l.tilt_factor(),
                t.geometry.describe(),
                t.angles_deg().len(),
                t.angles_deg()[0],
                t.angles_deg()[t.angles_deg().len() - 1]
            );
        }
    }
    println!("\nmaterials:");
    for m in &s.materials {
        let mut extra = String::new();
        if m.gloss_f0 > 0.0 {
            extra += &format!("  gloss F0 {} a {}", m.gloss_f0, m.gloss_roughness);
        }
        if m.retro_rl_cd_m2_lx > 0.0 {
            extra += &format!(
                "  R_L {} mcd·m⁻²·lx⁻¹",
                round(m.retro_rl_cd_m2_lx * 1000.0, 3)
            );
        }
        if m.retro_ra_cd_lx_m2 > 0.0 {
            extra += &format!("  R_A {} cd·lx⁻¹·m⁻²", m.retro_ra_cd_lx_m2);
        }
        if m.emitted_luminance_cd_m2 > 0.0 {
            extra += &format!("  emits {} cd/m²", m.emitted_luminance_cd_m2);
        }
        if let Some(lens) = m.lens {
            extra += &format!(
                "  lens of {} ({} m²: its intensity toward the eye / projected area)",
                s.lamps.get(lens.lamp).map_or("?", |l| l.name.as_str()),
                lens.area_m2
            );
        }
        println!(
            "  {:24} {:9} ρ {:.3}{}",
            m.name,
            m.kind.name(),
            m.diffuse_reflectance,
            extra
        );
    }
    println!("\nviews:");
    for v in &s.views {
        let proj = match v.projection {
            scene::Projection::Perspective { vertical_fov_rad } => {
                format!("vfov {:.1}°", vertical_fov_rad.to_degrees())
            }
            scene::Projection::Orthographic { height_m } => format!("ortho {height_m} m"),
        };
        let e = v.eye_m();
        println!(
            "  {:18} {:10} {:12} {}×{}  eye ({:.2}, {:.2}, {:.2}) m",
            v.name,
            v.kind.name(),
            proj,
            v.image_size[0],
            v.image_size[1],
            e.x,
            e.y,
            e.z
        );
    }
    if !warnings.is_empty() {
        println!("\nwarnings:");
        for w in &warnings {
            println!("  {w}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

//! The egui side panel (lamps, lighting, display, timing, lux meter) and the image with its
//! click-to-measure.

use egui::{Color32, Ui};
use render_gpu::Variant;

use crate::engine::{CameraMode, DisplayControls, Engine, ShowMode};

/// What the panel asks the window to do after the frame.
#[derive(Default)]
pub struct Actions {
    /// Variant, shadows: the renderer must be rebuilt.
    pub rebuild: bool,
    pub screenshot: bool,
}

/// Legend texture and the controls it was drawn for.
pub type LegendCache = Option<(egui::TextureHandle, DisplayControls)>;

pub fn ui(
    ui: &mut Ui,
    e: &mut Engine,
    legend: &mut LegendCache,
    image_id: egui::TextureId,
    fps: f64,
    message: Option<&str>,
    actions: &mut Actions,
) {
    egui::Panel::right("controls")
        .default_size(340.0)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| side(ui, e, legend, fps, message, actions));
        });
    egui::CentralPanel::default().show(ui, |ui| image(ui, e, image_id));
}

fn side(
    ui: &mut Ui,
    e: &mut Engine,
    legend: &mut LegendCache,
    fps: f64,
    message: Option<&str>,
    actions: &mut Actions,
) {
    ui.heading(&e.scene().name);
    ui.label(format!("GPU: {}", e.adapter_name));
    if let Some(m) = message {
        ui.label(m);
    }
    if let Some(m) = &e.reload_message {
        let c = if e.reload_error {
            Color32::LIGHT_RED
        } else {
            Color32::LIGHT_GREEN
        };
        ui.colored_label(c, m);
    }
    // The glare-free high beam (key B) and what it dims.
    ui.label(format!(
        "ADB (B): {}",
        if e.adb_on() { "on" } else { "off" }
    ));
    if let Some(m) = &e.adb_message {
        ui.colored_label(Color32::LIGHT_RED, m);
    }
    for (lamp, regions) in e.adb_regions() {
        let r: Vec<String> = regions
            .iter()
            .map(|b| format!("H {:.1}…{:.1}°, V {:.1}…{:.1}°", b[0], b[1], b[2], b[3]))
            .collect();
        ui.label(format!(
            "{lamp}: {}",
            if r.is_empty() {
                "nothing dimmed".to_string()
            } else {
                format!("dims {}", r.join("; "))
            }
        ));
    }
    ui.separator();
    // Timing.
    ui.label(format!(
        "{fps:.1} frames/s · render + readback {:.1} ms (CPU wall)",
        e.cpu_frame_ms
    ));
    match e.gpu_passes {
        Some(p) => ui.label(format!(
            "GPU: shadows {:.2} ms · G-buffer {:.2} ms · lighting {:.2} ms",
            p.shadows_ms, p.gbuffer_ms, p.lighting_ms
        )),
        None => ui.label("GPU pass times: adapter has no timestamp queries"),
    };
    if ui.button("Screenshot (F12)").clicked() {
        actions.screenshot = true;
    }
    ui.separator();
    // Driving and view.
    ui.horizontal(|ui| {
        ui.label("View:");
        for (i, m) in CameraMode::ALL.into_iter().enumerate() {
            ui.selectable_value(&mut e.mode, m, format!("{} {}", i + 1, m.name()));
        }
    });
    ui.horizontal(|ui| {
        ui.checkbox(&mut e.drive.auto, "auto (Space): follow road at");
        let mut kmh = e.drive.set_speed_mps * 3.6;
        if ui
            .add(
                egui::DragValue::new(&mut kmh)
                    .range(0.0..=180.0)
                    .suffix(" km/h"),
            )
            .changed()
        {
            e.drive.set_speed_mps = kmh / 3.6;
        }
    });
    ui.label(format!(
        "speed {:.1} km/h · accel {:+.2} m/s² · pitch {:+.3}° (nose down +) · station {:.1} m",
        e.drive.speed_mps * 3.6,
        e.drive.accel_mps2,
        e.drive.pitch_rad.to_degrees(),
        e.drive.station_m
    ));
    ui.small(
        "W/S or ↑/↓ throttle/brake · A/D or ←/→ steer · 1–5 views · free fly: WASD QE, arrows turn",
    );
    ui.separator();
    // Lighting variant.
    ui.horizontal(|ui| {
        ui.label("Lighting:");
        for v in Variant::ALL {
            if ui.selectable_value(&mut e.variant, v, v.name()).changed() {
                actions.rebuild = true;
            }
        }
        if ui.checkbox(&mut e.shadows, "shadows").changed() {
            actions.rebuild = true;
        }
    });
    ui.separator();
    display(ui, e, legend);
    ui.separator();
    meter(ui, e);
    ui.separator();
    lamps(ui, e);
}

fn display(ui: &mut Ui, e: &mut Engine, legend: &mut LegendCache) {
    let d = &mut e.display;
    ui.horizontal(|ui| {
        ui.label("Show:");
        ui.selectable_value(&mut d.show, ShowMode::Mapped, "display");
        ui.selectable_value(&mut d.show, ShowMode::FalseLuminance, "false L");
        ui.selectable_value(&mut d.show, ShowMode::FalseIlluminance, "false E");
    });
    match d.show {
        ShowMode::Mapped => {
            ui.horizontal(|ui| {
                ui.checkbox(&mut d.use_ev, "EV");
                if d.use_ev {
                    ui.add(egui::Slider::new(&mut d.ev, -12.0..=6.0).text("EV (ISO 100)"));
                } else {
                    ui.checkbox(&mut d.log, "log");
                }
            });
            if !d.use_ev {
                range(ui, &mut d.range_cd_m2, "cd/m²");
            }
            ui.horizontal(|ui| {
                ui.label("Tone:");
                ui.selectable_value(&mut d.tone, 0, "clip");
                ui.selectable_value(&mut d.tone, 1, "Reinhard");
                ui.selectable_value(&mut d.tone, 2, "ACES");
                if d.tone != 0 {
                    ui.add(
                        egui::DragValue::new(&mut d.white)
                            .range(1.0..=100.0)
                            .prefix("white "),
                    );
                }
            });
            egui::ComboBox::from_label("colour profile")
                .selected_text(d.profile.clone())
                .show_ui(ui, |ui| {
                    for p in ["srgb", "rec709", "display-p3", "rec2020", "adobe-rgb"] {
                        ui.selectable_value(&mut d.profile, p.to_string(), p);
                    }
                });
        }
        _ => {
            let unit = if d.show == ShowMode::FalseIlluminance {
                "lx"
            } else {
                "cd/m²"
            };
            range(ui, &mut d.false_range, unit);
            ui.horizontal(|ui| {
                ui.checkbox(&mut d.false_log, "log");
                ui.checkbox(&mut d.turbo, "turbo (else viridis)");
            });
            // Legend from colorimetry (same scale as the shader).
            let stale = legend.as_ref().is_none_or(|(_, c)| c != d);
            if stale {
                *legend = d
                    .false_color()
                    .ok()
                    .and_then(|fc| fc.legend(320, 56).ok())
                    .map(|l| {
                        let img = egui::ColorImage::from_rgb(
                            [l.image.width as usize, l.image.height as usize],
                            &l.image.data,
                        );
                        (
                            ui.ctx().load_texture("legend", img, Default::default()),
                            d.clone(),
                        )
                    });
            }
            if let Some((tex, _)) = legend {
                ui.image((tex.id(), tex.size_vec2()));
            }
        }
    }
    if let Some(err) = &e.display_error {
        ui.colored_label(Color32::LIGHT_RED, err);
    }
}

fn range(ui: &mut Ui, r: &mut [f64; 2], unit: &str) {
    ui.horizontal(|ui| {
        ui.label("range");
        ui.add(
            egui::DragValue::new(&mut r[0])
                .speed(0.01)
                .range(1e-6..=1e6),
        );
        ui.label("…");
        ui.add(egui::DragValue::new(&mut r[1]).speed(0.1).range(1e-6..=1e6));
        ui.label(unit);
    });
}

fn meter(ui: &mut Ui, e: &mut Engine) {
    ui.label("Lux meter: click the image (32-bit targets, not the display)");
    let Some(m) = &e.meter else {
        return;
    };
    ui.label(format!(
        "pixel ({}, {}): E = {:.4} lx · L = {:.4} cd/m²",
        m.pixel[0], m.pixel[1], m.illuminance_lx, m.luminance_cd_m2
    ));
    match m.point_m {
        Some(p) => {
            ui.label(format!("point ({:.2}, {:.2}, {:.2}) m", p.x, p.y, p.z));
            egui::Grid::new("meter-hv").striped(true).show(ui, |ui| {
                ui.label("lamp");
                ui.label("H °");
                ui.label("V °");
                ui.label("r m");
                ui.end_row();
                for (name, hv, r) in &m.lamps {
                    ui.label(name);
                    ui.label(format!("{:+.2}", hv[0]));
                    ui.label(format!("{:+.2}", hv[1]));
                    ui.label(format!("{r:.1}"));
                    ui.end_row();
                }
            });
        }
        None => {
            ui.label("sky (no surface)");
        }
    }
    if ui.button("clear meter").clicked() {
        e.set_meter(None);
    }
}

fn lamps(ui: &mut Ui, e: &mut Engine) {
    ui.label(format!("Lamps ({})", e.scene().lamps.len()));
    for i in 0..e.scene().lamps.len() {
        let name = e.scene().lamps[i].name.clone();
        egui::CollapsingHeader::new(&name)
            .id_salt(("lamp", i))
            .show(ui, |ui| {
                let l = &e.scene().lamps[i];
                let (mut on, mut dim) = (l.on, l.dim);
                ui.horizontal(|ui| {
                    ui.checkbox(&mut on, "on");
                    ui.add(egui::Slider::new(&mut dim, 0.0..=1.0).text("dim"));
                });
                ui.small(l.file.display().to_string());
                let [mut yaw, mut pitch, mut roll] = l.aim().to_deg();
                let before = [yaw, pitch, roll];
                ui.add(egui::Slider::new(&mut yaw, -10.0..=10.0).text("yaw ° (left +)"));
                ui.add(egui::Slider::new(&mut pitch, -5.0..=5.0).text("pitch ° (down +)"));
                // Percent as in aiming: 1 % = 1 cm drop per metre (tan θ · 100).
                let mut pct = pitch.to_radians().tan() * 100.0;
                if ui
                    .add(egui::Slider::new(&mut pct, -8.0..=8.0).text("pitch % (down +)"))
                    .changed()
                {
                    pitch = (pct / 100.0).atan().to_degrees();
                }
                ui.add(egui::Slider::new(&mut roll, -10.0..=10.0).text("roll °"));
                let mut k = match l.color() {
                    scene::LampColor::Blackbody { kelvin }
                    | scene::LampColor::Daylight { kelvin } => *kelvin,
                    _ => 0.0,
                };
                ui.label(scene::lamp::describe_color(l.color()));
                let changed_k = ui
                    .add(egui::Slider::new(&mut k, 1500.0..=10000.0).text("CCT K (blackbody)"))
                    .changed();
                let l = &e.scene().lamps[i];
                if (on, dim) != (l.on, l.dim) {
                    e.set_lamp_on(i, on);
                    e.set_lamp_dim(i, dim);
                }
                if [yaw, pitch, roll] != before {
                    e.set_lamp_aim(i, scene::Euler::from_deg(yaw, pitch, roll));
                }
                if changed_k {
                    e.set_lamp_cct(i, k);
                }
            });
    }
}

/// The rendered image, scaled to fit with its aspect; a click puts the lux meter there.
fn image(ui: &mut Ui, e: &mut Engine, id: egui::TextureId) {
    let [w, h] = e.size();
    let avail = ui.available_size();
    let s = (avail.x / w as f32).min(avail.y / h as f32).max(0.01);
    let size = egui::vec2(w as f32 * s, h as f32 * s);
    let resp = ui.add(egui::Image::new((id, size)).sense(egui::Sense::click()));
    if resp.clicked()
        && let Some(p) = resp.interact_pointer_pos()
    {
        let local = (p - resp.rect.min) / s;
        let px = [
            local.x.floor().clamp(0.0, (w - 1) as f32) as u32,
            local.y.floor().clamp(0.0, (h - 1) as f32) as u32,
        ];
        e.set_meter(Some(px));
    }
    if let Some(m) = &e.meter {
        let c = resp.rect.min
            + egui::vec2((m.pixel[0] as f32 + 0.5) * s, (m.pixel[1] as f32 + 0.5) * s);
        let st = egui::Stroke::new(1.5, Color32::YELLOW);
        ui.painter()
            .line_segment([c - egui::vec2(8.0, 0.0), c + egui::vec2(8.0, 0.0)], st);
        ui.painter()
            .line_segment([c - egui::vec2(0.0, 8.0), c + egui::vec2(0.0, 8.0)], st);
        ui.painter().text(
            c + egui::vec2(10.0, 10.0),
            egui::Align2::LEFT_TOP,
            format!("{:.2} lx\n{:.3} cd/m²", m.illuminance_lx, m.luminance_cd_m2),
            egui::FontId::monospace(13.0),
            Color32::YELLOW,
        );
    }
}

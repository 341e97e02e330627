//! Lamps of a scene file: photometry files (loaded once each), twins, aim, colour.

use super::*;

/// Largest |cutoff_percent| (%): the scan that finds the cut-off looks ±5° about H-H.
const MAX_CUTOFF_PERCENT: f64 = 5.0;

impl Builder {
    pub(super) fn distribution(
        &mut self,
        si: usize,
        file: &Spanned<String>,
    ) -> R<(PathBuf, LoadedLamp)> {
        let path = self.path_of(si, file.get_ref());
        let at = self.loc(si, file.span().start, "file");
        if adaptive::is_module_path(&path) {
            return Ok((path.clone(), self.adaptive_module(at, &path)?));
        }
        Ok((path.clone(), self.photometry_file(at, &path)?))
    }

    /// The photometry file at `path` (named at `at`), read once per scene.
    pub(super) fn photometry_file(&mut self, at: Location, path: &Path) -> R<LoadedLamp> {
        if let Some(d) = self.lamp_cache.get(path) {
            return Ok(d.clone());
        }
        let path = path.to_path_buf();
        let lf = photometry::load_file(&path).map_err(|source| SceneError::Lamp {
            at: at.clone(),
            file: path.clone(),
            source,
        })?;
        for w in &lf.warnings {
            self.warn(at.clone(), format!("{}: {w:?}", path.display()));
        }
        let d = LoadedLamp {
            distribution: Arc::new(lf.distribution),
            tilt: lf.tilt.map(Arc::new),
            adaptive: None,
        };
        self.lamp_cache.insert(path.clone(), d.clone());
        self.scene.files.push(path);
        Ok(d)
    }

    /// Builds one lamp, or two for a pair; appends them to `scene.lamps` (and to the vehicle).
    pub(super) fn build_lamps(
        &mut self,
        si: usize,
        def: &LampDef,
        vehicle: Option<usize>,
        parent_key: &str,
    ) -> R<()> {
        let name = def.name.get_ref().clone();
        let at = def.name.span().start;
        let key = format!("{parent_key}: lamp `{name}`");
        let yaw = match (def.yaw_deg, &def.yaw_percent) {
            (Some(_), Some(p)) => {
                return self.invalid(
                    si,
                    p.span().start,
                    &key,
                    "give yaw_deg or yaw_percent, not both",
                );
            }
            (Some(d), None) => d.to_radians(),
            (None, Some(p)) => angle_from_percent(*p.get_ref()),
            (None, None) => 0.0,
        };
        if let Some(c) = &def.cutoff_percent {
            if def.pitch_deg.is_some() || def.pitch_percent.is_some() {
                return self.invalid(
                    si,
                    c.span().start,
                    &key,
                    "give the aim as cutoff_percent or as pitch_deg / pitch_percent, not both",
                );
            }
            let p = *c.get_ref();
            if !(-MAX_CUTOFF_PERCENT..=MAX_CUTOFF_PERCENT).contains(&p) {
                return self.invalid(
                    si,
                    c.span().start,
                    &key,
                    format!(
                        "cutoff_percent must be within −{MAX_CUTOFF_PERCENT}…{MAX_CUTOFF_PERCENT} %, got {p}"
                    ),
                );
            }
        }
        let pitch = match (def.pitch_deg, &def.pitch_percent) {
            (Some(_), Some(p)) => {
                return self.invalid(
                    si,
                    p.span().start,
                    &key,
                    "give pitch_deg or pitch_percent, not both",
                );
            }
            (Some(d), None) => d.to_radians(),
            (None, Some(p)) => angle_from_percent(*p.get_ref()),
            (None, None) => 0.0,
        };
        let aim = Euler::new(yaw, pitch, def.roll_deg.unwrap_or(0.0).to_radians());
        let pos = DVec3::from_array(def.position_m);
        if pos
            .to_array()
            .iter()
            .chain([aim.yaw_rad, aim.pitch_rad, aim.roll_rad].iter())
            .any(|v| !v.is_finite())
        {
            return self.invalid(si, at, &key, "position and aim must be finite");
        }
        let dim = def.dim.unwrap_or(1.0);
        if !(dim >= 0.0 && dim.is_finite()) {
            return self.invalid(si, at, &key, format!("dim must be ≥ 0, got {dim}"));
        }
        let color = match &def.color {
            None => LampColor::default(),
            Some(c) => self.color(si, c)?,
        };
        let mut frame = PhotometricFrame::default();
        if let Some(p) = &def.photometric {
            frame.mirror_h = p.mirror_h;
            frame.mapping = p.mapping.unwrap_or_default();
            if let Some(r) = p.rotate_deg {
                frame.rotation = Euler::from_deg(r[0], r[1], r[2]);
            }
        }
        let group = def.group.clone().unwrap_or_else(|| name.clone());
        let prefix = match vehicle {
            Some(v) => format!("{}/", self.scene.vehicles[v].name),
            None => String::new(),
        };
        let mut instances = Vec::new();
        if def.pair {
            if pos.y == 0.0 {
                return self.invalid(
                    si,
                    at,
                    &key,
                    "a pair needs a lamp off the centre line (position_m y ≠ 0)",
                );
            }
            let (this_side, twin_side) = if pos.y > 0.0 {
                ("left", "right")
            } else {
                ("right", "left")
            };
            let file = &def.file;
            instances.push((
                format!("{prefix}{name}-{this_side}"),
                file.clone(),
                pos,
                aim,
                frame,
            ));
            let twin_file = def.pair_file.clone().unwrap_or_else(|| file.clone());
            let mut twin_frame = frame;
            if def.pair_mirror_h {
                twin_frame.mirror_h = !twin_frame.mirror_h;
            }
            // Mirror in the vehicle's x-z plane: y → −y, yaw → −yaw, roll → −roll.
            let twin_aim = Euler::new(-aim.yaw_rad, aim.pitch_rad, -aim.roll_rad);
            instances.push((
                format!("{prefix}{name}-{twin_side}"),
                twin_file,
                DVec3::new(pos.x, -pos.y, pos.z),
                twin_aim,
                twin_frame,
            ));
        } else {
            instances.push((format!("{prefix}{name}"), def.file.clone(), pos, aim, frame));
        }
        for (full, file, pos, aim, frame) in instances {
            if self.scene.lamps.iter().any(|l| l.name == full) {
                return self.invalid(si, at, &key, format!("lamp `{full}` is defined twice"));
            }
            if self.scene.lamps.len() as u64 >= self.limits.max_lamps {
                let message = over_budget(
                    "lamps",
                    (self.scene.lamps.len() + 1) as f64,
                    "max_lamps",
                    self.limits.max_lamps,
                );
                return self.invalid(si, at, &key, message);
            }
            let (path, loaded) = self.distribution(si, &file)?;
            let world_from_parent = vehicle.map_or(DMat4::IDENTITY, |v| {
                self.scene.vehicles[v].world_from_vehicle
            });
            let aim = match &def.cutoff_percent {
                None => aim,
                Some(c) => {
                    let target_v_deg = angle_from_percent(*c.get_ref()).to_degrees();
                    let sampler = loaded.distribution.sampler();
                    match crate::cutoff::pitch_for_cutoff(
                        &sampler,
                        &frame,
                        aim.yaw_rad,
                        aim.roll_rad,
                        target_v_deg,
                    ) {
                        Some((pitch_rad, _)) => Euler::new(aim.yaw_rad, pitch_rad, aim.roll_rad),
                        None => {
                            return self.invalid(
                                si,
                                c.span().start,
                                &key,
                                format!(
                                    "lamp `{full}` cannot be aimed by its cut-off: {} has none \
                                     (no vertical scan 2.5° left or right of V-V finds a drop with \
                                     sharpness G ≥ {}); give pitch_deg or pitch_percent instead",
                                    path.display(),
                                    crate::cutoff::MIN_CUTOFF_G
                                ),
                            );
                        }
                    }
                }
            };
            let mut lamp = LampInstance::new(
                &full,
                loaded.distribution,
                pos,
                aim,
                frame,
                vehicle,
                &world_from_parent,
            )
            .with_tilt(loaded.tilt, &world_from_parent);
            if let Some(module) = &loaded.adaptive {
                lamp = self.make_adaptive(si, at, &key, lamp, module)?;
            }
            lamp.group = group.clone();
            lamp.file = path;
            lamp.set_color(color.clone());
            lamp.dim = dim;
            lamp.on = def.on.unwrap_or(true);
            self.scene.lamps.push(lamp);
        }
        Ok(())
    }

    pub(super) fn color(&self, si: usize, c: &Spanned<ColorDef>) -> R<LampColor> {
        let at = c.span().start;
        let d = c.get_ref();
        let given = [
            d.blackbody_k.is_some(),
            d.daylight_k.is_some(),
            d.xy.is_some(),
            d.spectrum.is_some() || d.spectrum_nm.is_some(),
        ];
        if given.iter().filter(|g| **g).count() != 1 {
            return self.invalid(
                si,
                at,
                "color",
                "give exactly one of blackbody_k, daylight_k, xy, or spectrum_nm + spectrum",
            );
        }
        let color = if let Some(k) = d.blackbody_k {
            if !(1000.0..=25000.0).contains(&k) {
                return self.invalid(
                    si,
                    at,
                    "color.blackbody_k",
                    format!("blackbody temperature must be within 1000…25000 K, got {k}"),
                );
            }
            LampColor::Blackbody { kelvin: k }
        } else if let Some(k) = d.daylight_k {
            LampColor::Daylight { kelvin: k }
        } else if let Some([x, y]) = d.xy {
            LampColor::Xy { x, y }
        } else {
            let (Some(nm), Some(v)) = (&d.spectrum_nm, &d.spectrum) else {
                return self.invalid(
                    si,
                    at,
                    "color",
                    "a spectrum needs both spectrum_nm and spectrum",
                );
            };
            match colorimetry::SampledSpectrum::new(nm.clone(), v.clone()) {
                Ok(s) => LampColor::Spectrum(s),
                Err(e) => return self.invalid(si, at, "color.spectrum", e.to_string()),
            }
        };
        if let Err(e) = color.validate() {
            return self.invalid(si, at, "color", e.to_string());
        }
        Ok(color)
    }
}

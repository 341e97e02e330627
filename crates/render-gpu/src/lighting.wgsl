// Lighting pass (full-screen triangle over the G-buffer).
//
// Per pixel and lamp: v = p − lamp (world), r = |v|, d = lamp_from_world · v/r,
//   E_i = scale · I(d) · cos α / r²,   cos α = max(0, n · (−v/r)),
// times the lamp cluster's shadow-map visibility. E = Σ E_i (lux) goes to target 0; the luminance
// L = Σ rgb_i · E_i · f(material, lamp, eye) (cd/m², linear RGB; 4th channel the photopic L of
// scene::material, which the luminance-normalised colours keep) to target 1; the display
// mapping of L (or E for false colour) to target 2. The CPU twin is render-cpu, and the parity
// tests hold the two together.
//
// The intensity lookup I(d) is chosen by the pipeline constant VARIANT (lamp_lookup.wgsl):
//   0 = direct, 1 = map2d, 2 = volume3d; an adaptive lamp's mask multiplies it (mask.wgsl). Records and bindings are generated (records.rs,
// lighting.rs); the lamps are a uniform array when they fit, else a storage array.

override VARIANT: u32 = 0u;
// Specialisation constants (lighting.rs `FixedSpecialisation`, `DisplayKey`): every choice that
// is the same for all pixels of a frame is a pipeline constant, so the compiler removes the
// branches not taken. (A software rasteriser runs both sides of every branch, uniform or not.)
override SHADOWS: bool = true;
// lamps per shadow lookup (1, 2, 4, 8; shadow.rs `lamp_group`)
override LAMP_GROUP: u32 = 1u;
// 0 display mapping of L, 1 false colour of L (photopic Y), 2 false colour of E
override DISPLAY_MODE: u32 = 0u;
// the display mapping's modes (colorimetry DisplayParamsGpu::modes): norm, tone curve, transfer
override DISP_NORM: u32 = 1u;
override DISP_TONE: u32 = 0u;
override DISP_TRANSFER: u32 = 1u;
// false colour (FalseColorParamsGpu::modes): scale (0 linear, 1 log), colour map
override FC_SCALE: u32 = 1u;
override FC_MAP: u32 = 0u;

// Inverse of gbuffer.wgsl's octahedral normal encoding.
fn oct_decode(e: vec2<f32>) -> vec3<f32> {
    var v = vec3<f32>(e.x, e.y, 1.0 - abs(e.x) - abs(e.y));
    let t = max(-v.z, 0.0);
    v.x = v.x + select(t, -t, v.x >= 0.0);
    v.y = v.y + select(t, -t, v.y >= 0.0);
    return normalize(v);
}

fn display_map(l_rgb: vec3<f32>, l_y: f32, e_lx: f32) -> vec4<f32> {
    // the modes come from the specialisation constants (equal to the uniform's by construction)
    var c: vec3<f32>;
    if (DISPLAY_MODE == 0u) {
        var d = frame.disp;
        d.modes = vec4<u32>(DISP_NORM, DISP_TONE, DISP_TRANSFER, 0u);
        c = nd_display_map(l_rgb, d);
    } else {
        var f = frame.fc;
        f.modes = vec4<u32>(FC_SCALE, FC_MAP, 0u, 0u);
        c = nd_false_color(select(e_lx, l_y, DISPLAY_MODE == 1u), f);
    }
    return vec4<f32>(c, 1.0);
}

struct FsOut {
    @location(0) illuminance: f32,
    @location(1) luminance: vec4<f32>,
    @location(2) display: vec4<f32>,
}

// The full-screen triangle `vs_fullscreen` (fullscreen.wgsl): its depth tests split it into
// surface pixels (fs_lighting, depth 1 > stored) and background pixels (fs_background).

fn background() -> FsOut {
    var o: FsOut;
    o.illuminance = 0.0;
    let sky = vec3<f32>(frame.sky_luminance_cd_m2);
    o.luminance = vec4<f32>(sky, frame.sky_luminance_cd_m2);
    o.display = display_map(sky, frame.sky_luminance_cd_m2, 0.0);
    return o;
}

// Pixels where the G-buffer holds no surface: the sky's luminance, no illuminance.
@fragment
fn fs_background() -> FsOut {
    return background();
}

@fragment
fn fs_lighting(@builtin(position) frag: vec4<f32>) -> FsOut {
    let px = vec2<i32>(frag.xy);
    let gp = textureLoad(g_position, px, 0);
    if (gp.w < 0.5) {
        return background(); // not reached where the depth test split the screen
    }
    var o: FsOut;
    let gn = textureLoad(g_normal, px, 0);
    let p = gp.xyz;
    let n = oct_decode(gn.xy); // shading normal, eye side
    let gnorm = oct_decode(gn.zw); // geometric normal, eye side
    let mat = materials[u32(gp.w) - 1u];
    var to_eye = frame.eye_world.xyz; // orthographic: the direction toward the eye
    if (frame.eye_world.w == 1.0) {
        to_eye = normalize(frame.eye_world.xyz - p);
    }
    var e_sum = 0.0;
    var l_sum = vec3<f32>(0.0);
    var l_y = 0.0; // photopic luminance of the model (lamp rgb and tint are luminance-normalised)
    // The lit lamps, cluster by cluster (shadow.rs `cluster_lamps`), in groups of LAMP_GROUP
    // consecutive lamps of one cluster (`lamp_group`): one shadow lookup per group, at its first
    // lamp, whose distance sets the normal offset. The inner loop's count is a constant.
    let count = frame.lit_lamps;
    for (var g = 0u; g < count; g = g + LAMP_GROUP) {
        let head = lamps[g];
        let vis = visibility(head, p, gnorm, length(p - head.position_m));
        for (var k = 0u; k < LAMP_GROUP; k = k + 1u) {
            let lamp = lamps[g + k];
            let v = p - lamp.position_m;
            let r2 = dot(v, v);
            let inv_r = inverseSqrt(r2);
            let r = r2 * inv_r;
            let to_lamp = -v * inv_r;
            let cos_a = dot(n, to_lamp);
            // light from behind the shading normal or behind the visible face cannot reach it
            if (cos_a <= 0.0 || dot(gnorm, to_lamp) <= 0.0) {
                continue;
            }
            // lamp-frame direction, not normalised: every lookup below is scale-invariant (atan2 only)
            let d = (lamp.lamp_from_world * vec4<f32>(v, 0.0)).xyz;
            // automotive H-V angles (degrees): the maps' parameter and the masks' (mask.wgsl)
            var hv = vec2<f32>(0.0);
            if (VARIANT != 0u || MASK_KINDS != 0u) {
                hv = map_hv_from_dir(d);
            }
            var e1: f32; // I / r², lux at normal incidence
            if (VARIANT == 0u) {
                e1 = intensity_direct(lamp.profile, d) / r2;
            } else if (VARIANT == 1u) {
                e1 = intensity_map2d(lamp.profile, map_st_from_hv(hv)) / r2;
            } else {
                e1 = e_over_volume(lamp.volume_first_slice, map_st_from_hv(hv), r);
            }
            // an adaptive lamp: its profile times its mask's transmission
            if (MASK_KINDS != 0u && lamp.mask_kind != MASK_NONE) {
                e1 = e1 * mask_transmission(lamp, hv);
            }
            if (e1 <= 0.0) {
                continue;
            }
            let e_perp = e1 * vis; // E⊥ = I/r² · visibility (lx)
            e_sum = e_sum + e_perp * cos_a * lamp.scale;
            let l_i = e_perp * luminance_per_perp_lx(mat, n, to_lamp, to_eye);
            l_sum = l_sum + lamp.rgb_scaled * l_i;
            l_y = l_y + lamp.scale * l_i;
        }
    }
    // ambient: ρ_d · E_ambient / π (scene::Environment)
    let ambient = mat.diffuse_reflectance * frame.ambient_illuminance_lx / PI;
    let emitted = emitted_luminance(mat, n, to_eye);
    l_sum = mat.tint * (l_sum + vec3<f32>(ambient)) + mat.emission * emitted;
    let y = l_y + ambient + emitted;
    o.illuminance = e_sum;
    o.luminance = vec4<f32>(l_sum, y);
    o.display = display_map(l_sum, y, e_sum);
    return o;
}

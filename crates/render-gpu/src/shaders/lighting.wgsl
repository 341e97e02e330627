// Lighting pass (full-screen triangle over the G-buffer).
//
// Per pixel and lamp (thesis eq. 9, 15–17): v = p − lamp (world), r = |v|, d = lamp_from_world · v/r,
//   E_i = dim·on · I(d) · cos α / r²,   cos α = max(0, n · (−v/r)),
// times the lamp's shadow-map visibility. E = Σ E_i (lux) goes to target 0; the luminance
// L = Σ rgb_i · E_i · f(material, lamp, eye) (cd/m², linear RGB; 4th channel the photopic L of
// scene::material, which the luminance-normalised colours keep) to target 1; the display
// mapping of L (or E for false colour) to target 2.
//
// The intensity lookup I(d) is chosen by the pipeline constant VARIANT:
//   0 = direct   (bilinear in the file's own angle grid, from storage buffers; exact),
//   1 = map2d    (candela map texture array, two paired loads + bilinear weights in f32),
//   2 = volume3d (I/r² volume over (map u, map v, ln r), four paired loads + trilinear weights in f32).

override VARIANT: u32 = 0u;
// Specialisation constants (renderer.rs `FixedSpecialisation`, `DisplayKey`): every choice that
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

struct Frame {
    clip_from_world: mat4x4<f32>,
    eye_world: vec4<f32>,
    // x: width, y: height, z: lit lamp count (`lamps` holds only those), w unused (shadows on/off:
    // the constant SHADOWS)
    info: vec4<u32>,
    // x,y = map2d (or volume3d angle) texture size in texels, z = volume r slices per profile
    map_size: vec4<u32>,
    // volume: x = ln r_min, y = ln r_max, z = slices per profile (f32), w unused
    vol_params: vec4<f32>,
    // x = sky luminance (cd/m², background), y = ambient illuminance (lx, luminance only)
    env: vec4<f32>,
    disp: DisplayParams,
    fc: FalseColorParams,
}

struct Lamp {
    lamp_from_world: mat4x4<f32>,
    shadow_clip_from_world: mat4x4<f32>,
    // xyz lamp position (world, m), w = shadow normal-offset scale (m per m of distance)
    position_world: vec4<f32>,
    // rgb colour (linear, Y = 1) times dim·on; w = dim·on
    rgb_scale: vec4<f32>,
    // x = profile index (= candela-map layer), y = shadow layer of the lamp's cluster
    // (0xffffffff = none), z unused, w = first volume slice
    ids: vec4<u32>,
}

struct Profile {
    // x = photometric type (0 A, 1 B, 2 C), y = nh, z = nv, w = offset of h angles in `grid`
    a: vec4<u32>,
    // x = offset of v angles, y = offset of candela (h-major), z = map layer, w = volume first slice
    b: vec4<u32>,
    // bin tables (renderer.rs `angle_bins`): x = h table offset, y = h bins, z = v offset, w = v bins
    c: vec4<u32>,
}

// Layout in materials.wgsl / materials.rs.
struct Material {
    p0: vec4<f32>,
    p1: vec4<f32>,
    p2: vec4<f32>,
    tint: vec4<f32>,
    emission: vec4<f32>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
// binding 1: `lamps`, a uniform array when they fit a uniform binding, else storage (shaders.rs)
//LAMP_BINDING
@group(0) @binding(2) var<storage, read> materials: array<Material>;
@group(0) @binding(3) var g_position: texture_2d<f32>;
@group(0) @binding(4) var g_normal: texture_2d<f32>;
@group(0) @binding(5) var shadow_maps: texture_depth_2d_array;
@group(0) @binding(6) var shadow_sampler: sampler_comparison;
@group(0) @binding(7) var<storage, read> profiles: array<Profile>;
@group(0) @binding(8) var<storage, read> grid: array<f32>;
@group(0) @binding(9) var cd_maps: texture_2d_array<f32>;
@group(0) @binding(10) var e_volume: texture_3d<f32>;

const PI: f32 = 3.14159265358979;
const DEG: f32 = 57.2957795130823;

// ---------- direct: bilinear in the native angle grid (thesis eq. 12–13; photometry::sample) ----------

// Native angles (a, b) in degrees of a lamp-frame direction, as photometry::frame::native_from_direction:
// A: H = atan2(−y, x), V = atan2(z, √(x²+y²));  B: H = atan2(−y, √(x²+z²)), V = atan2(z, x);
// C: C = atan2(y, x) mod 360, γ = atan2(√(x²+y²), −z).
fn native_angles(ptype: u32, d: vec3<f32>) -> vec2<f32> {
    if (ptype == 0u) {
        return vec2<f32>(atan2(-d.y, d.x), atan2(d.z, sqrt(d.x * d.x + d.y * d.y))) * DEG;
    } else if (ptype == 1u) {
        return vec2<f32>(atan2(-d.y, sqrt(d.x * d.x + d.z * d.z)), atan2(d.z, d.x)) * DEG;
    }
    var c = atan2(d.y, d.x) * DEG;
    if (c < 0.0) {
        c = c + 360.0;
        if (c >= 360.0) {
            c = 0.0;
        }
    }
    return vec2<f32>(c, atan2(sqrt(d.x * d.x + d.y * d.y), -d.z) * DEG);
}

// Cell of `x` in the n increasing angles at grid[off..off+n]: (index i of the lower node, weight t
// of the upper node). i < 0 when x is outside [first, last] (intensity 0 there, never extrapolated).
// The thesis finds the neighbours by bisection; the bin table at grid[table..table+bins]
// (renderer.rs `angle_bins`) gives a lower bound of i in one load, and a forward scan of at most a
// few steps finds the same cell (the last node ≤ x, at most n − 2).
fn bracket(off: u32, n: u32, x: f32, table: u32, bins: u32) -> vec2<f32> {
    if (n == 1u) {
        return vec2<f32>(select(-1.0, 0.0, x == grid[off]), 0.0);
    }
    let first = grid[off];
    let last = grid[off + n - 1u];
    if (x < first || x > last) {
        return vec2<f32>(-1.0, 0.0);
    }
    let bin = min(u32((x - first) / (last - first) * f32(bins)), bins - 1u);
    var lo = u32(grid[table + bin]);
    while (lo + 2u < n && grid[off + lo + 1u] <= x) {
        lo = lo + 1u;
    }
    let x0 = grid[off + lo];
    let x1 = grid[off + lo + 1u];
    return vec2<f32>(f32(lo), clamp((x - x0) / (x1 - x0), 0.0, 1.0));
}

fn intensity_direct(pi: u32, d: vec3<f32>) -> f32 {
    let p = profiles[pi];
    let ab = native_angles(p.a.x, d);
    let nh = p.a.y;
    let nv = p.a.z;
    var bh: vec2<f32>;
    var a = ab.x;
    if (p.a.x == 2u) {
        // Type C wraps onto the stored planes [first, first + 360) (photometry::sample)
        if (a < grid[p.a.w]) {
            a = a + 360.0;
        }
    }
    if (nh == 1u && p.a.x == 2u) {
        bh = vec2<f32>(0.0, 0.0); // rotational symmetry: one plane for every C
    } else {
        bh = bracket(p.a.w, nh, a, p.c.x, p.c.y);
    }
    let bv = bracket(p.b.x, nv, ab.y, p.c.z, p.c.w);
    if (bh.x < 0.0 || bv.x < 0.0) {
        return 0.0;
    }
    let ih = u32(bh.x);
    let iv = u32(bv.x);
    let ih1 = min(ih + 1u, nh - 1u);
    let iv1 = min(iv + 1u, nv - 1u);
    let c = p.b.y;
    let q00 = grid[c + ih * nv + iv];
    let q01 = grid[c + ih * nv + iv1];
    let q10 = grid[c + ih1 * nv + iv];
    let q11 = grid[c + ih1 * nv + iv1];
    let lo = mix(q00, q01, bv.y);
    let hi = mix(q10, q11, bv.y);
    return mix(lo, hi, bh.y);
}

// ---------- map2d / volume3d parameterisation ----------
//MAP_PARAMETERISATION

// Bilinear in f32 (hardware filtering's low-precision weights would cost up to ~0.4 % of the
// neighbour difference) from one load: each texel holds its 2×2 footprint
// (q[i, j], q[i + 1, j], q[i, j + 1], q[i + 1, j + 1]) (renderer.rs `pack_quads`). `uv` in
// continuous texel units (texel centres at i + 0.5); clamp to edge.
fn bilinear_quad(q: vec4<f32>, t: vec2<f32>) -> f32 {
    return mix(mix(q.x, q.y, t.x), mix(q.z, q.w, t.x), t.y);
}

// Texel and weights of the bilinear footprint of `uv` in a w × h texture. Outside the first
// texel centre of a row or column both neighbours are the edge texel, so its weight is 0 there
// (past the last centre the clamped quad holds the edge texel twice, any weight gives it).
struct Footprint {
    i: i32,
    j: i32,
    t: vec2<f32>,
}

fn footprint(uv: vec2<f32>, w: i32, h: i32) -> Footprint {
    let st = uv - vec2<f32>(0.5, 0.5);
    let f = floor(st);
    let fi = vec2<i32>(f);
    var o: Footprint;
    o.t = vec2<f32>(select(st.x - f.x, 0.0, fi.x < 0), select(st.y - f.y, 0.0, fi.y < 0));
    o.i = clamp(fi.x, 0, w - 1);
    o.j = clamp(fi.y, 0, h - 1);
    return o;
}

fn load_map(layer: u32, uv: vec2<f32>) -> f32 {
    let fp = footprint(uv, i32(frame.map_size.x), i32(frame.map_size.y));
    return bilinear_quad(textureLoad(cd_maps, vec2<i32>(fp.i, fp.j), i32(layer), 0), fp.t);
}

fn intensity_map2d(layer: u32, d: vec3<f32>) -> f32 {
    let st = map_st_from_dir(d);
    return load_map(layer, st * vec2<f32>(frame.map_size.xy));
}

// E1 = I/r² from the volume (thesis eq. 20) at lamp-frame direction d and distance r.
// Slices along z: w = (ln r − ln r_min) / (ln r_max − ln r_min) · (slices − 1), node k at ln r_k.
fn e_over_volume(first_slice: u32, d: vec3<f32>, r: f32) -> f32 {
    let uv = map_st_from_dir(d) * vec2<f32>(frame.map_size.xy);
    let slices = frame.map_size.z;
    let lr = log(r);
    if (lr < frame.vol_params.x || lr > frame.vol_params.y) {
        return 0.0; // outside the volume's bounded range
    }
    let wz = (lr - frame.vol_params.x) / (frame.vol_params.y - frame.vol_params.x) * f32(slices - 1u);
    let k0 = min(u32(floor(wz)), slices - 2u);
    let tz = wz - f32(k0);
    let fp = footprint(uv, i32(frame.map_size.x), i32(frame.map_size.y));
    let z0 = i32(first_slice + k0);
    let a = textureLoad(e_volume, vec3<i32>(fp.i, fp.j, z0), 0);
    let b = textureLoad(e_volume, vec3<i32>(fp.i, fp.j, z0 + 1), 0);
    return mix(bilinear_quad(a, fp.t), bilinear_quad(b, fp.t), tz);
}

fn oct_decode(e: vec2<f32>) -> vec3<f32> {
    var v = vec3<f32>(e.x, e.y, 1.0 - abs(e.x) - abs(e.y));
    let t = max(-v.z, 0.0);
    v.x = v.x + select(t, -t, v.x >= 0.0);
    v.y = v.y + select(t, -t, v.y >= 0.0);
    return normalize(v);
}

// ---------- shadows ----------

// Visibility in [0, 1] with the hardware's 2×2 percentage-closer filter. Reversed infinite depth:
// stored depth = near / x_lamp, so a point is lit when its own near / x_lamp ≥ the stored value.
fn visibility(lamp: Lamp, p: vec3<f32>, n: vec3<f32>, r: f32) -> f32 {
    if (!SHADOWS || lamp.ids.y == 0xffffffffu) {
        return 1.0;
    }
    // normal offset by about one shadow texel at this distance (removes acne on grazing planes)
    let q = p + n * (lamp.position_world.w * r);
    let c = lamp.shadow_clip_from_world * vec4<f32>(q, 1.0);
    if (c.w <= 0.0) {
        return 1.0; // behind the lamp: outside the shadow frustum
    }
    let ndc = c.xyz / c.w;
    if (abs(ndc.x) > 1.0 || abs(ndc.y) > 1.0) {
        return 1.0; // outside the shadow frustum (documented: treated as unshadowed)
    }
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    // relative depth bias 1e-5 (depth ∝ 1/x, so relative in distance as well)
    return textureSampleCompareLevel(shadow_maps, shadow_sampler, uv, i32(lamp.ids.y), ndc.z * (1.0 + 1e-5));
}

// ---------- materials ----------
//MATERIALS

// ---------- display (colorimetry::display::DISPLAY_WGSL, spliced in) ----------
//DISPLAY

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

// The full-screen triangle `vs_fullscreen` (fullscreen.wgsl, appended): its depth tests split
// it into surface pixels (fs_lighting, depth 1 > stored) and background pixels (fs_background).

fn background() -> FsOut {
    var o: FsOut;
    o.illuminance = 0.0;
    let sky = vec3<f32>(frame.env.x);
    o.luminance = vec4<f32>(sky, frame.env.x);
    o.display = display_map(sky, frame.env.x, 0.0);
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
    let count = frame.info.z;
    for (var g = 0u; g < count; g = g + LAMP_GROUP) {
        let head = lamps[g];
        let vis = visibility(head, p, gnorm, length(p - head.position_world.xyz));
        for (var k = 0u; k < LAMP_GROUP; k = k + 1u) {
            let lamp = lamps[g + k];
            let v = p - lamp.position_world.xyz;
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
            var e1: f32; // I / r², lux at normal incidence
            if (VARIANT == 0u) {
                e1 = intensity_direct(lamp.ids.x, d) / r2;
            } else if (VARIANT == 1u) {
                e1 = intensity_map2d(lamp.ids.x, d) / r2;
            } else {
                e1 = e_over_volume(lamp.ids.w, d, r);
            }
            if (e1 <= 0.0) {
                continue;
            }
            let e_perp = e1 * vis; // E⊥ = I/r² · visibility (lx)
            e_sum = e_sum + e_perp * cos_a * lamp.rgb_scale.w;
            let l_i = e_perp * luminance_per_perp_lx(mat, n, to_lamp, to_eye);
            l_sum = l_sum + lamp.rgb_scale.xyz * l_i;
            l_y = l_y + lamp.rgb_scale.w * l_i;
        }
    }
    // ambient: ρ_d · E_ambient / π (scene::Environment)
    let ambient = mat.p0.x * frame.env.y / PI;
    let emitted = emitted_luminance(mat, n, to_eye);
    l_sum = mat.tint.xyz * (l_sum + vec3<f32>(ambient)) + mat.emission.xyz * emitted;
    let y = l_y + ambient + emitted;
    o.illuminance = e_sum;
    o.luminance = vec4<f32>(l_sum, y);
    o.display = display_map(l_sum, y, e_sum);
    return o;
}

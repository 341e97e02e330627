// Transmission of an adaptive lamp's mask (mask.rs) at the lamp-frame angles hv = (H, V) in
// degrees, 0 outside its window. The CPU twins: photometry::adaptive::PixelGrid::transmission
// (pixels, nearest or bilinear) and mask.rs `MaskShape::transmission` (cells, windows).
// MASK_KINDS (a pipeline constant, lighting.rs) has bit k set when some lamp has a mask of kind k,
// so the code of absent kinds is compiled out.
override MASK_KINDS: u32 = 0u;

fn mask_has(kind: u32) -> bool {
    return (MASK_KINDS & (1u << kind)) != 0u;
}

// Cell of x among the n increasing edges at mask_grid[g.x..g.x + g.y] with the bin table at
// mask_grid[g.z..g.z + g.w] (light_data.rs `angle_bins`): the last edge ≤ x, at most n − 2. The
// caller has checked first ≤ x < last; first and last are the outer edges, which the lamp record
// holds as its window (a uniform load, not a per-pixel gather).
fn mask_cell(g: vec4<u32>, x: f32, first: f32, last: f32) -> i32 {
    let off = g.x;
    let n = g.y;
    let bin = min(u32((x - first) / (last - first) * f32(g.w)), g.w - 1u);
    var lo = u32(mask_grid[g.z + bin]);
    while (lo + 2u < n && mask_grid[off + lo + 1u] <= x) {
        lo = lo + 1u;
    }
    return i32(lo);
}

fn mask_value(lamp: Lamp, i: i32, j: i32) -> f32 {
    return textureLoad(lamp_masks, vec2<i32>(i, j), i32(lamp.mask_layer), 0).x;
}

fn mask_transmission(lamp: Lamp, hv: vec2<f32>) -> f32 {
    let w = lamp.mask_window_deg;
    if (hv.x < w.x || hv.x >= w.y || hv.y < w.z || hv.y >= w.w) {
        return 0.0;
    }
    if (mask_has(MASK_WINDOW) && lamp.mask_kind == MASK_WINDOW) {
        return 1.0;
    }
    if (mask_has(MASK_CELLS) && lamp.mask_kind == MASK_CELLS) {
        let i = mask_cell(lamp.mask_h_grid, hv.x, w.x, w.y);
        let j = mask_cell(lamp.mask_v_grid, hv.y, w.z, w.w);
        return mask_value(lamp, i, j);
    }
    // pixel coordinates: column from H min, row from V max (row 0 at the top)
    let size = vec2<f32>(lamp.mask_size);
    let last = vec2<i32>(lamp.mask_size) - vec2<i32>(1, 1);
    let x = (hv.x - w.x) / (w.y - w.x) * size.x;
    let y = (w.w - hv.y) / (w.w - w.z) * size.y;
    if (mask_has(MASK_NEAREST) && lamp.mask_kind == MASK_NEAREST) {
        return mask_value(lamp, min(i32(x), last.x), min(i32(y), last.y));
    }
    if (mask_has(MASK_BILINEAR) && lamp.mask_kind == MASK_BILINEAR) {
        // between pixel centres, clamped to the edge pixels
        let s = clamp(vec2<f32>(x, y) - vec2<f32>(0.5, 0.5), vec2<f32>(0.0), vec2<f32>(last));
        let f = floor(s);
        let t = s - f;
        let i0 = vec2<i32>(f);
        let i1 = min(i0 + vec2<i32>(1, 1), last);
        let top = mix(mask_value(lamp, i0.x, i0.y), mask_value(lamp, i1.x, i0.y), t.x);
        let bottom = mix(mask_value(lamp, i0.x, i1.y), mask_value(lamp, i1.x, i1.y), t.x);
        return mix(top, bottom, t.y);
    }
    return 1.0;
}

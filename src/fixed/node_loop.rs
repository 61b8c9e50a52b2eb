//! The fixed-point node passes: the drift `x += h` and the kick-and-drift `h += w f + g`,
//! `x += 2 h` or `x += h`, which also clears the force sums for the next step. `h` is `E`
//! bits finer than `x`: a drift adds it rounded to the nearest position unit. Each returns
//! check words: positions offset by 2^30 (bit 31 set when one left +-2^30), half-step
//! displacements offset by the limit given (a bit at or above twice the limit when one left
//! it).

use super::format::POSITION_LIMIT;
use super::mesh::FixedWeight;

/// `x += h` over every node (`h` `extra` bits finer); returns the positions' check word.
pub(crate) fn drift(x: &mut [[i32; 3]], h: &[[i32; 3]], extra: u32) -> u32 {
    let mut check = 0u32;
    let round = (1 << extra) >> 1;
    for (x, h) in x.iter_mut().zip(h) {
        let xx = x[0].wrapping_add(h[0].wrapping_add(round) >> extra);
        let xy = x[1].wrapping_add(h[1].wrapping_add(round) >> extra);
        let xz = x[2].wrapping_add(h[2].wrapping_add(round) >> extra);
        check |= (xx.wrapping_add(POSITION_LIMIT)
            | xy.wrapping_add(POSITION_LIMIT)
            | xz.wrapping_add(POSITION_LIMIT)) as u32;
        *x = [xx, xy, xz];
    }
    check
}

/// `h += f w + g` for every free node (`g` the step's gravity, in half-step units), then
/// `x += DRIFTS h` (`h` `extra` bits finer) and `f = 0`; returns the positions' and the
/// displacements' check words, the displacements offset by `h_limit`.
pub(crate) fn kick_drift<const DRIFTS: i32>(
    weights: &[FixedWeight],
    x: &mut [[i32; 3]],
    h: &mut [[i32; 3]],
    f: &mut [[i32; 3]],
    g: [i32; 3],
    h_limit: i32,
    extra: u32,
) -> (u32, u32) {
    let (mut check_x, mut check_h) = (0u32, 0u32);
    let round = (1 << extra) >> 1;
    for (((w, x), h), f) in weights.iter().zip(x).zip(h).zip(f) {
        let m = w.mantissa as u32;
        let free = w.free as i8 as i32;
        let shift = w.shift as u32;
        let half = (1i32 << shift) >> 1;
        let kick = |fc: i32| -> i32 {
            let product = (fc >> 16)
                .wrapping_mul(m as i32)
                .wrapping_add((((fc & 0xffff) as u32).wrapping_mul(m) >> 16) as i32);
            product.wrapping_add(half) >> shift
        };
        let hx = h[0].wrapping_add(kick(f[0])).wrapping_add(g[0] & free);
        let hy = h[1].wrapping_add(kick(f[1])).wrapping_add(g[1] & free);
        let hz = h[2].wrapping_add(kick(f[2])).wrapping_add(g[2] & free);
        let xx = x[0].wrapping_add(hx.wrapping_mul(DRIFTS).wrapping_add(round) >> extra);
        let xy = x[1].wrapping_add(hy.wrapping_mul(DRIFTS).wrapping_add(round) >> extra);
        let xz = x[2].wrapping_add(hz.wrapping_mul(DRIFTS).wrapping_add(round) >> extra);
        check_h |=
            (hx.wrapping_add(h_limit) | hy.wrapping_add(h_limit) | hz.wrapping_add(h_limit)) as u32;
        check_x |= (xx.wrapping_add(POSITION_LIMIT)
            | xy.wrapping_add(POSITION_LIMIT)
            | xz.wrapping_add(POSITION_LIMIT)) as u32;
        *h = [hx, hy, hz];
        *x = [xx, xy, xz];
        *f = [0; 3];
    }
    (check_x, check_h)
}

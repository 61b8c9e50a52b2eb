//! The limits a force passes on its way to a device: the range a limit may take, and the
//! clamps that bring a force within one, never an ulp over. Below both the probe's stages and
//! the device port, which share them.

use crate::error::{positive, Error, Param};
use crate::math::Vec3;

/// The force and slew limits (N) a probe accepts. Below 1e-18 N a force's squared length is
/// no longer a normal `f32`, and a limit could not be applied; above 1e18 N a force within it
/// could not be measured. A device's limit is some newtons.
pub const LIMIT_RANGE: (f32, f32) = (1.0e-18, 1.0e18);

/// Refuses a limit (N) <= 0 or non-finite ([`Param::Limit`]), or outside [`LIMIT_RANGE`]
/// ([`Error::OutOfRange`]).
pub(crate) fn check_limit(limit: f32) -> Result<(), Error> {
    positive(limit, Param::Limit)?;
    if !(LIMIT_RANGE.0..=LIMIT_RANGE.1).contains(&limit) {
        return Err(Error::OutOfRange(Param::Limit));
    }
    Ok(())
}

/// `|x| + |y| + |z|`: a bound on a vector's length that needs no square root.
pub(crate) fn l1(v: Vec3) -> f32 {
    v.x.abs() + v.y.abs() + v.z.abs()
}

/// `v` within `max` in length, never an ulp over: a device must never see more than its
/// limit.
pub(crate) fn limit(v: Vec3, max: f32) -> Vec3 {
    let limited = clamp(v, max);
    let len = limited.length();
    if len > max {
        limited * (max / len * (1.0 - f32::EPSILON))
    } else {
        limited
    }
}

/// `v` brought down to length `limit` when longer. A finite `v` whose squared length
/// overflows is measured at 2^-100 of its size; a non-finite one gives NaN, which the tick
/// refuses.
pub(crate) fn clamp(v: Vec3, limit: f32) -> Vec3 {
    let len = v.length();
    if len <= limit {
        v
    } else if len.is_finite() {
        v * (limit / len)
    } else {
        let w = v * TINY;
        w * (limit / w.length())
    }
}

/// 2^-100, exact.
const TINY: f32 = 7.888_609_e-31;

//! The haptic tool's tip: a sphere, where the device puts it each tick.

use crate::error::{finite_vec, positive, Error, Param};
use crate::math::Vec3;

/// The tool each tick.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Tool {
    /// Tip centre (m).
    pub position: Vec3,
    /// Tip radius (m), > 0.
    pub radius: f32,
}

impl Tool {
    /// A tool tip at `position` (m) of `radius` (m).
    pub const fn new(position: Vec3, radius: f32) -> Self {
        Tool { position, radius }
    }

    /// Refused for a position not finite or a radius not above 0.
    #[inline(always)]
    pub(crate) fn check(self) -> Result<(), Error> {
        finite_vec(self.position, Param::Position)?;
        positive(self.radius, Param::Radius)
    }

    /// The tool's velocity (m/s) from `last`, where it was `dt` (s) before; zero with no
    /// `last` or where the difference is not finite.
    #[inline(always)]
    pub(crate) fn velocity_from(self, last: Option<Vec3>, dt: f32) -> Vec3 {
        let v = last.map_or(Vec3::ZERO, |q| (self.position - q) * (1.0 / dt));
        if v.is_finite() {
            v
        } else {
            Vec3::ZERO
        }
    }
}

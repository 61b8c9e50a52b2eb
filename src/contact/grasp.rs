//! Grasp: the tool seizes the free nodes inside its sphere ([`Probe::grasp`](crate::Probe::grasp))
//! and each follows its grasp point, the tool's centre plus the offset it had when seized,
//! through the coupling's spring-damper, until [`Probe::release`](crate::Probe::release).

use crate::math::Vec3;
use crate::tool::Tool;

/// The coupling's force (N) on a grasped node at `x` (m) moving at `v` (m/s), seized at
/// `offset` (m) from the tool's centre, the tool moving at `v_tool` (m/s), with the coupling's
/// `(stiffness, damping)` (N/m, N s/m).
#[inline(always)]
pub(crate) fn force(
    x: Vec3,
    v: Vec3,
    offset: Vec3,
    (tool, v_tool): (Tool, Vec3),
    (k, c): (f32, f32),
) -> Vec3 {
    (tool.position + offset - x) * k + (v_tool - v) * c
}

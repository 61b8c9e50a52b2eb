//! Node contact: the tool's sphere pushes every free node inside it out along the radius,
//! through the coupling's spring-damper, `k (r - |x - p|) n + c ((v_tool - v) . n) n`.

use crate::math::Vec3;
use crate::mesh::Mesh;
use crate::spring::MIN_LENGTH;
use crate::state::State;
use crate::tool::Tool;

/// The free nodes inside the tool's sphere, with their offsets (m) from its centre: one pass
/// over every node.
pub(crate) fn inside<'a, const N: usize>(
    mesh: &Mesh<'a>,
    state: &'a State<N>,
    tool: Tool,
) -> impl Iterator<Item = (u16, Vec3)> + 'a {
    let r2 = tool.radius * tool.radius;
    state
        .positions()
        .iter()
        .zip(mesh.inverse_masses())
        .enumerate()
        .filter_map(move |(i, (x, w))| {
            let d = *x - tool.position;
            (d.length_squared() < r2 && *w != 0.0).then_some((i as u16, d))
        })
}

/// The coupling's force (N) on a node at `x` (m) moving at `v` (m/s), from the tool moving at
/// `v_tool` (m/s), with the coupling's `(stiffness, damping)` (N/m, N s/m): no direction at
/// the sphere's centre, and outside it the damper's part alone (which nodes are coupled,
/// [`inside`] decides).
#[inline(always)]
pub(crate) fn force(x: Vec3, v: Vec3, (tool, v_tool): (Tool, Vec3), (k, c): (f32, f32)) -> Vec3 {
    let d = x - tool.position;
    let l = d.length();
    let n = d * if l > MIN_LENGTH { 1.0 / l } else { 0.0 };
    let depth = (tool.radius - l).max(0.0);
    n * (k * depth + c * (v_tool - v).dot(n))
}

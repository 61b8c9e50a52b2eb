//! The volume term: a tetrahedron's resistance to a change of its volume, which springs alone
//! cannot give (a spring lattice has the Poisson's ratio of its geometry, 0.07 to 0.24 for the
//! box lattices, where tissue has 0.45 and more).
//!
//! A tetrahedron of rest volume `V0` and volume stiffness `k` (Pa) stores
//! `E = k (V - V0)^2 / (2 V0)`, `V` its signed volume. With `D = 6 V = e1 . (e2 x e3)`,
//! `e_a = x_a - x_0`, the gradients are `dD/dx1 = e2 x e3`, `dD/dx2 = e3 x e1`,
//! `dD/dx3 = e1 x e2` and `dD/dx0 = -(their sum)` (`D` is linear in each corner, and the
//! translation leaves it unchanged). So the force on corner `a` is
//! `F_a = -dE/dx_a = -(k (V - V0) / V0) dV/dx_a = -s g_a` with `g_a = dD/dx_a` and
//! `s = k (D - D0) / (36 V0)`, `D0 = 6 V0`. The forces sum to zero and, as `g_a` is
//! perpendicular to the face opposite `a`, push that corner out of (or into) the face.
//!
//! Its damper, of `c` (Pa s), resists the rate of change of the volume the same way:
//! `F_a = -(c (dV/dt) / V0) dV/dx_a`, and `dD/dt = sum_b g_b . v_b`, so it adds
//! `c (dD/dt) / (36 V0)` to `s`. The builders give it the springs' damping rule (a
//! Kelvin-Voigt bulk viscosity `c = tau k`), which keeps explicit Euler's safe step. The
//! explicit steps add both in the volume loop (`volume_loop`: Thumb-2 assembly on hard-float
//! Cortex-M).
//!
//! In linear elasticity, a uniform strain `eps` changes the volume by `V0 tr(eps)` to first
//! order, so the energy is `V0 k tr(eps)^2 / 2`: the term adds `k` to Lame's `lambda` and
//! nothing to the shear modulus. The builders set `k` and scale the springs from Young's
//! modulus and Poisson's ratio ([`material::Elasticity`](crate::material::Elasticity)).
//!
//! The stiffness at rest is `(k / V0) dV dV^T = c G G^T`, `c = k / (36 V0)`, `G` the twelve
//! gradient components: its block `(a, b)` is `c g_a g_b^T`, so it adds `c |g_a,i| sum_b
//! |g_b|_1` to the absolute row sum of coordinate `i` of corner `a` (the Gershgorin rows of
//! [`stability`](crate::stability)). Away from rest the full Hessian has a second part,
//! `s d2D`, which the implicit solve leaves out (the Gauss-Newton product, positive
//! semi-definite, as CG needs).

use crate::math::Vec3;
use crate::tetrahedron::Tetrahedron;

/// A tetrahedron's volume term: 8 bytes, in a table beside the tetrahedra (one a
/// tetrahedron), which a mesh without volume terms does not have.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[repr(C)]
pub struct VolumeTerm {
    /// Stiffness `k_v` (Pa): the energy `k_v (V - V0)^2 / (2 V0)`.
    pub stiffness: f32,
    /// Damping `c_v` (Pa s): the force `-c_v (dV/dt) / V0 dV/dx`.
    pub damping: f32,
}

impl VolumeTerm {
    /// A term of stiffness `k_v` (Pa) and damping `c_v` (Pa s), for baked tables.
    pub const fn new(k_v: f32, c_v: f32) -> Self {
        VolumeTerm {
            stiffness: k_v,
            damping: c_v,
        }
    }
}

/// Whether some term of `terms` is not zero, and whether some has a damper: one pass.
pub(crate) fn scan(terms: &[VolumeTerm]) -> (bool, bool) {
    terms.iter().fold((false, false), |(any, damped), t| {
        (
            any || t.stiffness != 0.0 || t.damping != 0.0,
            damped || t.damping != 0.0,
        )
    })
}

/// `D = 6 V` and the gradients `g_a = dD/dx_a` of the tetrahedron at corners `x`. Inlined:
/// as a call it cost PBD's volume sweep 61 more instructions a tetrahedron on the M4F (the
/// corners went through the stack), for 744 bytes less flash in the mps2-an386 firmware.
#[inline(always)]
pub fn gradients(x: [Vec3; 4]) -> (f32, [Vec3; 4]) {
    let (e1, e2, e3) = (x[1] - x[0], x[2] - x[0], x[3] - x[0]);
    let g1 = e2.cross(e3);
    let g2 = e3.cross(e1);
    let g3 = e1.cross(e2);
    let d = e1.dot(g1);
    let g0 = -(g1 + g2 + g3);
    (d, [g0, g1, g2, g3])
}

/// The corners of tetrahedron `t` at positions `x`, or `None` if a node is past `x`.
pub(crate) fn corners(t: &Tetrahedron, x: &[Vec3]) -> Option<[Vec3; 4]> {
    let [a, b, c, d] = t.nodes;
    Some([
        *x.get(a as usize)?,
        *x.get(b as usize)?,
        *x.get(c as usize)?,
        *x.get(d as usize)?,
    ])
}

/// The volume terms' energy (J) at positions `x`.
pub fn energy(tets: &[Tetrahedron], terms: &[VolumeTerm], x: &[Vec3]) -> f32 {
    tets.iter()
        .zip(terms)
        .filter_map(|(t, term)| {
            let (d, _) = gradients(corners(t, x)?);
            let dv = d / 6.0 - t.rest_volume;
            Some(0.5 * term.stiffness * dv * dv / t.rest_volume)
        })
        .sum()
}

/// Adds the volume terms' Gershgorin rows at positions `x` into `rows` (one `Vec3` a node, a
/// coordinate's absolute row sum in each component: N/m for the stiffness, N s/m with
/// `damping`).
pub(crate) fn add_rows(
    tets: &[Tetrahedron],
    terms: &[VolumeTerm],
    x: &[Vec3],
    damping: bool,
    rows: &mut [Vec3],
) {
    for (t, term) in tets.iter().zip(terms) {
        let Some(p) = corners(t, x) else {
            continue;
        };
        let (_, g) = gradients(p);
        let coef = if damping {
            term.damping
        } else {
            term.stiffness
        };
        let c = coef / (36.0 * t.rest_volume);
        let abs = g.map(|v| Vec3::new(v.x.abs(), v.y.abs(), v.z.abs()));
        let total: f32 = abs.iter().map(|a| a.x + a.y + a.z).sum();
        for (&i, a) in t.nodes.iter().zip(abs) {
            if let Some(r) = rows.get_mut(i as usize) {
                *r += a * (c * total);
            }
        }
    }
}

/// Adds `(a K + b D) u` into `out`, `K` the volume terms' stiffness (its Gauss-Newton part,
/// `c g_a (G . u)`) and `D` their damping, at positions `x`.
pub(crate) fn add_jacobian_product(
    tets: &[Tetrahedron],
    terms: &[VolumeTerm],
    x: &[Vec3],
    u: &[Vec3],
    (a, b): (f32, f32),
    out: &mut [Vec3],
) {
    for (t, term) in tets.iter().zip(terms) {
        let (Some(p), Some(q)) = (corners(t, x), corners(t, u)) else {
            continue;
        };
        let (_, g) = gradients(p);
        let c = (a * term.stiffness + b * term.damping) / (36.0 * t.rest_volume);
        let gu: f32 = g.iter().zip(q).map(|(ga, ua)| ga.dot(ua)).sum();
        for (&i, ga) in t.nodes.iter().zip(g) {
            if let Some(o) = out.get_mut(i as usize) {
                *o = o.mul_add(ga, c * gu);
            }
        }
    }
}

/// Adds each corner's diagonal of `a K + b D`, averaged over its three coordinates
/// (`c |g_a|^2 / 3`), at positions `x` into `diag`, for a Jacobi preconditioner; rows at 0
/// (pinned) stay 0.
pub(crate) fn add_diagonal(
    tets: &[Tetrahedron],
    terms: &[VolumeTerm],
    x: &[Vec3],
    (a, b): (f32, f32),
    diag: &mut [f32],
) {
    for (t, term) in tets.iter().zip(terms) {
        let Some(p) = corners(t, x) else {
            continue;
        };
        let (_, g) = gradients(p);
        let c = (a * term.stiffness + b * term.damping) / (36.0 * t.rest_volume);
        for (&i, ga) in t.nodes.iter().zip(g) {
            if let Some(d) = diag.get_mut(i as usize) {
                if *d != 0.0 {
                    *d += c * ga.length_squared() / 3.0;
                }
            }
        }
    }
}

//! The frame every position-based step shares: predict, project (the integrator's own
//! constraints), then take the velocity from the step's displacement (the paper's §III.1.4).
//!
//! The velocity update comes after the constraint loop, as in Muller et al. 2007: the paper
//! lists it before, but then the projection would never act on the velocity and a constraint
//! would be undone by the next prediction.

use crate::error::{Capacity, Error, Param};
use crate::math::Vec3;
use crate::mesh::Mesh;
use crate::state::State;
use crate::tetrahedron::Tetrahedron;
use crate::volume::VolumeTerm;

/// Most constraint iterations a position-based step may be set to run.
pub const MAX_CONSTRAINT_ITERATIONS: u16 = 256;

pub(crate) fn check_iterations(n: u16) -> Result<(), Error> {
    if (1..=MAX_CONSTRAINT_ITERATIONS).contains(&n) {
        Ok(())
    } else {
        Err(Error::OutOfRange(Param::Iterations))
    }
}

/// Moves each node to its prediction `p = x + d` with `d = v dt + f dt^2 / m`, keeping the
/// step's displacement `d` in `disp`, `f` being the state's force buffer as the caller left
/// it: the full force evaluation, or the loads alone. The constraints then move `p` and `d`
/// together, so `d` stays exact however far the mesh sits from the origin.
pub(crate) fn predict<const N: usize>(
    mesh: &Mesh<'_>,
    s: &mut State<N>,
    disp: &mut [Vec3; N],
    dt: f32,
) {
    let n = s.node_count();
    for ((((x, d), v), f), w) in s.pos[..n]
        .iter_mut()
        .zip(&mut disp[..n])
        .zip(&s.vel[..n])
        .zip(&s.force[..n])
        .zip(mesh.inverse_masses())
    {
        *d = (*v * dt).mul_add(*f, w * dt * dt);
        *x += *d;
    }
}

/// `v = d / dt` for the free nodes (the velocity carried, never rebuilt from two nearby
/// positions, which would lose every motion below half an ulp of them), then the divergence
/// check.
pub(crate) fn finish<const N: usize>(
    mesh: &Mesh<'_>,
    s: &mut State<N>,
    disp: &[Vec3; N],
    dt: f32,
) -> Result<(), Error> {
    let n = s.node_count();
    let inv_dt = 1.0 / dt;
    for ((v, d), w) in s.vel[..n]
        .iter_mut()
        .zip(&disp[..n])
        .zip(mesh.inverse_masses())
    {
        *v = if *w == 0.0 { Vec3::ZERO } else { *d * inv_dt };
    }
    s.finish_step()
}

/// Moves `p_i` and `p_j` along `n` (unit, from j to i) so that their distance changes by
/// `-c` (m), shared by inverse mass: `dp_i = -w_i / (w_i + w_j) c n`, `dp_j = +w_j / (w_i +
/// w_j) c n`; the step's displacements `disp` move alike.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn move_pair(
    pos: &mut [Vec3],
    disp: &mut [Vec3],
    i: usize,
    j: usize,
    wi: f32,
    wj: f32,
    n: Vec3,
    c: f32,
) {
    let sum = wi + wj;
    let s = if sum > 0.0 { c / sum } else { 0.0 };
    for (k, a) in [(i, -wi * s), (j, wj * s)] {
        if let (Some(p), Some(d)) = (pos.get_mut(k), disp.get_mut(k)) {
            *p = p.mul_add(n, a);
            *d = d.mul_add(n, a);
        }
    }
}

/// The volume terms a step constrains (none if the mesh has no terms), their multipliers in
/// `lambda` set to 0; `CapacityExceeded(Tetrahedra)` when `lambda` is too short.
pub(crate) fn volume_constraints<'m>(
    mesh: &Mesh<'m>,
    lambda: &mut [f32],
) -> Result<&'m [VolumeTerm], Error> {
    let terms = mesh.volume_terms();
    let lambda = lambda
        .get_mut(..terms.len())
        .ok_or(Error::CapacityExceeded(Capacity::Tetrahedra))?;
    for l in lambda.iter_mut() {
        *l = 0.0;
    }
    Ok(terms)
}

/// One Gauss-Seidel sweep over the volume constraints `terms` of `mesh` (from
/// [`volume_constraints`]), their multipliers in `lambda`, on the state's positions and the
/// step's displacements `disp`.
pub(crate) fn volume_sweep<const N: usize>(
    mesh: &Mesh<'_>,
    terms: &[VolumeTerm],
    s: &mut State<N>,
    disp: &mut [Vec3; N],
    lambda: &mut [f32],
    dt: f32,
) {
    let n = s.node_count();
    let (pos, disp) = (&mut s.pos[..n], &mut disp[..n]);
    for ((t, term), lambda) in mesh.tetrahedra().iter().zip(terms).zip(lambda) {
        // SAFETY: a Mesh's tetrahedra index its nodes (checked when it was built or lent);
        // the state and its displacements hold its node count (the step's start checked the
        // state against the mesh), and so do its inverse masses.
        #[allow(unsafe_code)]
        unsafe {
            volume_update(t, term, pos, disp, mesh.inverse_masses(), dt, lambda)
        };
    }
}

/// One Gauss-Seidel update of `t`'s volume constraint `C = V - V0`, compliance `V0 / k_v` and
/// damping `gamma = c_v / (k_v dt)` (XPBD's), on positions `pos` and the step's displacements
/// `disp`; `lambda` is its multiplier this step (start it at 0).
///
/// # Safety
/// `t`'s nodes are below the lengths of `pos`, `disp` and `inv_mass`: a [`Mesh`]'s are below
/// its node count (checked when it was built or lent), and a step's slices are that long
/// (checked by its start).
#[allow(unsafe_code)]
unsafe fn volume_update(
    t: &Tetrahedron,
    term: &VolumeTerm,
    pos: &mut [Vec3],
    disp: &mut [Vec3],
    inv_mass: &[f32],
    dt: f32,
    lambda: &mut f32,
) {
    let (k, v0) = (term.stiffness, t.rest_volume());
    if k <= 0.0 {
        return;
    }
    let n = t.nodes();
    let (i0, i1, i2, i3) = (
        usize::from(n[0]),
        usize::from(n[1]),
        usize::from(n[2]),
        usize::from(n[3]),
    );
    // Written out corner by corner: as iterators over the four corners, the firmware's
    // size-optimized build kept eight small loops and took about 600 instructions a sweep.
    // SAFETY: the caller's bounds.
    let (p, d, w) = unsafe {
        (
            [
                *pos.get_unchecked(i0),
                *pos.get_unchecked(i1),
                *pos.get_unchecked(i2),
                *pos.get_unchecked(i3),
            ],
            [
                *disp.get_unchecked(i0),
                *disp.get_unchecked(i1),
                *disp.get_unchecked(i2),
                *disp.get_unchecked(i3),
            ],
            [
                *inv_mass.get_unchecked(i0),
                *inv_mass.get_unchecked(i1),
                *inv_mass.get_unchecked(i2),
                *inv_mass.get_unchecked(i3),
            ],
        )
    };
    let (six_v, [g0, g1, g2, g3]) = crate::volume::gradients(p);
    // dV/dx_a = g_a / 6.
    let sixth = 1.0 / 6.0;
    let (g0, g1, g2, g3) = (g0 * sixth, g1 * sixth, g2 * sixth, g3 * sixth);
    let wsum = w[0] * g0.length_squared()
        + w[1] * g1.length_squared()
        + w[2] * g2.length_squared()
        + w[3] * g3.length_squared();
    let rate = g0.dot(d[0]) + g1.dot(d[1]) + g2.dot(d[2]) + g3.dot(d[3]);
    let alpha = v0 / (k * dt * dt);
    let gamma = term.damping / (k * dt);
    let c = six_v / 6.0 - v0;
    let dl = (-c - alpha * *lambda - gamma * rate) / ((1.0 + gamma) * wsum + alpha);
    *lambda += dl;
    // SAFETY: the caller's bounds; the four are distinct in a valid tetrahedron, and if not,
    // the writes are still sequential.
    let mut shift = |i: usize, ga: Vec3, wa: f32| unsafe {
        let p = pos.get_unchecked_mut(i);
        *p = p.mul_add(ga, wa * dl);
        let q = disp.get_unchecked_mut(i);
        *q = q.mul_add(ga, wa * dl);
    };
    shift(i0, g0, w[0]);
    shift(i1, g1, w[1]);
    shift(i2, g2, w[2]);
    shift(i3, g3, w[3]);
}

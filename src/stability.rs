//! Safe step bounds from the mesh's springs and masses.
//!
//! Gershgorin's theorem on the rows of `M^-1 K` at rest bounds the highest angular frequency.
//! A spring adds `k n n^T` to the diagonal blocks of its two nodes and `-k n n^T` to the
//! blocks between them, so it adds at most `2 k |n_a| |n|_1` to the absolute row sum of
//! coordinate `a` of each end: `w_max^2 <= max_(i,a) (1/m_i) sum_j 2 k_ij |n_a| |n|_1`.
//! Counting per coordinate, not per node, matters in 3D: an x-axis spring adds nothing to the
//! y and z rows (the per-node bound `2 sum_j k_ij / m_i` was 2.4 times the measured limit on a
//! 5-split lattice). The same bound on `M^-1 C` gives the highest damping rate `gamma_max`
//! (`gamma = 2 zeta w`). Pinned nodes have no row: they do not move.
//!
//! - Symplectic Euler and both Verlet forms, damper explicit: a mode is stable for
//!   `h < (2 / w)(sqrt(1 + zeta^2) - zeta) = 2 / (sqrt(w^2 + gamma^2 / 4) + gamma / 2)`,
//!   which falls as `w` and `gamma` grow, so the upper bounds give a safe step.
//! - Explicit Euler: an underdamped mode needs `h <= 2 zeta / w = gamma / w^2`. When every
//!   spring has `c >= tau_min k`, `C >= tau_min K` and so `gamma >= tau_min w^2` for each
//!   mode: `h <= tau_min` is safe for all of them, and the overdamped ones need the same
//!   bound as above. An undamped spring leaves no safe step.
//!
//! A tetrahedron's volume term adds its own rows to both bounds (see
//! [`volume`](crate::volume)), and its `c_v / k_v` joins `tau_min`.
//!
//! These are bounds for the model at rest; a strongly stretched spring stiffens laterally, so
//! keep a margin.

use crate::math::Vec3;
use crate::mesh::Mesh;
use crate::spring::Spring;
use crate::state::State;

/// The Gershgorin bounds of a model.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Bounds {
    /// Upper bound on the highest angular frequency (rad/s).
    pub omega_max: f32,
    /// Upper bound on the highest damping rate `2 zeta w` (1/s).
    pub gamma_max: f32,
    /// Smallest `c / k` over the ordinary springs (s).
    pub tau_min: f32,
}

impl Bounds {
    /// Safe step (s) for semi-implicit Euler and both Verlet forms.
    pub fn symplectic_step(&self) -> f32 {
        let (w, g) = (self.omega_max, self.gamma_max);
        2.0 / (crate::math::sqrt(w * w + 0.25 * g * g) + 0.5 * g)
    }

    /// Safe step (s) for explicit Euler, or `None` when a spring is undamped.
    pub fn explicit_euler_step(&self) -> Option<f32> {
        (self.tau_min > 0.0).then(|| self.tau_min.min(self.symplectic_step()))
    }
}

/// Computes the bounds of `mesh` with the spring directions of `state`. It reads the mesh and
/// writes only the state's force buffer, its scratch (see [`State::forces`]). `O(N + S)`.
pub fn bounds<const N: usize>(mesh: &Mesh<'_>, state: &mut State<N>) -> Bounds {
    let w2 = row_bound(mesh, state, false, |s| s.k, false);
    let g = row_bound(mesh, state, false, |s| s.c, true);
    let volumes = mesh
        .volume_terms()
        .iter()
        .filter(|t| t.stiffness > 0.0)
        .map(|t| t.damping / t.stiffness);
    let tau_min = mesh
        .spring_runs()
        .0
        .iter()
        .map(|s| s.c / s.k)
        .chain(volumes)
        .fold(f32::INFINITY, f32::min);
    Bounds {
        omega_max: crate::math::sqrt(w2),
        gamma_max: g,
        tau_min: if tau_min.is_finite() { tau_min } else { 0.0 },
    }
}

/// `(|n_x|, |n_y|, |n_z|)` of spring `s` at positions `x`; `None` for a spring of no length.
fn abs_direction(x: &[Vec3], s: &Spring) -> Option<Vec3> {
    let d = *x.get(s.j as usize)? - *x.get(s.i as usize)?;
    let l = d.length();
    (l > crate::spring::MIN_LENGTH).then(|| Vec3::new(d.x.abs(), d.y.abs(), d.z.abs()) * (1.0 / l))
}

/// `max_(i,a) (1/m_i) sum_j 2 coef_ij |n_a| |n|_1` over every spring, repulsive ones included
/// (they may engage), with `n` the direction at the state's positions (at the mesh's rest
/// positions when `rest`), and the volume terms' rows of their stiffness, or with `damping`
/// of their damping ([`volume`](crate::volume)). Uses the force buffer as scratch.
fn row_bound<const N: usize>(
    mesh: &Mesh<'_>,
    state: &mut State<N>,
    rest: bool,
    coef: impl Fn(&Spring) -> f32,
    damping: bool,
) -> f32 {
    let n = state.node_count();
    let x: &[Vec3] = if rest {
        mesh.rest_positions()
    } else {
        &state.pos[..n]
    };
    let scratch = &mut state.force[..n];
    for f in scratch.iter_mut() {
        *f = Vec3::ZERO;
    }
    for s in mesh.springs() {
        let Some(a) = abs_direction(x, s) else {
            continue;
        };
        let row = a * (2.0 * coef(s) * (a.x + a.y + a.z));
        for i in [s.i, s.j] {
            if let Some(f) = scratch.get_mut(i as usize) {
                *f += row;
            }
        }
    }
    crate::volume::add_rows(mesh.tetrahedra(), mesh.volume_terms(), x, damping, scratch);
    scratch
        .iter()
        .zip(mesh.inverse_masses())
        .map(|(f, w)| f.x.max(f.y).max(f.z) * w)
        .fold(0.0, f32::max)
}

/// The share (1) of [`max_coupling_stiffness`] that [`Probe::configure`](crate::Probe::configure)
/// accepts.
///
/// At the ceiling the mesh's stiffest mode under the tool is at the edge of the step's
/// stability: it rings under a held proxy, and the discrete tissue gives back energy it was
/// not given, which the port's observer cannot tell from the encoder's noise (observed
/// down to -4.7e-5 J, and -5.4e-5 J on the device's true motion, on the coarse lobe at its
/// 119.8 N/m, in a development run of the `passivity` tests). At half the ceiling or less,
/// over every grip, delay and device the tests try, the port's energy stays above -1e-6 J.
pub const COUPLING_SHARE: f32 = 0.5;

/// The stiffest coupling spring (N/m), with damping `coupling_damping` (N s/m), that may tie
/// any free node of `mesh` to a kinematic point (a haptic tool) with the symplectic and
/// Verlet integrators still stable at step `dt` (s), at the mesh's rest directions whatever
/// state is lent. Negative when the mesh, with the coupling's own damper, is already past the
/// bound at `dt`: the damper takes its share of the step's budget, so the ceiling turns
/// negative at a shorter step than [`Bounds::symplectic_step`] (on the 840-node lobe with the
/// haptic loop's 0.01 N s/m, from about 233 us where the mesh alone is safe to 285 us).
/// [`max_coupling_step`] is the longest step a given coupling takes.
///
/// Derivation: a coupling spring to a moving point adds `k_c` to the diagonal of node `i`'s
/// rows of `K` and `c_c` to those of `C`. The symplectic stability condition of a mode,
/// `h < 2 / (sqrt(w^2 + gamma^2 / 4) + gamma / 2)`, is the same as
/// `w^2 h^2 / 4 + gamma h / 2 < 1`. With the Gershgorin rows of node `i` (`r_k`, `r_c`, as in
/// [`bounds`]) standing for `w^2 m_i` and `gamma m_i`, every node stays inside when
/// `(r_k + k_c) h^2 / 4 + (r_c + c_c) h / 2 <= m_i`, so
/// `k_c <= (4 / h^2) (m_i - (h / 2)(r_c + c_c)) - r_k`, the minimum over the free nodes.
/// Reads the mesh and writes only the state's force buffer, its scratch. `O(N + S)`.
pub fn max_coupling_stiffness<const N: usize>(
    mesh: &Mesh<'_>,
    state: &mut State<N>,
    dt: f32,
    coupling_damping: f32,
) -> f32 {
    least_over_free_nodes(mesh, state, |rows, m| {
        4.0 / (dt * dt) * (m - 0.5 * dt * (rows.y + coupling_damping)) - rows.x
    })
}

/// The longest step (s) at which a coupling of `stiffness` (N/m) and `coupling_damping`
/// (N s/m) keeps every free node of `mesh` within the bound of [`max_coupling_stiffness`]:
/// the root of `(r_k + k_c) h^2 / 4 + (r_c + c_c) h / 2 = m_i`, the least over the free
/// nodes. Reads the mesh and writes only the state's force buffer. `O(N + S)`.
///
/// ```
/// use springmesh::mesh::{MeshBuffer, SpringParams, SquareMesh};
/// use springmesh::{stability, State};
/// const SHEET: SquareMesh = SquareMesh::uniform(6, 3, 0.01, 0.02, SpringParams { stiffness: 100.0, damping: 0.05 });
/// let mut b: MeshBuffer<{ SHEET.node_count() }, { SHEET.spring_count() }> = MeshBuffer::new();
/// SHEET.build(&mut b)?;
/// let mesh = b.mesh();
/// let mut state: State<{ SHEET.node_count() }> = State::new();
/// state.reset(&mesh)?;
/// let h = stability::max_coupling_step(&mesh, &mut state, 50.0, 0.01);
/// // At that step the ceiling is the coupling itself.
/// let k = stability::max_coupling_stiffness(&mesh, &mut state, h, 0.01);
/// assert!((k - 50.0).abs() < 0.01 * 50.0);
/// # Ok::<(), springmesh::Error>(())
/// ```
pub fn max_coupling_step<const N: usize>(
    mesh: &Mesh<'_>,
    state: &mut State<N>,
    stiffness: f32,
    coupling_damping: f32,
) -> f32 {
    least_over_free_nodes(mesh, state, |rows, m| {
        // k h^2 + 2 g h - 4 m = 0, by the root that does not cancel.
        let (k, g) = (rows.x + stiffness, rows.y + coupling_damping);
        4.0 * m / (g + crate::math::sqrt(g * g + 4.0 * m * k))
    })
}

/// The least of `bound(rows, mass)` over the free nodes, with each node's stiffness and
/// damping rows ([`coupling_rows`]) and its mass (kg); infinite when every node is pinned.
fn least_over_free_nodes<const N: usize>(
    mesh: &Mesh<'_>,
    state: &mut State<N>,
    bound: impl Fn(Vec3, f32) -> f32,
) -> f32 {
    coupling_rows(mesh, state);
    state.force[..state.node_count()]
        .iter()
        .zip(mesh.masses())
        .zip(mesh.inverse_masses())
        .filter(|(_, w)| **w != 0.0)
        .map(|((f, m), _)| bound(*f, *m))
        .fold(f32::INFINITY, f32::min)
}

/// The stiffness and damping rows (`x`, `y`) of every node at the mesh's rest directions,
/// into the state's force buffer: the ceiling is the mesh's, whatever state is lent.
fn coupling_rows<const N: usize>(mesh: &Mesh<'_>, state: &mut State<N>) {
    let n = state.node_count();
    let _ = row_bound(mesh, state, true, |s| s.k, false);
    // row_bound leaves the per-coordinate stiffness rows in the buffer: keep their largest.
    for f in state.force[..n].iter_mut() {
        *f = Vec3::new(f.x.max(f.y).max(f.z), 0.0, 0.0);
    }
    // Damping rows, bounded per node by `2 c |n|_1 max_a |n_a|` (>= every coordinate's row).
    for s in mesh.springs() {
        let Some(a) = abs_direction(mesh.rest_positions(), s) else {
            continue;
        };
        let row = 2.0 * s.c * (a.x + a.y + a.z) * a.x.max(a.y).max(a.z);
        for i in [s.i, s.j] {
            if let Some(f) = state.force[..n].get_mut(i as usize) {
                f.y += row;
            }
        }
    }
}

use super::refined::Advance;
use super::{begin, StepReport};
use crate::error::Error;
use crate::lengths::SpringLengths;
use crate::load::Load;
use crate::math::Vec3;
use crate::mesh::Mesh;
use crate::state::State;

/// Stormer Verlet, the paper's (§V) `x' = 2x - x_old + a dt^2; x_old = x`, with no stored velocity
/// in the recurrence.
///
/// It runs the recurrence in its summed form, `d' = d + a dt^2; x' = x + d'` with
/// `d = x - x_old`: the same sequence of positions in exact arithmetic, but `2x - x_old`
/// loses the small `a dt^2` against the large `x` and its round-off grows with the step count
/// (the order test's error at t = 1 s, 400 steps per second: 1.6e-5 m with the textbook form,
/// 9.6e-6 m with the summed one, which sits on the dt^2 line).
///
/// It keeps the last displacements itself (`12 N` bytes). On the first step, after a velocity
/// set or a reset of the state, an edit of the mesh, another integrator's step, a
/// [`forget`](Self::forget), or when `dt` changes, they are rebuilt from the present velocity
/// by the Taylor start `d = x - x_old = v dt - a dt^2 / 2`, which keeps the method second
/// order. Moving a node ([`State::set_position`], the kinematic drive of a pinned node) keeps
/// the history: it is a velocity. Rebuilt at every drive instead, the history made a different
/// recurrence that gains energy (an undamped oscillator at `w h = 0.1` grew its energy 1e21
/// times in 10^4 steps).
///
/// The damper needs a velocity, which Stormer Verlet does not have at the step's start; it
/// sees the last half-step velocity `d / dt`. That is what keeps the damped method as stable
/// as semi-implicit Euler: the damper fed with the extrapolated velocity `d / dt + a dt / 2`
/// goes unstable at `gamma dt = 4/3` instead of 2, and a heavily damped lattice at the
/// Gershgorin step settled ten times too far (seen in `tetra_block_settles_alike`). After
/// the step the model's velocity is set to that second-order estimate,
/// `(x' - x) / dt + a dt / 2`, for energies and for the caller.
///
/// ```
/// use springmesh::mesh::MeshBuffer;
/// use springmesh::{Integrator, Loads, State, Vec3};
/// use springmesh::StormerVerlet;
/// // A 10 g mass on a 40 N/m spring to a pinned node, pulled 1 mm past its rest length.
/// let mut b: MeshBuffer<2, 1> = MeshBuffer::new();
/// b.add_node(Vec3::ZERO, 1.0)?;
/// b.add_node(Vec3::new(0.01, 0.0, 0.0), 0.01)?;
/// b.add_spring(0, 1, 40.0, 0.0)?;
/// b.pin(0)?;
/// let mesh = b.mesh();
/// let mut state: State<2> = State::new();
/// state.reset(&mesh)?;
/// state.set_position(1, Vec3::new(0.011, 0.0, 0.0))?;
/// // In firmware: `static mut SV: StormerVerlet<N> = StormerVerlet::new();` inside `#[entry]`.
/// let mut sv: StormerVerlet<2> = StormerVerlet::new();
/// let e0 = state.energy(&mesh, &());
/// for _ in 0..10_000 {
///     sv.step(&mesh, &(), &mut state, 1.0e-3)?;
/// }
/// // Undamped and second order: the energy stays within a per cent.
/// assert!((state.energy(&mesh, &()) - e0).abs() < 0.01 * e0);
/// # Ok::<(), springmesh::Error>(())
/// ```
#[derive(Clone)]
pub struct StormerVerlet<const N: usize> {
    /// `x - x_old` per node (m).
    disp: [Vec3; N],
    /// Step (s) the history was built for.
    dt: f32,
    /// State and mesh revisions the history belongs to; `None` before the first step.
    revision: Option<(u32, u32)>,
}

impl<const N: usize> Default for StormerVerlet<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> StormerVerlet<N> {
    /// A Stormer Verlet integrator with no history yet. `const`, so it can live in a
    /// `static`.
    pub const fn new() -> Self {
        StormerVerlet {
            disp: [Vec3::ZERO; N],
            dt: 0.0,
            revision: None,
        }
    }

    /// Drops the history: the next step starts afresh from the state's velocities.
    pub fn forget(&mut self) {
        self.revision = None;
    }
}

impl<const N: usize> Advance<N> for StormerVerlet<N> {
    #[inline(always)]
    fn advance(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        m: &mut State<N>,
        dt: f32,
        lengths: SpringLengths<'_>,
    ) -> Result<StepReport, Error> {
        begin(mesh, loads, m, dt)?;
        let n = m.node_count();
        let fresh = self.revision == Some((m.revision, mesh.revision)) && self.dt == dt;
        if fresh {
            crate::node_loop::scale(&mut m.vel[..n], &self.disp[..n], 1.0 / dt);
        }
        m.compute_forces_with(mesh, loads, lengths);
        if !fresh {
            crate::node_loop::step_back(
                &mut self.disp[..n],
                &m.vel[..n],
                &m.force[..n],
                mesh.inverse_masses(),
                dt,
            );
        }
        let sum = crate::node_loop::stormer(
            &mut m.pos[..n],
            &mut m.vel[..n],
            &m.force[..n],
            mesh.inverse_masses(),
            &mut self.disp[..n],
            dt,
        );
        let result = m.finish(sum);
        self.dt = dt;
        self.revision = Some((m.revision, mesh.revision));
        result?;
        Ok(StepReport::default())
    }
}

super::refined::explicit_integrator!(
    [const N: usize] StormerVerlet<N>,
    |mesh, state| Some(crate::stability::bounds(mesh, state).symplectic_step())
);

crate::summary::summary!("StormerVerlet", impl[const N: usize] StormerVerlet<N>, |s| {
    history: s.revision.is_some(),
    dt: s.dt,
    capacity: N,
});

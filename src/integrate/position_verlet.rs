use super::refined::Advance;
use super::{begin, StepReport};
use crate::error::Error;
use crate::lengths::SpringLengths;
use crate::load::Load;
use crate::mesh::Mesh;
use crate::state::State;

/// Position Verlet from the Trotter splitting `e^(A+B) ~ e^(A/2) e^B e^(A/2)` of drift `A` and
/// kick `B` (the paper's §III.1.2): `x += v dt/2`, evaluate `F(x, v)`, `v += F/m dt`, `x += v dt/2`.
///
/// Second order and symplectic for conservative forces. The damper sees the velocity of the
/// start of the step at the mid-step positions, which keeps it explicit and one force
/// evaluation per step.
///
/// ```
/// use springmesh::mesh::MeshBuffer;
/// use springmesh::{Integrator, Loads, State, Vec3};
/// use springmesh::PositionVerlet;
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
/// // Gravity pulls the mass along the spring; the safe step bounds the step.
/// let mut loads: Loads<0> = Loads::new();
/// loads.set_gravity(Vec3::new(9.81, 0.0, 0.0))?;
/// let dt = PositionVerlet.safe_step(&mesh, &mut state).unwrap();
/// for _ in 0..100 {
///     PositionVerlet.step(&mesh, &loads, &mut state, 0.5 * dt)?;
/// }
/// assert!(state.positions()[1].is_finite());
/// # Ok::<(), springmesh::Error>(())
/// ```
#[derive(Clone, Copy, Debug, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PositionVerlet;

impl<const N: usize> Advance<N> for PositionVerlet {
    #[inline(always)]
    fn advance(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        s: &mut State<N>,
        dt: f32,
        lengths: SpringLengths<'_>,
    ) -> Result<StepReport, Error> {
        begin(mesh, loads, s, dt)?;
        let refined = matches!(lengths, SpringLengths::Refined { .. });
        let half = 0.5 * dt;
        s.drift_then_forces(mesh, loads, half, lengths);
        let sum = if refined {
            s.update_nodes::<true, true>(mesh, dt, half)
        } else {
            s.update_nodes::<true, false>(mesh, dt, half)
        };
        s.finish(sum)?;
        Ok(StepReport::default())
    }
}

super::refined::explicit_integrator!(
    [const N: usize] PositionVerlet,
    |mesh, state| Some(crate::stability::bounds(mesh, state).symplectic_step())
);

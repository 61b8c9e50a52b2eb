use super::refined::Advance;
use super::{begin, StepReport};
use crate::error::Error;
use crate::lengths::SpringLengths;
use crate::load::Load;
use crate::mesh::Mesh;
use crate::state::State;

/// Explicit (forward) Euler: `x' = x + v dt`, `v' = v + a(x, v) dt`, both from the old state.
///
/// The paper's baseline (§IV.2.2). It adds energy to every undamped oscillation, so it is only usable with
/// damping and a step below `2 zeta / w`.
///
/// ```
/// use springmesh::mesh::MeshBuffer;
/// use springmesh::{Integrator, Loads, State, Vec3};
/// use springmesh::ExplicitEuler;
/// // A 10 g mass on a 40 N/m spring to a pinned node, pulled 1 mm past its rest length.
/// let mut b: MeshBuffer<2, 1> = MeshBuffer::new();
/// b.add_node(Vec3::ZERO, 1.0)?;
/// b.add_node(Vec3::new(0.01, 0.0, 0.0), 0.01)?;
/// b.add_spring(0, 1, 40.0, 0.2)?;
/// b.pin(0)?;
/// let mesh = b.mesh();
/// let mut state: State<2> = State::new();
/// state.reset(&mesh)?;
/// state.set_position(1, Vec3::new(0.011, 0.0, 0.0))?;
/// // Damped (zeta = 0.16) and below 2 zeta / w: the oscillation decays.
/// for _ in 0..5000 {
///     ExplicitEuler.step(&mesh, &(), &mut state, 1.0e-4)?;
/// }
/// assert!((state.positions()[1].x - 0.01).abs() < 1.0e-4);
/// # Ok::<(), springmesh::Error>(())
/// ```
#[derive(Clone, Copy, Debug, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ExplicitEuler;

impl<const N: usize> Advance<N> for ExplicitEuler {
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
        s.compute_forces_with(mesh, loads, lengths);
        let sum = if refined {
            s.update_nodes::<false, true>(mesh, dt, dt)
        } else {
            s.update_nodes::<false, false>(mesh, dt, dt)
        };
        s.finish(sum)?;
        Ok(StepReport::default())
    }
}

super::refined::explicit_integrator!(
    [const N: usize] ExplicitEuler,
    |mesh, state| crate::stability::bounds(mesh, state).explicit_euler_step()
);

use super::refined::Advance;
use super::{begin, StepReport};
use crate::error::Error;
use crate::lengths::SpringLengths;
use crate::load::Load;
use crate::mesh::Mesh;
use crate::state::State;

/// Semi-implicit (symplectic) Euler: `v' = v + a(x, v) dt`, then `x' = x + v' dt`.
///
/// First order, but symplectic: undamped energy stays bounded for `dt < 2 / w`.
///
/// ```
/// use springmesh::mesh::MeshBuffer;
/// use springmesh::{Integrator, Loads, State, Vec3};
/// use springmesh::SemiImplicitEuler;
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
/// // Undamped: the energy stays within a few per cent of its start at w h = 0.06.
/// let e0 = state.energy(&mesh, &());
/// for _ in 0..10_000 {
///     SemiImplicitEuler.step(&mesh, &(), &mut state, 1.0e-3)?;
/// }
/// assert!((state.energy(&mesh, &()) - e0).abs() < 0.05 * e0);
/// # Ok::<(), springmesh::Error>(())
/// ```
#[derive(Clone, Copy, Debug, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SemiImplicitEuler;

impl<const N: usize> Advance<N> for SemiImplicitEuler {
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
            s.update_nodes::<true, true>(mesh, dt, dt)
        } else {
            s.update_nodes::<true, false>(mesh, dt, dt)
        };
        s.finish(sum)?;
        Ok(StepReport::default())
    }
}

super::refined::explicit_integrator!(
    [const N: usize] SemiImplicitEuler,
    |mesh, state| Some(crate::stability::bounds(mesh, state).symplectic_step())
);

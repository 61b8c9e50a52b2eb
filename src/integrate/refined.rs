//! [`Refined`]: an explicit integrator whose spring loop finds lengths without a square root
//! or a division ([`lengths`](crate::lengths)).

use super::{Integrator, StepReport};
use crate::error::Error;
use crate::lengths::{InverseLengths, SpringLengths};
use crate::load::Load;
use crate::mesh::Mesh;
use crate::state::State;

/// The body of an explicit step, with the springs' lengths found as `lengths` says.
pub(crate) trait Advance<const N: usize> {
    fn advance(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        state: &mut State<N>,
        dt: f32,
        lengths: SpringLengths<'_>,
    ) -> Result<StepReport, Error>;
}

/// `Integrator` for an explicit integrator: a step is its [`Advance`] with exact lengths, and
/// `$safe` its safe step, with the mesh and the state named as the closure names them.
macro_rules! explicit_integrator {
    ([$($gen:tt)*] $ty:ty, |$mesh:ident, $state:ident| $safe:expr) => {
        impl<$($gen)*> $crate::integrate::Integrator<N> for $ty {
            fn step(
                &mut self,
                mesh: &$crate::mesh::Mesh<'_>,
                loads: &dyn $crate::load::Load,
                state: &mut $crate::state::State<N>,
                dt: f32,
            ) -> Result<$crate::integrate::StepReport, $crate::error::Error> {
                use $crate::integrate::refined::Advance;
                self.advance(mesh, loads, state, dt, $crate::lengths::SpringLengths::Exact)
            }

            fn safe_step(
                &self,
                $mesh: &$crate::mesh::Mesh<'_>,
                $state: &mut $crate::state::State<N>,
            ) -> Option<f32> {
                $crate::integrate::usable_step($safe)
            }
        }
    };
}
pub(crate) use explicit_integrator;

/// The explicit integrators (explicit and semi-implicit Euler, Stormer and position Verlet):
/// one force evaluation a step, whose spring lengths can come from kept inverse lengths.
pub trait Explicit<const N: usize>: Integrator<N> {
    /// A step as [`Integrator::step`], each spring's length refined from `lengths` by fixed
    /// Newton steps instead of a square root and a division. Refused with
    /// `CapacityExceeded(Springs)`, nothing changed, when the mesh has more than `S` springs.
    fn step_refined<const S: usize>(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        state: &mut State<N>,
        lengths: &mut InverseLengths<S>,
        dt: f32,
    ) -> Result<StepReport, Error>;
}

impl<const N: usize, I: Advance<N> + Integrator<N>> Explicit<N> for I {
    fn step_refined<const S: usize>(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        state: &mut State<N>,
        lengths: &mut InverseLengths<S>,
        dt: f32,
    ) -> Result<StepReport, Error> {
        let report = self.advance(mesh, loads, state, dt, lengths.for_step(mesh, state)?);
        if report.is_ok() {
            lengths.kept(mesh, state);
        }
        report
    }
}

/// An explicit integrator `I` stepping with the kept inverse lengths of up to `S` springs:
/// the spring loop without `VSQRT` and `VDIV`, 4 bytes of RAM a spring. The forces differ
/// from the exact mode's by f32 rounding (see [`lengths`](crate::lengths)); the golden
/// hashes have rows of their own for it.
///
/// For cores whose square root and division stall, as the Cortex-M4F's 14-cycle `VSQRT` and
/// `VDIV` do: there it saves cycles though it runs more instructions. Where they are fast it
/// costs time: on x86-64, whose exact step takes SSE's square root four lanes at a time, it
/// is 1.4 to 1.6 times slower (`cargo bench --bench step -- position_verlet`); use the exact
/// step there.
///
/// ```
/// use springmesh::integrate::Refined;
/// use springmesh::PositionVerlet;
/// // In firmware, a `static`: all zero bits but the integrator's own.
/// static mut VERLET: Refined<PositionVerlet, 4674> = Refined::new(PositionVerlet);
/// ```
#[derive(Clone)]
pub struct Refined<I, const S: usize> {
    /// The integrator.
    pub integrator: I,
    /// The kept inverse lengths (1/m).
    pub lengths: InverseLengths<S>,
}

impl<I, const S: usize> Refined<I, S> {
    /// `integrator`, with no lengths kept yet. `const`, so it can live in a `static`.
    pub const fn new(integrator: I) -> Self {
        Refined {
            integrator,
            lengths: InverseLengths::new(),
        }
    }
}

impl<const N: usize, const S: usize, I: Explicit<N>> Integrator<N> for Refined<I, S> {
    fn step(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        state: &mut State<N>,
        dt: f32,
    ) -> Result<StepReport, Error> {
        self.integrator
            .step_refined(mesh, loads, state, &mut self.lengths, dt)
    }

    fn safe_step(&self, mesh: &Mesh<'_>, state: &mut State<N>) -> Option<f32> {
        self.integrator.safe_step(mesh, state)
    }
}

crate::summary::summary!("Refined", impl[I, const S: usize] Refined<I, S>, |r| {
    lengths: &r.lengths,
});

//! Integrators, and the step contract every one of them keeps.
//!
//! The contract of [`Integrator::step`]:
//! - Before anything changes, `dt` (s) is checked (finite, > 0 and at most [`MAX_STEP`]), the
//!   state against the mesh ([`Error::StateMismatch`]) and every point force of the loads
//!   (node in range, force finite). A refused step leaves the state untouched.
//! - The work is the same every step: loops run over the mesh's nodes and springs, the point
//!   forces set, and iteration counts fixed by the integrator's settings, never until a
//!   state-dependent condition holds.
//! - Pinned nodes (inverse mass 0) are never accelerated: at zero velocity they stay put.
//! - After the update every position and velocity is checked; a non-finite one returns
//!   [`Error::Diverged`] rather than handing NaN to the next step or to a haptic device.
//!
//! | integrator | order | work per step | stable for a spring of `w = sqrt(k/mu)` | scratch |
//! |---|---|---|---|---|
//! | [`ExplicitEuler`] | 1 | 1 force evaluation | never when undamped; `h <= 2 zeta / w` | none |
//! | [`SemiImplicitEuler`] | 1 | 1 force evaluation | `h < 2 / w` | none |
//! | [`StormerVerlet`] | 2 | 1 force evaluation | `h < 2 / w` | `12 N` |
//! | [`PositionVerlet`] | 2 | 1 force evaluation | `h < 2 / w` | none |
//! | [`ImplicitEuler`] | 1 | Newton x CG iterations, fixed | any step (linear springs), numerically damped | `68 N` |
//! | [`Pbd`] | 1 | 1 force evaluation + constraint sweeps | as semi-implicit Euler; constraints bound the strain | `12 N + 4 T` |
//! | [`Xpbd`] | 1 | constraint sweeps | any step, stiffness independent of step and sweeps | `12 N + 4 S + 4 T` |
//!
//! Each has a runnable example at its type. The four explicit ones ([`Explicit`]) also step
//! wrapped in [`Refined`], their spring lengths refined from the last step's instead of a
//! square root and a division ([`lengths`](crate::lengths)).

mod explicit_euler;
pub mod implicit_euler;
pub mod jacobian;
mod pbd;
pub mod position_based;
mod position_verlet;
mod refined;
mod semi_implicit_euler;
mod stormer_verlet;
mod xpbd;

pub use explicit_euler::ExplicitEuler;
pub use implicit_euler::{ImplicitEuler, NewtonSettings, NewtonStart, Termination};
pub use jacobian::Jacobian;
pub use pbd::{Pbd, PbdSettings};
pub use position_verlet::PositionVerlet;
pub use refined::{Explicit, Refined};
pub use semi_implicit_euler::SemiImplicitEuler;
pub use stormer_verlet::StormerVerlet;
pub use xpbd::Xpbd;

use crate::error::{Error, Param};
use crate::load::Load;
use crate::mesh::Mesh;
use crate::state::State;

/// The largest step (s) any integrator accepts: well past every usable explicit step of a
/// tissue model, and past the paper's implicit Euler step of 49 ms (its table 2.2.2).
pub const MAX_STEP: f32 = 1.0;

/// What a step reports beside its success. The explicit integrators report zeros.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct StepReport {
    /// Newton iterations taken.
    pub newton_iterations: u32,
    /// Conjugate-gradient iterations taken, summed over the Newton iterations (at most
    /// `MAX_NEWTON_ITERATIONS x MAX_CG_ITERATIONS` = 262,144: no saturation).
    pub cg_iterations: u32,
    /// Norm of the residual (N), where the method has one. Implicit Euler's: after its last
    /// Newton iteration under [`Termination::Tolerance`]; under [`Termination::FixedWork`],
    /// which does not evaluate the forces again only to report them, the one its last
    /// iteration solved.
    pub residual: f32,
}

/// A fixed-step time integrator for a [`State`] of at most `N` nodes.
///
/// A step reads the [`Mesh`] and the loads by shared reference and writes only the state (and
/// the integrator's own scratch), so the mesh can sit in flash and the loads belong to whoever
/// sets them.
pub trait Integrator<const N: usize> {
    /// Advances `state` on `mesh` under `loads` by `dt` seconds. See the module doc for the
    /// contract.
    fn step(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        state: &mut State<N>,
        dt: f32,
    ) -> Result<StepReport, Error>;

    /// A step (s) this integrator is stable at for `mesh` near the positions of `state`, from
    /// the Gershgorin bounds of [`stability`](crate::stability), and always one that
    /// [`check_step`] accepts (at most [`MAX_STEP`]). `None` where no step is guaranteed:
    /// explicit Euler with an undamped spring, or a mesh so stiff that its bound rounds below
    /// the smallest `f32`. Set-up work, `O(N + S)`; it uses the state's force buffer as
    /// scratch.
    fn safe_step(&self, mesh: &Mesh<'_>, state: &mut State<N>) -> Option<f32>;
}

/// A bound as a step that [`check_step`] accepts: longer than [`MAX_STEP`] is `MAX_STEP` (a
/// mesh so soft, or with no springs, that any step is stable); zero, below or NaN is `None`
/// (a mesh so stiff that its bound rounds to nothing).
#[inline(never)]
pub(crate) fn usable_step(bound: Option<f32>) -> Option<f32> {
    let dt = bound?;
    // Not `min`, which takes NaN for the other operand.
    let dt = if dt > MAX_STEP { MAX_STEP } else { dt };
    check_step(dt).is_ok().then_some(dt)
}

/// A borrowed integrator steps as the integrator does.
impl<const N: usize, I: Integrator<N> + ?Sized> Integrator<N> for &mut I {
    fn step(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        state: &mut State<N>,
        dt: f32,
    ) -> Result<StepReport, Error> {
        (**self).step(mesh, loads, state, dt)
    }

    fn safe_step(&self, mesh: &Mesh<'_>, state: &mut State<N>) -> Option<f32> {
        (**self).safe_step(mesh, state)
    }
}

/// The checks every step makes before it changes anything: the step size, the state against
/// the mesh, and every point force's node and value.
pub(crate) fn begin<const N: usize>(
    mesh: &Mesh<'_>,
    loads: &dyn Load,
    state: &State<N>,
    dt: f32,
) -> Result<(), Error> {
    check_step(dt)?;
    let n = mesh.node_count();
    if state.node_count() != n {
        return Err(Error::StateMismatch);
    }
    crate::error::finite_vec(loads.gravity(), Param::Force)?;
    let mut bad = None;
    loads.point_forces(&mut |i, f| {
        if bad.is_none() {
            if i as usize >= n {
                bad = Some(Error::IndexOutOfRange);
            } else if crate::error::finite_vec(f, Param::Force).is_err() {
                bad = Some(Error::NonFinite(Param::Force));
            }
        }
    });
    bad.map_or(Ok(()), Err)
}

/// Checks a step size (s) against the contract.
pub fn check_step(dt: f32) -> Result<(), Error> {
    if !dt.is_finite() {
        Err(Error::NonFinite(Param::TimeStep))
    } else if dt <= 0.0 {
        Err(Error::NonPositive(Param::TimeStep))
    } else if dt > MAX_STEP {
        Err(Error::OutOfRange(Param::TimeStep))
    } else {
        Ok(())
    }
}

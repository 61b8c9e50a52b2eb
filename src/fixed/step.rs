//! The fixed-point integrators: one step is a fixed list of passes, the springs' and then the
//! nodes', the same instructions whatever the state; only a failed range check (reported as
//! [`Error::Overflow`]), a moved node (its inverse lengths set again) or a change of method
//! (the positions moved half a step) adds work.

use super::format::{limit, GRAVITY_FRACTION_BITS};
use super::mesh::FixedMesh;
use super::state::FixedState;
use super::{node_loop, spring_loop};
use crate::error::{Error, Param};

/// A point force on a node, in the mesh's force units ([`FixedMesh::force`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FixedForce {
    /// The node.
    pub node: u16,
    /// The force (the mesh's force units), each component below 2^24.
    pub force: [i32; 3],
}

/// The fixed-point integrators, for steps of the mesh's `dt`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Method {
    /// Semi-implicit (symplectic) Euler: forces at `x`, then `v += a dt`, `x += v dt`.
    SemiImplicitEuler,
    /// Position Verlet: `x += v dt / 2`, forces there, `v += a dt`, `x += v dt / 2`. Its
    /// state is kept at the half step, where the next forces are taken, so that a step is
    /// semi-implicit Euler's passes; positions read from it are at the step.
    PositionVerlet,
}

impl Method {
    /// Advances `state` by one step of the mesh's `dt` under its gravity and the point
    /// `loads`. Refused, nothing changed: `StateMismatch` (the state was reset for another
    /// mesh), `IndexOutOfRange` (a load's node), `OutOfRange(Force)` (a load of 2^24 units or
    /// more). After the step, or before it when a node moved by
    /// [`set_position`](FixedState::set_position) left a spring below half its rest length:
    /// `Overflow { node }` when a value left its range (the ranges are in the
    /// [module doc](super) and in [`format`](super::format)); the state is then not to be
    /// used further without a reset.
    pub fn step<const N: usize, const S: usize>(
        self,
        mesh: &FixedMesh<'_>,
        loads: &[FixedForce],
        state: &mut FixedState<N, S>,
    ) -> Result<(), Error> {
        let n = state.nodes;
        if n != mesh.node_count() || state.springs != mesh.spring_count() {
            return Err(Error::StateMismatch);
        }
        for l in loads {
            if l.node as usize >= n {
                return Err(Error::IndexOutOfRange);
            }
            if l.force.iter().any(|c| c.unsigned_abs() >= 1 << 24) {
                return Err(Error::OutOfRange(Param::Force));
            }
        }
        // Position Verlet evaluates its forces half a step on: its state is kept there.
        let check_ahead = state.set_ahead(self == Method::PositionVerlet);
        if state.stale {
            if let Some(node) = state.refresh(mesh) {
                return Err(Error::Overflow { node });
            }
        }
        let mut g = [0i32; 3];
        let mut carry = state.carry;
        for c in 0..3 {
            let t = carry[c].wrapping_add(mesh.gravity[c]);
            g[c] = t >> GRAVITY_FRACTION_BITS;
            carry[c] = t & ((1 << GRAVITY_FRACTION_BITS) - 1);
        }
        let (nodes, r) = (&mut state.node[..n], &mut state.r[..mesh.spring_count()]);
        for l in loads {
            if let Some(node) = nodes.get_mut(l.node as usize) {
                for (a, b) in node.f.iter_mut().zip(l.force) {
                    *a = a.wrapping_add(b);
                }
            }
        }
        // SAFETY: a FixedMesh comes only from a conversion, which checked every spring's
        // nodes against its node count; the state holds exactly that many (checked above).
        #[allow(unsafe_code)]
        let check_s = unsafe { spring_loop::accumulate(mesh.springs, nodes, r, mesh.shift) };
        let check_n = node_loop::kick_drift(mesh.weights, nodes, g, mesh.extra);
        state.carry = carry;
        if check_s >> 16 != 0 {
            let node = spring_loop::first_out_of_range(mesh.springs, nodes, r, mesh.shift);
            return Err(Error::Overflow {
                node: node.unwrap_or(0),
            });
        }
        if (check_n | check_ahead) >> 31 != 0 {
            let limit = limit(mesh.extra);
            let node = nodes.iter().position(|node| {
                node.x
                    .iter()
                    .chain(&node.h)
                    .any(|c| c.unsigned_abs() >= limit)
            });
            return Err(Error::Overflow {
                node: node.unwrap_or(0) as u16,
            });
        }
        Ok(())
    }
}

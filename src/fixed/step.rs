//! The fixed-point integrators: one step is a fixed list of passes over the nodes and the
//! springs, the same instructions whatever the state; only a failed range check (reported as
//! [`Error::Overflow`]) or a moved node (its inverse lengths set again) adds work.

use super::mesh::FixedMesh;
use super::state::FixedState;
use super::{node_loop, spring_loop};
use crate::error::{Error, Param};

/// A point force on a node, in the mesh's force units ([`FixedMesh::force`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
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
    /// Position Verlet: `x += v dt / 2`, forces there, `v += a dt`, `x += v dt / 2`.
    PositionVerlet,
}

impl Method {
    /// Advances `state` by one step of the mesh's `dt` under its gravity and the point
    /// `loads`. Refused, nothing changed: `StateMismatch` (the state was reset for another
    /// mesh), `IndexOutOfRange` (a load's node), `OutOfRange(Force)` (a load of 2^24 units or
    /// more). After the step: `Overflow { node }` when a value left its range (the ranges are
    /// in the [module doc](super) and in [`format`](super::format)); the state is then not to
    /// be used further without a reset.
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
        if state.stale {
            state.refresh(mesh);
        }
        let mut g = [0i32; 3];
        let mut carry = state.carry;
        for c in 0..3 {
            let t = carry[c].wrapping_add(mesh.gravity[c]);
            g[c] = t >> super::format::GRAVITY_FRACTION_BITS;
            carry[c] = t & ((1 << super::format::GRAVITY_FRACTION_BITS) - 1);
        }
        let s = mesh.spring_count();
        let (x, h, f) = (&mut state.x[..n], &mut state.h[..n], &mut state.f[..n]);
        let r = &mut state.r[..s];
        let mut check_x = 0u32;
        if self == Method::PositionVerlet {
            check_x |= node_loop::drift(x, h, mesh.extra);
        }
        for l in loads {
            if let Some(fl) = f.get_mut(l.node as usize) {
                for (a, b) in fl.iter_mut().zip(l.force) {
                    *a = a.wrapping_add(b);
                }
            }
        }
        // SAFETY: a FixedMesh comes only from a conversion, which checked every spring's
        // nodes against its node count; x, h and f hold exactly that many (checked above).
        #[allow(unsafe_code)]
        let check_s = unsafe { spring_loop::accumulate(mesh.springs, x, f, r, mesh.shift) };
        let h_limit = 1i32 << (12 + mesh.shift + mesh.extra).min(30);
        let (w, e) = (mesh.weights, mesh.extra);
        let drifts = match self {
            Method::SemiImplicitEuler => node_loop::kick_drift::<2>(w, x, h, f, g, h_limit, e),
            Method::PositionVerlet => node_loop::kick_drift::<1>(w, x, h, f, g, h_limit, e),
        };
        check_x |= drifts.0;
        state.carry = carry;
        let h_bad = drifts.1 >> (13 + mesh.shift + mesh.extra).min(31) != 0;
        if check_s >> 16 != 0 {
            let node = spring_loop::first_out_of_range(mesh.springs, x, r, mesh.shift);
            return Err(Error::Overflow {
                node: node.unwrap_or(0),
            });
        }
        if check_x >> 31 != 0 || h_bad {
            let node = x.iter().zip(h.iter()).position(|(x, hh)| {
                x.iter()
                    .any(|c| c.unsigned_abs() >= super::format::POSITION_LIMIT as u32)
                    || hh.iter().any(|c| c.unsigned_abs() >= h_limit as u32)
            });
            return Err(Error::Overflow {
                node: node.unwrap_or(0) as u16,
            });
        }
        Ok(())
    }
}

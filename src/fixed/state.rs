//! The fixed-point state: each node's position, half-step displacement and force sum in one
//! record (the node pass walks one pointer), and each spring's kept inverse length. `36 N + 4
//! S` bytes and a few words.

use super::format::{self, pow2, to_fixed, INVERSE_BITS, POSITION_BITS};
use super::mesh::FixedMesh;
use crate::error::{Error, Param};
use crate::math::Vec3;

/// A node as a step keeps it: 36 bytes, in the order the node pass reads them (the spring
/// loop reads `x` at byte 0 and adds into `f` at byte 24 of the record).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct FixedNode {
    /// Position (2^-24 m): at the step's start, or half a step on when the state is
    /// [`ahead`](FixedState::ahead).
    pub(crate) x: [i32; 3],
    /// Half-step displacement `v dt / 2` (2^-(24 + E) m).
    pub(crate) h: [i32; 3],
    /// Force sum (the mesh's force units), zero between steps.
    pub(crate) f: [i32; 3],
}

/// What a fixed-point step advances.
pub struct FixedState<const N: usize, const S: usize> {
    /// The nodes.
    pub(crate) node: [FixedNode; N],
    /// Inverse lengths `2^27 / l'` (`l'` in the mesh's length units), one a spring.
    pub(crate) r: [u32; S],
    /// Gravity's fraction carried from step to step (2^-8 half-step units, `[0, 2^8)`).
    pub(crate) carry: [i32; 3],
    pub(crate) nodes: usize,
    pub(crate) springs: usize,
    /// The half-step displacements' extra bits `E` of the mesh the state was reset for.
    pub(crate) extra: u32,
    /// The inverse lengths must be set exactly before the next step (a node was moved).
    pub(crate) stale: bool,
    /// The positions are kept half a step on, `x + h`, as position Verlet evaluates its
    /// forces there: its two half drifts of a step and the first of the next are then one
    /// drift `x += 2 h`, the same node pass as semi-implicit Euler's. Reading a position takes
    /// the half step back off.
    pub(crate) ahead: bool,
}

/// `h` (2^-(24 + E) m) in position units (2^-24 m), rounded half up, as the node pass rounds:
/// `E` at least 1.
pub(crate) fn half_drift(h: i32, extra: u32) -> i32 {
    let e = extra.clamp(1, 16);
    (h >> e).wrapping_add((h >> (e - 1)) & 1)
}

impl<const N: usize, const S: usize> Default for FixedState<N, S> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const S: usize> FixedState<N, S> {
    /// Empty (`const`, all zero bits: a `static` needs no load image).
    pub const fn new() -> Self {
        FixedState {
            node: [FixedNode {
                x: [0; 3],
                h: [0; 3],
                f: [0; 3],
            }; N],
            r: [0; S],
            carry: [0; 3],
            nodes: 0,
            springs: 0,
            extra: 0,
            stale: false,
            ahead: false,
        }
    }

    /// Bytes of RAM, for sizing a chip.
    pub const BYTES: usize = core::mem::size_of::<Self>();

    /// At rest at the mesh's rest positions, every inverse length set from its rest length.
    /// `CapacityExceeded` when the mesh does not fit.
    pub fn reset(&mut self, mesh: &FixedMesh<'_>) -> Result<(), Error> {
        let (n, s) = (mesh.node_count(), mesh.spring_count());
        if n > N {
            return Err(Error::CapacityExceeded(crate::error::Capacity::Nodes));
        }
        if s > S {
            return Err(Error::CapacityExceeded(crate::error::Capacity::Springs));
        }
        for (node, &x) in self.node.iter_mut().zip(mesh.rest) {
            *node = FixedNode {
                x,
                h: [0; 3],
                f: [0; 3],
            };
        }
        for (r, sp) in self.r.iter_mut().zip(mesh.springs) {
            let l = (sp.rest as u32).max(1);
            *r = ((1u32 << INVERSE_BITS) + l / 2) / l;
        }
        self.carry = [0; 3];
        self.nodes = n;
        self.springs = s;
        self.extra = mesh.extra;
        self.stale = false;
        self.ahead = false;
        Ok(())
    }

    /// Nodes.
    pub fn node_count(&self) -> usize {
        self.nodes
    }

    /// Node `i`'s position (m); zero past the last node.
    pub fn position(&self, i: u16) -> Vec3 {
        let p = self.fixed_position(i);
        Vec3::new(
            format::metres(p[0]),
            format::metres(p[1]),
            format::metres(p[2]),
        )
    }

    /// Node `i`'s position in fixed point (2^-24 m); zero past the last node.
    pub fn fixed_position(&self, i: u16) -> [i32; 3] {
        self.get(i).map_or([0; 3], |n| self.at_step(n))
    }

    /// Node `i`'s half-step displacement `v dt / 2` in fixed point (2^-(24 + E) m, `E` the
    /// mesh's [`half_step_extra`](FixedMesh::half_step_extra)); zero past the last node.
    pub fn fixed_half_step(&self, i: u16) -> [i32; 3] {
        self.get(i).map_or([0; 3], |n| n.h)
    }

    fn get(&self, i: u16) -> Option<&FixedNode> {
        self.node.get(..self.nodes)?.get(i as usize)
    }

    fn get_mut(&mut self, i: u16) -> Option<&mut FixedNode> {
        self.node.get_mut(..self.nodes)?.get_mut(i as usize)
    }

    /// A node's position at the step, the half step taken off when the state is ahead.
    fn at_step(&self, n: &FixedNode) -> [i32; 3] {
        let back = |c: usize| match self.ahead {
            true => half_drift(n.h[c], self.extra),
            false => 0,
        };
        [0, 1, 2].map(|c| n.x[c].wrapping_sub(back(c)))
    }

    /// Moves every position half a step on (`ahead`) or back; returns the positions' check
    /// word (as the node pass's). A step runs it only when the method changes.
    pub(crate) fn set_ahead(&mut self, ahead: bool) -> u32 {
        let mut check = 0;
        if ahead != self.ahead {
            let e = self.extra;
            for n in self.node[..self.nodes].iter_mut() {
                for c in 0..3 {
                    let d = half_drift(n.h[c], e);
                    n.x[c] = match ahead {
                        true => n.x[c].wrapping_add(d),
                        false => n.x[c].wrapping_sub(d),
                    };
                    check |= n.x[c].wrapping_add(super::format::POSITION_LIMIT) as u32;
                }
            }
            self.ahead = ahead;
        }
        check
    }

    /// Node `i`'s velocity (m/s) on `mesh`; zero past the last node.
    pub fn velocity(&self, i: u16, mesh: &FixedMesh<'_>) -> Vec3 {
        let h = self.fixed_half_step(i);
        let k = 2.0 / mesh.dt * pow2(-POSITION_BITS - mesh.extra as i32);
        Vec3::new(h[0] as f32 * k, h[1] as f32 * k, h[2] as f32 * k)
    }

    /// Moves node `i` to `p` (m). Its springs' inverse lengths are set exactly before the
    /// next step. `IndexOutOfRange`, or `OutOfRange(Position)` beyond +-64 m; nothing changes
    /// then.
    pub fn set_position(&mut self, i: u16, p: Vec3) -> Result<(), Error> {
        let q = [p.x, p.y, p.z].map(format::position);
        let [Some(a), Some(b), Some(c)] = q else {
            return Err(Error::OutOfRange(Param::Position));
        };
        let (ahead, e) = (self.ahead, self.extra);
        let n = self.get_mut(i).ok_or(Error::IndexOutOfRange)?;
        let on = |c: usize| if ahead { half_drift(n.h[c], e) } else { 0 };
        n.x = [
            a.wrapping_add(on(0)),
            b.wrapping_add(on(1)),
            c.wrapping_add(on(2)),
        ];
        self.stale = true;
        Ok(())
    }

    /// Sets node `i`'s velocity to `v` (m/s) on `mesh`. `IndexOutOfRange`, or
    /// `OutOfRange(Velocity)` when `v dt / 2` leaves the format; nothing changes then.
    pub fn set_velocity(&mut self, i: u16, v: Vec3, mesh: &FixedMesh<'_>) -> Result<(), Error> {
        let bits = POSITION_BITS + mesh.extra as i32;
        let q = [v.x, v.y, v.z].map(|c| {
            to_fixed(0.5 * c * mesh.dt, bits)
                .filter(|h| h.unsigned_abs() < format::limit(mesh.extra))
        });
        let [Some(a), Some(b), Some(c)] = q else {
            return Err(Error::OutOfRange(Param::Velocity));
        };
        let (ahead, e) = (self.ahead, self.extra);
        let n = self.get_mut(i).ok_or(Error::IndexOutOfRange)?;
        let h = [a, b, c];
        if ahead {
            for ((x, &new), &old) in n.x.iter_mut().zip(&h).zip(&n.h) {
                let moved = half_drift(new, e).wrapping_sub(half_drift(old, e));
                *x = x.wrapping_add(moved);
            }
        }
        n.h = h;
        // Ahead, the positions moved: their inverse lengths are set again.
        self.stale |= ahead;
        Ok(())
    }

    /// The largest distance (m) of a node from its rest position.
    pub fn max_displacement(&self, mesh: &FixedMesh<'_>) -> f32 {
        self.node[..self.nodes]
            .iter()
            .zip(mesh.rest)
            .map(|(n, r)| {
                let x = self.at_step(n);
                let d = [0, 1, 2].map(|c| format::metres(x[c].wrapping_sub(r[c])));
                Vec3::new(d[0], d[1], d[2]).length()
            })
            .fold(0.0, f32::max)
    }

    /// Sets every inverse length exactly from the positions: an integer square root (16
    /// fixed iterations) and a division a spring. Run by a step after `set_position`.
    /// Returns the lower node of the first spring now shorter than 2^11 length units (an
    /// inverse length of 2^16 or more): below half of any rest length, and out of the spring
    /// loop's range, whose Newton step would wrap. A step ends a spring only within it (its
    /// check bounds `rest R` below 2^28 with rest lengths of 2^12 or more), so only a moved
    /// node brings one in.
    pub(crate) fn refresh(&mut self, mesh: &FixedMesh<'_>) -> Option<u16> {
        let last = self.nodes.saturating_sub(1);
        let mut short = None;
        for (r, sp) in self.r.iter_mut().zip(mesh.springs) {
            let (a, b) = (
                self.node[(sp.i() as usize).min(last)].x,
                self.node[(sp.j() as usize).min(last)].x,
            );
            let l = format::length_units(a, b, mesh.shift).max(1);
            *r = (((1u64 << INVERSE_BITS) + l / 2) / l).min(u32::MAX as u64) as u32;
            if *r >> 16 != 0 && short.is_none() {
                short = Some(sp.i().min(sp.j()));
            }
        }
        self.stale = short.is_some();
        short
    }
}

crate::summary::summary!("FixedState", impl[const N: usize, const S: usize] FixedState<N, S>, |s| {
    nodes: s.nodes,
    springs: s.springs,
    node_capacity: N,
    spring_capacity: S,
});

//! The fixed-point state: positions, half-step displacements, the force sums and each
//! spring's kept inverse length. `36 N + 4 S` bytes and a few words.

use super::format::{self, pow2, to_fixed, INVERSE_BITS, POSITION_BITS};
use super::mesh::FixedMesh;
use crate::error::{Error, Param};
use crate::math::Vec3;

/// What a fixed-point step advances.
pub struct FixedState<const N: usize, const S: usize> {
    /// Positions (2^-24 m).
    pub(crate) x: [[i32; 3]; N],
    /// Half-step displacements `v dt / 2` (2^-(24 + E) m).
    pub(crate) h: [[i32; 3]; N],
    /// Force sums (the mesh's force units), zero between steps.
    pub(crate) f: [[i32; 3]; N],
    /// Inverse lengths `2^27 / l'` (`l'` in the mesh's length units), one a spring.
    pub(crate) r: [u32; S],
    /// Gravity's fraction carried from step to step (2^-8 half-step units, `[0, 2^8)`).
    pub(crate) carry: [i32; 3],
    pub(crate) nodes: usize,
    pub(crate) springs: usize,
    /// The inverse lengths must be set exactly before the next step (a node was moved).
    pub(crate) stale: bool,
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
            x: [[0; 3]; N],
            h: [[0; 3]; N],
            f: [[0; 3]; N],
            r: [0; S],
            carry: [0; 3],
            nodes: 0,
            springs: 0,
            stale: false,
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
        self.x[..n].copy_from_slice(mesh.rest);
        self.h[..n].fill([0; 3]);
        self.f[..n].fill([0; 3]);
        for (r, sp) in self.r.iter_mut().zip(mesh.springs) {
            let l = (sp.rest as u32).max(1);
            *r = ((1u32 << INVERSE_BITS) + l / 2) / l;
        }
        self.carry = [0; 3];
        self.nodes = n;
        self.springs = s;
        self.stale = false;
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
        self.x
            .get(..self.nodes)
            .and_then(|x| x.get(i as usize))
            .copied()
            .unwrap_or([0; 3])
    }

    /// Node `i`'s half-step displacement `v dt / 2` in fixed point (2^-(24 + E) m, `E` the
    /// mesh's [`half_step_extra`](FixedMesh::half_step_extra)); zero past the last node.
    pub fn fixed_half_step(&self, i: u16) -> [i32; 3] {
        self.h
            .get(..self.nodes)
            .and_then(|h| h.get(i as usize))
            .copied()
            .unwrap_or([0; 3])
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
        let x = self
            .x
            .get_mut(..self.nodes)
            .and_then(|x| x.get_mut(i as usize))
            .ok_or(Error::IndexOutOfRange)?;
        *x = [a, b, c];
        self.stale = true;
        Ok(())
    }

    /// Sets node `i`'s velocity to `v` (m/s) on `mesh`. `IndexOutOfRange`, or
    /// `OutOfRange(Velocity)` when `v dt / 2` leaves the format; nothing changes then.
    pub fn set_velocity(&mut self, i: u16, v: Vec3, mesh: &FixedMesh<'_>) -> Result<(), Error> {
        let bits = POSITION_BITS + mesh.extra as i32;
        let q = [v.x, v.y, v.z].map(|c| to_fixed(0.5 * c * mesh.dt, bits));
        let [Some(a), Some(b), Some(c)] = q else {
            return Err(Error::OutOfRange(Param::Velocity));
        };
        let h = self
            .h
            .get_mut(..self.nodes)
            .and_then(|h| h.get_mut(i as usize))
            .ok_or(Error::IndexOutOfRange)?;
        *h = [a, b, c];
        Ok(())
    }

    /// The largest distance (m) of a node from its rest position.
    pub fn max_displacement(&self, mesh: &FixedMesh<'_>) -> f32 {
        self.x[..self.nodes]
            .iter()
            .zip(mesh.rest)
            .map(|(x, r)| {
                let d = [0, 1, 2].map(|c| format::metres(x[c].wrapping_sub(r[c])));
                Vec3::new(d[0], d[1], d[2]).length()
            })
            .fold(0.0, f32::max)
    }

    /// Sets every inverse length exactly from the positions: an integer square root (16
    /// fixed iterations) and a division a spring. Run by a step after `set_position`.
    pub(crate) fn refresh(&mut self, mesh: &FixedMesh<'_>) {
        let last = self.nodes.saturating_sub(1);
        for (r, sp) in self.r.iter_mut().zip(mesh.springs) {
            let (a, b) = (
                self.x[(sp.i() as usize).min(last)],
                self.x[(sp.j() as usize).min(last)],
            );
            let l = format::length_units(a, b, mesh.shift).max(1);
            *r = (((1u64 << INVERSE_BITS) + l / 2) / l).min(u32::MAX as u64) as u32;
        }
        self.stale = false;
    }
}

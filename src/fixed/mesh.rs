//! The fixed-point mesh: a [`Mesh`] and a time step converted once into integer tables
//! ([`FixedBuffer`]), lent to the steps as a [`FixedMesh`].

use super::format::{
    self, log2_floor, pow2, to_fixed, COEFFICIENT_BITS, MAX_HALF_STEP_EXTRA, POSITION_BITS,
};
use crate::error::{Capacity, Error, Param};
use crate::math::Vec3;
use crate::mesh::Mesh;

/// A spring in fixed point: 12 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FixedSpring {
    /// First node, as the byte offset of its 36-byte record in the state: 36 times its index
    /// (so a node index is at most 1,819).
    pub i_offset: u16,
    /// Second node, as `i_offset`.
    pub j_offset: u16,
    /// Rest length in the mesh's length units (2^(S - 24) m): in `[2^12, 2^14)`.
    pub rest: u16,
    /// `k dt^2` (kg) times 2^kappa: below 2^15.
    pub stiffness: u16,
    /// `c dt` (kg) times 2^kappa: below 2^15.
    pub damping: u16,
    /// Padding, zero.
    pub pad: u16,
}

impl FixedSpring {
    /// First node.
    pub fn i(&self) -> u16 {
        self.i_offset / NODE_BYTES
    }

    /// Second node.
    pub fn j(&self) -> u16 {
        self.j_offset / NODE_BYTES
    }
}

/// A node's weight: a force sum `f` (in the mesh's force units) moves its half-step
/// displacement by `f mantissa / 2^16` units, rounded; 0 for a
/// pinned node. 4 bytes, read by the node pass as one word.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FixedWeight {
    /// `dt^2 / (2 m)` in the mesh's units times 2^16: below 2^16, the lightest node's at
    /// least 2^15 and every free node's at least 2^8; 0 when pinned. One scale for the whole
    /// mesh, so that the step needs no shift a node.
    pub mantissa: u16,
    /// 0xffff for a free node, 0 for a pinned one: sign-extended, the mask that keeps a
    /// pinned node still under gravity, set once here rather than found every step.
    pub free: u16,
}

/// The converted tables a fixed-point step reads, borrowed from a [`FixedBuffer`]: only a
/// conversion makes one, so its springs' nodes are below its node count.
#[derive(Clone, Copy)]
pub struct FixedMesh<'a> {
    pub(crate) springs: &'a [FixedSpring],
    pub(crate) weights: &'a [FixedWeight],
    /// Rest positions (2^-24 m).
    pub(crate) rest: &'a [[i32; 3]],
    /// Length shift `S`: a spring's vector in length units is its vector in position units
    /// shifted right by `S`.
    pub(crate) shift: u32,
    /// The half-step displacements' extra fraction bits `E` (2^-(24 + E) m).
    pub(crate) extra: u32,
    /// Gravity's change of a free node's half-step displacement each step, in 2^-8 of its
    /// units.
    pub(crate) gravity: [i32; 3],
    /// The step (s) the tables were converted for.
    pub dt: f32,
    /// Force units a newton, for point loads.
    pub(crate) force_scale: f32,
}

impl FixedMesh<'_> {
    /// The springs.
    pub fn springs(&self) -> &[FixedSpring] {
        self.springs
    }

    /// One weight a node.
    pub fn weights(&self) -> &[FixedWeight] {
        self.weights
    }

    /// Rest positions (2^-24 m).
    pub fn rest_positions(&self) -> &[[i32; 3]] {
        self.rest
    }

    /// The length shift `S` (see [`format`](super::format)).
    pub fn shift(&self) -> u32 {
        self.shift
    }

    /// The half-step displacements' extra fraction bits `E`: their unit is 2^-(24 + E) m.
    pub fn half_step_extra(&self) -> u32 {
        self.extra
    }

    /// Nodes.
    pub fn node_count(&self) -> usize {
        self.rest.len()
    }

    /// Springs.
    pub fn spring_count(&self) -> usize {
        self.springs.len()
    }

    /// A force (N) in the mesh's force units, or `None` if it does not fit.
    pub fn force(&self, newtons: f32) -> Option<i32> {
        to_fixed(newtons * self.force_scale, 0)
    }
}

/// Fixed-capacity storage for a converted mesh of up to `N` nodes and `S` springs: 24 bytes
/// a node and 12 a spring.
pub struct FixedBuffer<const N: usize, const S: usize> {
    springs: [FixedSpring; S],
    weights: [FixedWeight; N],
    rest: [[i32; 3]; N],
    nodes: usize,
    spring_count: usize,
    shift: u32,
    extra: u32,
    gravity: [i32; 3],
    dt: f32,
    force_scale: f32,
}

impl<const N: usize, const S: usize> Default for FixedBuffer<N, S> {
    fn default() -> Self {
        Self::new()
    }
}

/// Bytes of a node's record in the state ([`FixedState`](super::FixedState)).
const NODE_BYTES: u16 = 36;

/// The largest length shift `S`: the longest rest length below 256 m (2^(8 + 24 - 13)).
const MAX_SHIFT: i32 = 18;

/// Nodes of a fixed-point mesh, at most: a spring keeps its nodes' byte offsets in `u16`.
pub const MAX_NODES: usize = 1820;

/// Springs at one node, at most: a node's force sum of that many springs at their range's
/// end still fits in `i32`.
pub const MAX_DEGREE: usize = 32;

impl<const N: usize, const S: usize> FixedBuffer<N, S> {
    /// Empty storage (`const`, for a `static`).
    pub const fn new() -> Self {
        FixedBuffer {
            springs: [FixedSpring {
                i_offset: 0,
                j_offset: 0,
                rest: 0,
                stiffness: 0,
                damping: 0,
                pad: 0,
            }; S],
            weights: [FixedWeight {
                mantissa: 0,
                free: 0,
            }; N],
            rest: [[0; 3]; N],
            nodes: 0,
            spring_count: 0,
            shift: 0,
            extra: 0,
            gravity: [0; 3],
            dt: 0.0,
            force_scale: 0.0,
        }
    }

    /// The converted tables.
    pub fn mesh(&self) -> FixedMesh<'_> {
        FixedMesh {
            springs: &self.springs[..self.spring_count],
            weights: &self.weights[..self.nodes],
            rest: &self.rest[..self.nodes],
            shift: self.shift,
            extra: self.extra,
            gravity: self.gravity,
            dt: self.dt,
            force_scale: self.force_scale,
        }
    }

    /// Converts `mesh` for steps of `dt` (s) under `gravity` (m/s^2). On any error the
    /// buffer is left as it was:
    /// - `CapacityExceeded` (nodes, also above [`MAX_NODES`]; springs; `NodeDegree` above
    ///   [`MAX_DEGREE`] springs);
    /// - `NonPositive(TimeStep)`, `NonFinite(Force)` for gravity;
    /// - `OutOfRange(Position)` for a node beyond +-64 m; `OutOfRange(RestLength)` for a
    ///   spring shorter than a quarter of the longest, one of 256 m or more, or a repulsive
    ///   spring (not supported);
    /// - `OutOfRange(Stiffness)`, `OutOfRange(Mass)` when a coefficient or a weight falls
    ///   outside its format (a step far too small or too large for the springs and masses).
    ///
    /// ```
    /// use springmesh::fixed::{FixedBuffer, FixedState, Method};
    /// use springmesh::mesh::{MeshBuffer, SquareMesh, SpringParams};
    /// use springmesh::Vec3;
    /// const SQUARE: SquareMesh = SquareMesh::uniform(6, 4, 0.01, 0.024, SpringParams { stiffness: 40.0, damping: 0.02 });
    /// let mut b: MeshBuffer<24, { SQUARE.spring_count() }> = MeshBuffer::new();
    /// SQUARE.build(&mut b)?;
    /// SQUARE.pin_left_edge(&mut b)?;
    /// let mut fixed: FixedBuffer<24, { SQUARE.spring_count() }> = FixedBuffer::new();
    /// fixed.convert(&b.mesh(), 1.0e-3, Vec3::new(0.0, -9.81, 0.0))?;
    /// let mut state: FixedState<24, { SQUARE.spring_count() }> = FixedState::new();
    /// state.reset(&fixed.mesh())?;
    /// for _ in 0..100 {
    ///     Method::PositionVerlet.step(&fixed.mesh(), &[], &mut state)?;
    /// }
    /// assert!(state.position(23).y < -0.001); // the free corner sags
    /// // A step of 0 is refused, the buffer as it was.
    /// assert!(fixed.convert(&b.mesh(), 0.0, Vec3::ZERO).is_err());
    /// assert_eq!(fixed.mesh().dt, 1.0e-3);
    /// # Ok::<(), springmesh::Error>(())
    /// ```
    pub fn convert(&mut self, mesh: &Mesh<'_>, dt: f32, gravity: Vec3) -> Result<(), Error> {
        let (n, s) = (mesh.node_count(), mesh.spring_count());
        if n > N || n > MAX_NODES {
            return Err(Error::CapacityExceeded(Capacity::Nodes));
        }
        if s > S {
            return Err(Error::CapacityExceeded(Capacity::Springs));
        }
        crate::error::positive(dt, Param::TimeStep)?;
        if !(gravity.x.is_finite() && gravity.y.is_finite() && gravity.z.is_finite()) {
            return Err(Error::NonFinite(Param::Force));
        }
        if mesh.repulsive_spring_count() > 0 {
            return Err(Error::OutOfRange(Param::RestLength));
        }
        // Everything is checked before anything is written.
        let mut degree = [0u8; N];
        let mut longest = 0.0f32;
        let mut coefficient = 0.0f32;
        for sp in mesh.springs() {
            for end in [sp.i(), sp.j()] {
                if end as usize >= n {
                    return Err(Error::IndexOutOfRange);
                }
                let d = degree.get_mut(end as usize).ok_or(Error::IndexOutOfRange)?;
                *d = d.saturating_add(1);
                if *d as usize > MAX_DEGREE {
                    return Err(Error::CapacityExceeded(Capacity::NodeDegree));
                }
            }
            longest = longest.max(sp.rest_length());
            coefficient = coefficient
                .max(sp.stiffness() * dt * dt)
                .max(sp.damping() * dt);
        }
        for p in mesh.rest_positions() {
            for c in [p.x, p.y, p.z] {
                format::position(c).ok_or(Error::OutOfRange(Param::Position))?;
            }
        }
        // The longest rest length in [2^13, 2^14) length units.
        let shift = if s == 0 {
            0
        } else {
            (log2_floor(longest) + POSITION_BITS - 13).max(0)
        };
        // Nodes within +-64 m are at most 222 m apart (shift 18): a longer rest length is a
        // spring no position in range can relax.
        if shift > MAX_SHIFT {
            return Err(Error::OutOfRange(Param::RestLength));
        }
        let length_scale = POSITION_BITS - shift;
        let kappa = if coefficient > 0.0 {
            COEFFICIENT_BITS as i32 - 1 - log2_floor(coefficient)
        } else {
            0
        };
        let fixed_rest = |i: u16| {
            let p = mesh
                .rest_positions()
                .get(i as usize)
                .copied()
                .unwrap_or(Vec3::ZERO);
            [p.x, p.y, p.z].map(|c| format::position(c).unwrap_or(0))
        };
        // A rest length in length units is what the spring loop measures at the rest
        // positions, so that a mesh at rest feels no force from the rounding of its lengths;
        // the spring's own rest length may differ from its nodes' distance (a prestressed
        // mesh), and then it is taken in its own right.
        let rest_units = |sp: &crate::spring::Spring| -> i32 {
            let from_nodes =
                format::length_units(fixed_rest(sp.i()), fixed_rest(sp.j()), shift as u32);
            let own = to_fixed(sp.rest_length(), length_scale).unwrap_or(0);
            if (from_nodes as i64 - own as i64).abs() <= 2 {
                from_nodes as i32
            } else {
                own
            }
        };
        for sp in mesh.springs() {
            let rest = rest_units(sp);
            if !(1 << 12..1 << 14).contains(&rest) {
                return Err(Error::OutOfRange(Param::RestLength));
            }
            for c in [sp.stiffness() * dt * dt, sp.damping() * dt] {
                if !(0..=1 << COEFFICIENT_BITS).contains(&to_fixed(c, kappa).unwrap_or(-1)) {
                    return Err(Error::OutOfRange(Param::Stiffness));
                }
            }
        }
        // dH = f 2^(9 + E + S - kappa) / m, in half-step units (2^-(24 + E) m): E as large
        // as the lightest node's weight allows, its mantissa below 2^16.
        let base = 9 + shift - kappa;
        let mut lightest = 0.0f32;
        for &w in mesh.inverse_masses() {
            if !(w.is_finite() && w >= 0.0) {
                return Err(Error::OutOfRange(Param::Mass));
            }
            lightest = lightest.max(w);
        }
        let y = lightest * pow2(base);
        if !(y.is_finite() && y > 0.0) {
            return Err(Error::OutOfRange(Param::Mass));
        }
        let mut extra = (-1 - log2_floor(y)).min(MAX_HALF_STEP_EXTRA);
        if to_fixed(y, extra + 16).is_some_and(|m| m >= 1 << 16) {
            extra -= 1;
        }
        if extra < 1 {
            return Err(Error::OutOfRange(Param::Mass));
        }
        let unit = base + extra;
        for &w in mesh.inverse_masses() {
            weight(w, unit).ok_or(Error::OutOfRange(Param::Mass))?;
        }
        let g = [gravity.x, gravity.y, gravity.z]
            .map(|a| to_fixed(0.5 * a * dt * dt, POSITION_BITS + extra + 8));
        let [Some(gx), Some(gy), Some(gz)] = g else {
            return Err(Error::OutOfRange(Param::Force));
        };
        let force_scale = dt * dt * pow2(14 + kappa - shift);

        for (out, sp) in self.springs.iter_mut().zip(mesh.springs()) {
            *out = FixedSpring {
                i_offset: NODE_BYTES * sp.i(),
                j_offset: NODE_BYTES * sp.j(),
                rest: rest_units(sp) as u16,
                stiffness: to_fixed(sp.stiffness() * dt * dt, kappa).unwrap_or(0) as u16,
                damping: to_fixed(sp.damping() * dt, kappa).unwrap_or(0) as u16,
                pad: 0,
            };
        }
        for (out, &w) in self.weights.iter_mut().zip(mesh.inverse_masses()) {
            *out = weight(w, unit).unwrap_or_default();
        }
        for (out, p) in self.rest.iter_mut().zip(mesh.rest_positions()) {
            *out = [p.x, p.y, p.z].map(|c| format::position(c).unwrap_or(0));
        }
        self.nodes = n;
        self.spring_count = s;
        self.shift = shift as u32;
        self.extra = extra as u32;
        self.gravity = [gx, gy, gz];
        self.dt = dt;
        self.force_scale = force_scale;
        Ok(())
    }
}

/// The weight of a node of inverse mass `w` (1/kg) for `dH = f 2^unit w`, or `None` when it
/// leaves the format.
fn weight(w: f32, unit: i32) -> Option<FixedWeight> {
    if w == 0.0 {
        return Some(FixedWeight::default());
    }
    let m = to_fixed(w * pow2(unit), 16)?;
    if !(1 << 8..1 << 16).contains(&m) {
        return None;
    }
    Some(FixedWeight {
        mantissa: m as u16,
        free: 0xffff,
    })
}

crate::summary::summary!("FixedMesh", impl['a] FixedMesh<'a>, |m| {
    nodes: m.weights.len(),
    springs: m.springs.len(),
    shift: m.shift,
    dt: m.dt,
});

crate::summary::summary!("FixedBuffer", impl[const N: usize, const S: usize] FixedBuffer<N, S>, |b| {
    nodes: b.nodes,
    springs: b.spring_count,
    node_capacity: N,
    spring_capacity: S,
});

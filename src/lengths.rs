//! Spring lengths without a square root or a division: each spring's inverse length kept from
//! step to step ([`InverseLengths`]) and refined by a fixed number of Newton steps, for the
//! explicit integrators wrapped in [`Refined`](crate::integrate::Refined).
//!
//! On a Cortex-M4F, `VSQRT.F32` and `VDIV.F32` take 14 cycles each and stall the FPU: 28 of the
//! exact spring loop's roughly 113 cycles a spring. Newton's step for `r = 1 / sqrt(a)`,
//! `r' = r (3/2 - a r^2 / 2)`, is four 1-cycle FPU instructions, and from last step's value
//! it starts close: a spring whose length changed by the fraction `e` in a step starts at
//! relative error `e`, and each Newton step takes it to `1.5 e^2 + 0.5 e^3`: with
//! [`NEWTON_STEPS`] = 2, `3.4 e^4`, which is f32's own rounding (6e-8) for a change of 1.2% in
//! a step and 2e-5 for 5%. `host-tests/tests/refined.rs` runs the liver lattices at 1 kHz with
//! a probe pushing in and out at 0.5 m/s and bounds the difference from the exact mode's
//! forces at 1e-5 of the largest force (it finds under 5e-6); it prints the largest change of
//! a spring's length in one step it met. A third step would cost 4 cycles a spring and
//! reach f32's rounding up to a 6% change a step.
//!
//! The same work every step: the Newton steps are fixed. The inverse lengths are set exactly
//! (square root and division) only on a step that finds them stale: the first, and the first
//! after the mesh was edited, a velocity set, a node moved or another integrator stepped the
//! state.

use crate::error::{Capacity, Error};
use crate::math::{sqrt, Vec3};
use crate::mesh::Mesh;
use crate::state::State;

/// Newton steps a spring, every step.
pub const NEWTON_STEPS: usize = 2;

/// Added to `l^2` (m^2) before the Newton steps: `r` tends to `1 / sqrt(l^2 + 1e-24)`, which is
/// `1 / l` to f32 precision for any length above 4 nm and stays finite (1e12 1/m) for a
/// collapsed spring, which then exerts no force (`n = d r = 0`).
pub const SOFTENING: f32 = 1.0e-24;

/// The kept inverse lengths (1/m) of up to `S` springs: `4 S` bytes of RAM and a few words.
///
/// ```
/// use springmesh::lengths::InverseLengths;
/// use springmesh::integrate::Refined;
/// use springmesh::mesh::MeshBuffer;
/// use springmesh::{Integrator, PositionVerlet, State, Vec3};
/// let mut b: MeshBuffer<2, 1> = MeshBuffer::new();
/// b.add_node(Vec3::ZERO, 1.0)?;
/// b.add_node(Vec3::new(0.01, 0.0, 0.0), 0.01)?;
/// b.add_spring(0, 1, 40.0, 0.0)?;
/// b.pin(0)?;
/// let mesh = b.mesh();
/// let mut state: State<2> = State::new();
/// state.reset(&mesh)?;
/// state.set_position(1, Vec3::new(0.011, 0.0, 0.0))?;
/// // A `static` in firmware: `Refined::new` is `const`.
/// let mut verlet: Refined<PositionVerlet, 1> = Refined::new(PositionVerlet);
/// for _ in 0..100 {
///     verlet.step(&mesh, &(), &mut state, 1.0e-3)?;
/// }
/// let l = state.positions()[1].x;
/// assert!(l > 0.009 && l < 0.011);
/// // A mesh of more springs than the lengths hold is refused, the state untouched.
/// let mut small: Refined<PositionVerlet, 0> = Refined::new(PositionVerlet);
/// assert!(small.step(&mesh, &(), &mut state, 1.0e-3).is_err());
/// # Ok::<(), springmesh::Error>(())
/// ```
#[derive(Clone)]
pub struct InverseLengths<const S: usize> {
    /// Inverse lengths (1/m), one a spring in the mesh's order.
    inv: [f32; S],
    /// The state's revision and placement, and the mesh's revision, after the last step
    /// that kept them; `None` before the first.
    stamp: Option<(u32, u32, u32)>,
}

impl<const S: usize> Default for InverseLengths<S> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const S: usize> InverseLengths<S> {
    /// None kept yet. `const`, all zero bits.
    pub const fn new() -> Self {
        InverseLengths {
            inv: [0.0; S],
            stamp: None,
        }
    }

    /// Bytes of RAM, for sizing a chip.
    pub const BYTES: usize = core::mem::size_of::<Self>();

    /// Forgets the kept lengths: the next step sets them exactly.
    pub fn forget(&mut self) {
        self.stamp = None;
    }

    /// Sets the inverse lengths exactly for `state` on `mesh` now (a square root and a
    /// division a spring), so that the next step does only its fixed refinement: a firmware
    /// calls it before its timer starts, where the first step would otherwise run long.
    /// `CapacityExceeded(Springs)` when the mesh has more springs than `S`, `StateMismatch`
    /// when the state was reset for another mesh; nothing changes then.
    ///
    /// ```
    /// use springmesh::lengths::InverseLengths;
    /// use springmesh::mesh::MeshBuffer;
    /// use springmesh::{Error, State, Vec3};
    /// let mut b: MeshBuffer<2, 1> = MeshBuffer::new();
    /// b.add_node(Vec3::ZERO, 0.01)?;
    /// b.add_node(Vec3::new(0.01, 0.0, 0.0), 0.01)?;
    /// b.add_spring(0, 1, 40.0, 0.0)?;
    /// let mut state: State<2> = State::new();
    /// state.reset(&b.mesh())?;
    /// let mut lengths: InverseLengths<1> = InverseLengths::new();
    /// lengths.prepare(&b.mesh(), &state)?;
    /// let mut none: InverseLengths<0> = InverseLengths::new();
    /// assert!(none.prepare(&b.mesh(), &state).is_err());
    /// let other: State<2> = State::new();
    /// assert_eq!(lengths.prepare(&b.mesh(), &other), Err(Error::StateMismatch));
    /// # Ok::<(), springmesh::Error>(())
    /// ```
    pub fn prepare<const N: usize>(
        &mut self,
        mesh: &Mesh<'_>,
        state: &State<N>,
    ) -> Result<(), Error> {
        if state.node_count() != mesh.node_count() {
            return Err(Error::StateMismatch);
        }
        let inv = self
            .inv
            .get_mut(..mesh.spring_count())
            .ok_or(Error::CapacityExceeded(Capacity::Springs))?;
        set_exactly(inv, mesh, state.positions());
        self.kept(mesh, state);
        Ok(())
    }

    /// The lengths for a step of `state` on `mesh`, or `CapacityExceeded(Springs)` when the
    /// mesh has more springs than `S`.
    pub(crate) fn for_step<const N: usize>(
        &mut self,
        mesh: &Mesh<'_>,
        state: &State<N>,
    ) -> Result<SpringLengths<'_>, Error> {
        let s = mesh.spring_count();
        if s > S {
            return Err(Error::CapacityExceeded(Capacity::Springs));
        }
        let fresh = self.stamp == Some(stamp(mesh, state));
        Ok(SpringLengths::Refined {
            inv: &mut self.inv[..s],
            fresh,
        })
    }

    /// Marks the lengths as those of `state` after a step that kept them.
    pub(crate) fn kept<const N: usize>(&mut self, mesh: &Mesh<'_>, state: &State<N>) {
        self.stamp = Some(stamp(mesh, state));
    }
}

fn stamp<const N: usize>(mesh: &Mesh<'_>, state: &State<N>) -> (u32, u32, u32) {
    (state.revision, state.placement, mesh.revision)
}

/// How a force evaluation finds the springs' lengths.
pub(crate) enum SpringLengths<'a> {
    /// `VSQRT` and `VDIV` (or the host's root and division), every spring.
    Exact,
    /// From the kept inverse lengths, one a spring; `fresh` when they belong to the
    /// positions the step starts from.
    Refined { inv: &'a mut [f32], fresh: bool },
}

/// The inverse length (1/m) of a spring whose squared length is `l2` (m^2), refined from
/// `r`: [`NEWTON_STEPS`] Newton steps, then the magnitude (an overshoot past a sign change
/// comes back positive and converges on the next step).
#[inline(always)]
pub(crate) fn refine(l2: f32, mut r: f32) -> f32 {
    let h = 0.5 * (l2 + SOFTENING);
    for _ in 0..NEWTON_STEPS {
        r = r * (1.5 - h * (r * r));
    }
    r.abs()
}

/// Sets every inverse length exactly from positions `x` (m), where the kept ones are stale.
pub(crate) fn set_exactly(inv: &mut [f32], mesh: &Mesh<'_>, x: &[Vec3]) {
    for (r, s) in inv.iter_mut().zip(mesh.springs()) {
        let at = |i: u16| x.get(i as usize).copied().unwrap_or(Vec3::ZERO);
        let d = at(s.j) - at(s.i);
        *r = 1.0 / sqrt(d.length_squared() + SOFTENING);
    }
}

crate::summary::summary!("InverseLengths", impl[const S: usize] InverseLengths<S>, |l| {
    kept: l.stamp.is_some(),
    capacity: S,
});

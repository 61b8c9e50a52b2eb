//! The haptic coupling inside the implicit step's solve: a stiffness in its matrix, not an
//! explicit force.
//!
//! An explicit step takes a coupling of at most a node's mass times `4 / h^2`
//! ([`stability::max_coupling_stiffness`](crate::stability::max_coupling_stiffness)): about
//! 120 N/m on the coarse lobe at 1 ms. [`ImplicitEuler::step_coupled`] instead solves the
//! coupling with the mesh, so its stiffness is the device's to choose (kN/m, bounded by the
//! device port), at any step.
//!
//! The coupling is a spring-damper of stiffness `k` (N/m) and damper `c` (N s/m) from the
//! contact point `X` to the anchor `A` (the tool's deepest point), along the contact's outward
//! normal `n`, pushing only and at most the device's limit `f_max` (N): on the mesh,
//! `F = -n clamp(k n.(X - A) + c n.(V - V_A), 0, f_max)`. The limit is inside the solve, so
//! the device gets exactly the opposite of what the mesh got, and never more than `f_max`.
//! The contact point moves with its patch, `X = X0 + sum_a s_a (x_a - x0_a)`, and node `a`
//! gets `s_a F`: the same shares both ways, so the coupling's stiffness `k s s^T (x) n n^T`
//! is symmetric and joins `M + h D + h^2 K` in conjugate gradients. While it pushes, it is
//! in the matrix; where the mesh has moved away from the anchor, it is out, as a repulsive
//! spring past its rest length is.
//!
//! [`ImplicitEuler::step_coupled`]: crate::integrate::ImplicitEuler::step_coupled

use crate::error::{finite_vec, non_negative, positive, Capacity, Error, Param};
use crate::force_limit::LIMIT_RANGE;
use crate::math::Vec3;
use crate::state::State;

/// A node of the coupling's patch.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Share {
    /// The node.
    pub node: u16,
    /// Its share (1) of the contact point's motion and of the force; the shares sum to 1.
    pub share: f32,
    /// Its position (m) when the coupling was set: the contact point moves by the patch's
    /// displacement from there.
    pub start: Vec3,
}

/// The contact of one tick, for [`ImplicitCoupling::set`]: where, along which normal, to
/// which anchor.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct CouplingContact {
    /// The contact point on the surface (m).
    pub point: Vec3,
    /// The surface's outward normal there (unit, or any length: it is normalised).
    pub normal: Vec3,
    /// Where the coupling pulls the contact point to (m): the tool's deepest point.
    pub anchor: Vec3,
    /// The anchor's velocity (m/s), for the damper.
    pub anchor_velocity: Vec3,
    /// Coupling stiffness (N/m), >= 0.
    pub stiffness: f32,
    /// Coupling damping (N s/m), >= 0.
    pub damping: f32,
    /// The largest push (N): the device's force limit, within
    /// [`LIMIT_RANGE`].
    pub max_force: f32,
}

/// A coupling of up to `G` patch nodes, for [`ImplicitEuler::step_coupled`]. Empty until
/// [`set`](Self::set): an empty coupling adds nothing.
///
/// [`ImplicitEuler::step_coupled`]: crate::integrate::ImplicitEuler::step_coupled
///
/// ```
/// use springmesh::contact::{CouplingContact, ImplicitCoupling};
/// use springmesh::mesh::MeshBuffer;
/// use springmesh::{ImplicitEuler, State, Vec3};
/// // A 10 g node on a 40 N/m spring to a pinned node, pressed by a 2 kN/m coupling 1 mm in:
/// // at 10 ms, 500 times the explicit step's ceiling.
/// let mut b: MeshBuffer<2, 1> = MeshBuffer::new();
/// b.add_node(Vec3::ZERO, 1.0)?;
/// b.add_node(Vec3::new(0.0, 0.0, 0.01), 0.01)?;
/// b.add_spring(0, 1, 40.0, 0.1)?;
/// b.pin(0)?;
/// let mesh = b.mesh();
/// let mut state: State<2> = State::new();
/// state.reset(&mesh)?;
/// let contact = CouplingContact {
///     point: Vec3::new(0.0, 0.0, 0.01),
///     normal: Vec3::new(0.0, 0.0, 1.0),
///     anchor: Vec3::new(0.0, 0.0, 0.009),
///     anchor_velocity: Vec3::ZERO,
///     stiffness: 2000.0,
///     damping: 0.0,
///     max_force: 5.0,
/// };
/// let mut coupling: ImplicitCoupling<1> = ImplicitCoupling::new();
/// coupling.set(&state, &[(1, 1.0)], contact)?;
/// let mut ie: ImplicitEuler<2> = ImplicitEuler::new();
/// for _ in 0..100 {
///     ie.step_coupled(&mesh, &(), &mut state, 0.01, &coupling)?;
/// }
/// // The spring and the coupling in series: 1 mm shared as 2000 : 40.
/// let f = coupling.force(state.positions(), state.velocities());
/// assert!((f.z + 1.0e-3 * 40.0 * 2000.0 / 2040.0).abs() < 1.0e-3);
/// # Ok::<(), springmesh::Error>(())
/// ```
#[derive(Clone)]
pub struct ImplicitCoupling<const G: usize> {
    /// All `G` slots: past `len`, zero shares, which the step runs through all the same, so
    /// that its work does not depend on the patch.
    slots: [Share; G],
    len: usize,
    contact: CouplingContact,
}

/// An unused slot: no share of anything.
const EMPTY_SLOT: Share = Share {
    node: 0,
    share: 0.0,
    start: Vec3::ZERO,
};

impl<const G: usize> Default for ImplicitCoupling<G> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const G: usize> ImplicitCoupling<G> {
    /// An empty coupling. `const`.
    pub const fn new() -> Self {
        ImplicitCoupling {
            slots: [EMPTY_SLOT; G],
            len: 0,
            contact: CouplingContact {
                point: Vec3::ZERO,
                normal: Vec3::ZERO,
                anchor: Vec3::ZERO,
                anchor_velocity: Vec3::ZERO,
                stiffness: 0.0,
                damping: 0.0,
                max_force: 0.0,
            },
        }
    }

    /// Couples the patch `(node, share)` of `state` through `contact`. The shares are
    /// normalised to sum to 1. Refused, and the coupling left as it was, for a node past the
    /// state's, more than `G` nodes, a share negative or not finite or all zero, a normal of
    /// zero length, a contact value not finite or negative, or a force limit outside
    /// [`LIMIT_RANGE`].
    pub fn set<const N: usize>(
        &mut self,
        state: &State<N>,
        patch: &[(u16, f32)],
        contact: CouplingContact,
    ) -> Result<(), Error> {
        if patch.len() > G {
            return Err(Error::CapacityExceeded(Capacity::Coupling));
        }
        let contact = checked(contact)?;
        let mut total = 0.0;
        for &(i, s) in patch {
            non_negative(s, Param::Weight)?;
            if i as usize >= state.node_count() {
                return Err(Error::IndexOutOfRange);
            }
            total += s;
        }
        if total <= 0.0 || !total.is_finite() {
            return Err(Error::OutOfRange(Param::Weight));
        }
        for (k, slot) in self.slots.iter_mut().enumerate() {
            *slot = match patch.get(k) {
                Some(&(node, s)) => Share {
                    node,
                    share: s / total,
                    start: state
                        .positions()
                        .get(node as usize)
                        .copied()
                        .unwrap_or(Vec3::ZERO),
                },
                None => EMPTY_SLOT,
            };
        }
        self.len = patch.len();
        self.contact = contact;
        Ok(())
    }

    /// Uncouples: the next steps add nothing, and the force is zero (the steps run through
    /// the `G` empty slots all the same).
    pub fn clear(&mut self) {
        *self = Self::new();
    }

    /// Moves the anchor (m) and its velocity (m/s), the patch kept: the tool moved and the
    /// proxy has no new contact. Refused, and the coupling left as it was, for a value not
    /// finite.
    pub fn re_anchor(&mut self, anchor: Vec3, velocity: Vec3) -> Result<(), Error> {
        finite_vec(anchor, Param::Position)?;
        finite_vec(velocity, Param::Velocity)?;
        self.contact.anchor = anchor;
        self.contact.anchor_velocity = velocity;
        Ok(())
    }

    /// How far (m) `anchor` is out from the contact point, with the nodes at `x`, along the
    /// normal: positive while a tool whose deepest point is `anchor` is clear of the surface,
    /// negative while it presses in.
    pub fn clearance(&self, x: &[Vec3], anchor: Vec3) -> f32 {
        self.contact.normal.dot(anchor - self.point(x))
    }

    /// The contact point (m) with the nodes at `x`: where it was set, moved by its patch's
    /// displacement since. A pass over all `G` slots (an unused one adds zero), so that its
    /// work does not follow the patch.
    pub fn point(&self, x: &[Vec3]) -> Vec3 {
        let mut point = self.contact.point;
        for s in &self.slots {
            if let Some(xi) = x.get(s.node as usize) {
                point += (*xi - s.start) * s.share;
            }
        }
        point
    }

    /// The contact point's velocity (m/s) with the nodes moving at `v`: its patch's, by the
    /// shares, over all `G` slots as [`point`](Self::point).
    pub fn point_velocity(&self, v: &[Vec3]) -> Vec3 {
        let mut velocity = Vec3::ZERO;
        for s in &self.slots {
            if let Some(vi) = v.get(s.node as usize) {
                velocity += *vi * s.share;
            }
        }
        velocity
    }

    /// The patch.
    pub fn shares(&self) -> &[Share] {
        self.slots.get(..self.len).unwrap_or(&[])
    }

    /// All `G` slots: the patch, then unused ones of share 0 on node 0.
    pub(crate) fn slots(&self) -> &[Share; G] {
        &self.slots
    }

    /// The contact it was set with (its normal normalised).
    pub fn contact(&self) -> CouplingContact {
        self.contact
    }

    /// The coupling's force on the mesh (N) with the nodes at `x` (m) moving at `v` (m/s):
    /// `s_a` times it on each patch node. Zero when empty or not pushing.
    pub fn force(&self, x: &[Vec3], v: &[Vec3]) -> Vec3 {
        self.view().force(x, v)
    }

    /// Whether every node of the patch is below `nodes`: a pass over all `G` slots (unused
    /// ones name node 0), so that the check's work does not follow the patch either.
    pub(crate) fn fits(&self, nodes: usize) -> bool {
        self.slots
            .iter()
            .fold(nodes > 0, |ok, s| ok & ((s.node as usize) < nodes))
    }

    /// The coupling as the step reads it.
    pub(crate) fn view(&self) -> View<'_> {
        View {
            shares: &self.slots,
            contact: &self.contact,
        }
    }
}

/// `contact` with its normal normalised, or the refusal of [`ImplicitCoupling::set`] for a
/// value not finite or negative, a normal of zero length, or a force limit outside
/// [`LIMIT_RANGE`].
pub(crate) fn checked(contact: CouplingContact) -> Result<CouplingContact, Error> {
    for v in [
        contact.point,
        contact.normal,
        contact.anchor,
        contact.anchor_velocity,
    ] {
        finite_vec(v, Param::Position)?;
    }
    non_negative(contact.stiffness, Param::Stiffness)?;
    non_negative(contact.damping, Param::Damping)?;
    positive(contact.max_force, Param::Limit)?;
    if !(LIMIT_RANGE.0..=LIMIT_RANGE.1).contains(&contact.max_force) {
        return Err(Error::OutOfRange(Param::Limit));
    }
    let length = contact.normal.length();
    if length <= 0.0 || !length.is_finite() {
        return Err(Error::OutOfRange(Param::Position));
    }
    Ok(CouplingContact {
        normal: contact.normal * (1.0 / length),
        ..contact
    })
}

/// A coupling of any capacity, lent to the step: every slot, used or not.
#[derive(Clone, Copy)]
pub(crate) struct View<'a> {
    shares: &'a [Share],
    contact: &'a CouplingContact,
}

impl View<'_> {
    /// No coupling.
    pub(crate) const EMPTY: View<'static> = View {
        shares: &[],
        contact: &ImplicitCoupling::<0>::new().contact,
    };

    /// The push `k n.(X - A) + c n.(V - V_A)` (N) toward the inside, before its clamp at 0.
    fn push(&self, x: &[Vec3], v: &[Vec3]) -> f32 {
        let c = self.contact;
        let (mut dx, mut vv) = (Vec3::ZERO, Vec3::ZERO);
        for s in self.shares {
            let i = s.node as usize;
            if let (Some(xi), Some(vi)) = (x.get(i), v.get(i)) {
                dx += (*xi - s.start) * s.share;
                vv += *vi * s.share;
            }
        }
        let n = c.normal;
        c.stiffness * n.dot(c.point + dx - c.anchor) + c.damping * n.dot(vv - c.anchor_velocity)
    }

    /// The force on the mesh (N): the push clamped to `[0, f_max]`, less 4 ulps (so that the
    /// unit normal's own rounding cannot carry the force's length past `f_max`).
    pub(crate) fn force(&self, x: &[Vec3], v: &[Vec3]) -> Vec3 {
        let push = self.push(x, v);
        let max = self.limit();
        // Two selects, not an if-else chain: the same instructions whichever side the push
        // is on.
        let push = if push > max { max } else { push };
        let push = if push > 0.0 { push } else { 0.0 };
        -self.contact.normal * push
    }

    /// The push's largest value (N).
    fn limit(&self) -> f32 {
        self.contact.max_force * (1.0 - 4.0 * f32::EPSILON)
    }

    /// 1 while the coupling pushes at `x`, `v`, else 0: a factor, not a branch around the
    /// work. At its limit too: there the force does not change with the positions, but a
    /// Newton step that drops the coupling's stiffness where the prediction, the tool a step
    /// ahead of the mesh, is over the limit lets the patch run free under the limited push,
    /// and two iterations do not bring it back (a 0.3 m/s tap on the 3.5 kPa lobe threw it
    /// 8 mm out). Kept in, the step only converges more slowly onto the same equilibrium.
    fn on(&self, x: &[Vec3], v: &[Vec3]) -> f32 {
        if self.push(x, v) > 0.0 {
            1.0
        } else {
            0.0
        }
    }

    /// Adds `s_a F` to each patch node's force (N).
    pub(crate) fn add_forces(&self, x: &[Vec3], v: &[Vec3], f: &mut [Vec3]) {
        let total = self.force(x, v);
        for s in self.shares {
            if let Some(fi) = f.get_mut(s.node as usize) {
                *fi += total * s.share;
            }
        }
    }

    /// `q += (h^2 k + h c) s (n n^T s^T p)` while the coupling pushes at `x`, `v`: its part of
    /// `J p`. `coeffs` is `(h^2, h)`.
    pub(crate) fn add_product(
        &self,
        x: &[Vec3],
        v: &[Vec3],
        coeffs: (f32, f32),
        p: &[Vec3],
        q: &mut [Vec3],
    ) {
        let n = self.contact.normal;
        let mut along = 0.0;
        for s in self.shares {
            if let Some(pi) = p.get(s.node as usize) {
                along += s.share * n.dot(*pi);
            }
        }
        let gain =
            (coeffs.0 * self.contact.stiffness + coeffs.1 * self.contact.damping) * self.on(x, v);
        for s in self.shares {
            if let Some(qi) = q.get_mut(s.node as usize) {
                *qi += n * (gain * s.share * along);
            }
        }
    }

    /// Adds `(h^2 k + h c) s_a^2` (kg) to each patch node's preconditioner entry, where it is
    /// not a pinned node's 0.
    pub(crate) fn add_diagonal(&self, coeffs: (f32, f32), diag: &mut [f32]) {
        let gain = coeffs.0 * self.contact.stiffness + coeffs.1 * self.contact.damping;
        for s in self.shares {
            if let Some(d) = diag.get_mut(s.node as usize) {
                if *d != 0.0 {
                    *d += gain * s.share * s.share;
                }
            }
        }
    }
}

crate::summary::summary!("ImplicitCoupling", impl[const G: usize] ImplicitCoupling<G>, |c| {
    nodes: c.len,
    capacity: G,
    contact: c.contact,
});

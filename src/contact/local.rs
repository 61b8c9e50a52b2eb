//! The contact as the haptic loop sees it between mesh steps: a local model the mesh computes
//! at its own rate and the device's loop solves at its.
//!
//! A mesh stepped at 10 ms cannot drive a device at 10 ms: a sampled 2 kN/m contact needs
//! `b > K T / 2` of device damping, 10 N s/m at 10 ms. So each mesh step leaves a
//! [`LocalContact`]: its contact point as it would lie with no push (the free point), the
//! normal there, and the mesh's compliance `W` (m/N) along it from the step's own matrix
//! ([`ImplicitEuler::compliance`]). Each haptic tick then solves the device's coupling in
//! series with that compliance for the tool where it is now:
//!
//! `P = clamp((k d + c d') / (1 + k W), 0, f_max)`, `d = n.(X_free - A)`,
//!
//! with `A` the tool's deepest point, `d'` the rate at which it closes on the free point, and
//! the device pushed out along `n` by `P`: the spring `k` and the tissue's `1 / W` in series.
//! At the tool position the mesh step used, `P` is the push the step applied (the free point is
//! built so), and the next step couples the mesh to the tool's latest position. This is SOFA's
//! LCPForceFeedback (the simulation stores the contact and its compliance; the haptic thread
//! re-solves it), after Cavusoglu and Tendick (2000) and Duriez et al. (2006), for one contact
//! along its normal: a few dozen flops a tick, whatever the mesh.
//!
//! [`ImplicitEuler::compliance`]: crate::integrate::ImplicitEuler::compliance

use crate::contact::coupling::{checked, CouplingContact, ImplicitCoupling};
use crate::error::{finite_vec, non_negative, Error, Param};
use crate::integrate::{ImplicitEuler, Jacobian};
use crate::math::Vec3;
use crate::mesh::Mesh;
use crate::port::Law;
use crate::state::State;

/// The contact a mesh step hands the haptic loop: empty (no force) until a step or a first
/// touch fills it.
///
/// ```
/// use springmesh::contact::{CouplingContact, LocalContact};
/// use springmesh::Vec3;
/// // A surface point of 200 N/m (5 mm/N) under a 2 kN/m coupling, pressed 1 mm in.
/// let contact = CouplingContact {
///     point: Vec3::ZERO,
///     normal: Vec3::new(0.0, 0.0, 1.0),
///     anchor: Vec3::ZERO,
///     anchor_velocity: Vec3::ZERO,
///     stiffness: 2000.0,
///     damping: 0.0,
///     max_force: 5.0,
/// };
/// let local = LocalContact::touching(contact, 0.005)?;
/// let f = local.force(Vec3::new(0.0, 0.0, -0.001), Vec3::ZERO)?;
/// // In series: 1 / (1 / 2000 + 0.005) N/m, 181.8 N/m.
/// assert!((f.z - 0.001 / (1.0 / 2000.0 + 0.005)).abs() < 1.0e-6);
/// // Clear of the surface: no force.
/// assert_eq!(local.force(Vec3::new(0.0, 0.0, 0.001), Vec3::ZERO)?, Vec3::ZERO);
/// # Ok::<(), springmesh::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct LocalContact {
    /// The contact point with no push (m): where the mesh would hold it.
    free_point: Vec3,
    /// The free point's velocity (m/s) at the step's end, for the damper.
    free_velocity: Vec3,
    /// The outward unit normal there; zero when empty.
    normal: Vec3,
    /// The mesh's compliance along the normal (m/N).
    compliance: f32,
    /// Coupling stiffness (N/m).
    stiffness: f32,
    /// Coupling damping (N s/m).
    damping: f32,
    /// The largest push (N), less 4 ulps.
    max_push: f32,
}

impl Default for LocalContact {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl LocalContact {
    /// No contact: every tick's force is zero.
    pub const EMPTY: LocalContact = LocalContact {
        free_point: Vec3::ZERO,
        free_velocity: Vec3::ZERO,
        normal: Vec3::ZERO,
        compliance: 0.0,
        stiffness: 0.0,
        damping: 0.0,
        max_push: 0.0,
    };

    /// The model after a mesh step with `coupling` in its solve (`ie` the step's own
    /// integrator, `h` its step in s): the compliance by [`ImplicitEuler::compliance`] (one
    /// CG solve, matrix-free, the same work in contact or not), the free point the contact
    /// point moved back by what the push at the step's end pressed it in. An empty coupling
    /// gives [`EMPTY`](Self::EMPTY).
    pub fn after_step<const N: usize, const G: usize>(
        ie: &mut ImplicitEuler<N>,
        mesh: &Mesh<'_>,
        state: &State<N>,
        h: f32,
        coupling: &ImplicitCoupling<G>,
    ) -> Result<Self, Error> {
        let compliance = ie.compliance(mesh, state, h, coupling);
        Self::from_step(compliance, state, coupling)
    }

    /// [`after_step`](Self::after_step) after an
    /// [`ImplicitEuler::step_assembled`]: the compliance by
    /// [`ImplicitEuler::compliance_assembled`] on the step's own matrix, a fraction of the
    /// matrix-free solve's work. Refused with [`Error::Unconfigured`] unless the Jacobian
    /// was set up for this mesh.
    pub fn after_assembled_step<const N: usize, const G: usize, const S: usize, const T: usize>(
        ie: &mut ImplicitEuler<N>,
        mesh: &Mesh<'_>,
        state: &State<N>,
        h: f32,
        system: (&ImplicitCoupling<G>, &mut Jacobian<N, S, T>),
    ) -> Result<Self, Error> {
        let compliance = ie.compliance_assembled(mesh, state, h, (system.0, &mut *system.1))?;
        Self::from_step(compliance, state, system.0)
    }

    fn from_step<const N: usize, const G: usize>(
        compliance: f32,
        state: &State<N>,
        coupling: &ImplicitCoupling<G>,
    ) -> Result<Self, Error> {
        if coupling.shares().is_empty() {
            return Ok(Self::EMPTY);
        }
        let (x, v) = (state.positions(), state.velocities());
        let c = coupling.contact();
        let push = -c.normal.dot(coupling.force(x, v));
        let free_point = coupling.point(x) + c.normal * (compliance * push);
        let free_velocity = coupling.point_velocity(v);
        if !compliance.is_finite() {
            return Err(Error::NonFinite(Param::Compliance));
        }
        finite_vec(free_point, Param::Position)?;
        finite_vec(free_velocity, Param::Velocity)?;
        Ok(LocalContact {
            free_point,
            free_velocity,
            // J is positive definite: below 0 only by CG's round-off.
            compliance: if compliance > 0.0 { compliance } else { 0.0 },
            ..Self::touching(c, 0.0)?
        })
    }

    /// The model of a first touch between mesh steps: the surface at `contact`'s point as it
    /// lies, giving by `compliance` (m/N; a step's, or 0 for a rigid surface until the next
    /// step). Refused for a value not finite, a negative compliance, stiffness or damping, a
    /// normal of zero length, or a force limit outside
    /// [`LIMIT_RANGE`](crate::force_limit::LIMIT_RANGE).
    pub fn touching(contact: CouplingContact, compliance: f32) -> Result<Self, Error> {
        let contact = checked(contact)?;
        non_negative(compliance, Param::Compliance)?;
        Ok(LocalContact {
            free_point: contact.point,
            free_velocity: Vec3::ZERO,
            normal: contact.normal,
            compliance,
            stiffness: contact.stiffness,
            damping: contact.damping,
            max_push: contact.max_force * (1.0 - 4.0 * f32::EPSILON),
        })
    }

    /// The device's force (N) for the tool's deepest point at `anchor` (m), moving at
    /// `anchor_velocity` (m/s): along the outward normal, the coupling and the mesh's
    /// compliance in series, pushing only and at most the force limit. The same instructions
    /// in contact or not. Refused for a value not finite.
    pub fn force(&self, anchor: Vec3, anchor_velocity: Vec3) -> Result<Vec3, Error> {
        finite_vec(anchor, Param::Position)?;
        finite_vec(anchor_velocity, Param::Velocity)?;
        let n = self.normal;
        let depth = n.dot(self.free_point - anchor);
        let closing = n.dot(self.free_velocity - anchor_velocity);
        let push = (self.stiffness * depth + self.damping * closing)
            / (1.0 + self.stiffness * self.compliance);
        let push = if push > self.max_push {
            self.max_push
        } else {
            push
        };
        let push = if push > 0.0 { push } else { 0.0 };
        Ok(n * push)
    }

    /// The contact point (m) under a device force `force` (N): the free point pressed in by
    /// the compliance, where the surface is drawn.
    pub fn point_under(&self, force: Vec3) -> Vec3 {
        self.free_point - self.normal * (self.compliance * self.normal.dot(force))
    }

    /// Whether a contact is held (a step or a touch filled the model).
    pub fn is_touching(&self) -> bool {
        self.normal != Vec3::ZERO
    }

    /// The outward unit normal (zero when empty).
    pub fn normal(&self) -> Vec3 {
        self.normal
    }

    /// The mesh's compliance along the normal (m/N).
    pub fn compliance(&self) -> f32 {
        self.compliance
    }

    /// The coupling's stiffness (N/m).
    pub fn stiffness(&self) -> f32 {
        self.stiffness
    }

    /// The coupling's damping (N s/m).
    pub fn damping(&self) -> f32 {
        self.damping
    }

    /// The free contact point (m).
    pub fn free_point(&self) -> Vec3 {
        self.free_point
    }

    /// The coupling the device feels through this model, for the port.
    pub(crate) fn law(&self) -> Law {
        let series = 1.0 / (1.0 + self.stiffness() * self.compliance());
        Law {
            stiffness: self.stiffness() * series,
            damping: self.damping() * series,
        }
    }
}

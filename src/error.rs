//! The one error type. Each variant is either a bad input, refused before anything changed, or
//! a divergence detected after a step.

use core::fmt;

/// Which input a parameter error is about. More may come: match with a wildcard.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Param {
    /// A node mass (kg) or total mesh mass (kg).
    Mass,
    /// Mesh spacing (m).
    Spacing,
    /// Spring stiffness (N/m).
    Stiffness,
    /// Spring damping (N s/m), damping ratio (1) or damping time (s).
    Damping,
    /// Spring rest length (m).
    RestLength,
    /// A position (m).
    Position,
    /// A velocity (m/s).
    Velocity,
    /// A force (N) or gravity (m/s^2).
    Force,
    /// The step size (s).
    TimeStep,
    /// Young's modulus (Pa).
    YoungsModulus,
    /// Density (kg/m^3).
    Density,
    /// Poisson's ratio (1).
    PoissonsRatio,
    /// Sheet thickness (m).
    Thickness,
    /// An iteration cap (Newton, CG or constraint iterations).
    Iterations,
    /// A solver tolerance.
    Tolerance,
    /// An XPBD compliance (m/N), PBD constraint slack (1) or a local contact's compliance
    /// (m/N).
    Compliance,
    /// A mesh dimension (number of nodes or cells along an axis).
    Dimension,
    /// A probe radius (m).
    Radius,
    /// A force or slew limit (N, N per tick).
    Limit,
    /// A device's delay (ticks).
    Delay,
    /// A coefficient of friction (1).
    Friction,
    /// The reach of a contact's reaction (m).
    Reach,
    /// A node's share of a coupling (1).
    Weight,
}

/// Which fixed capacity a [`Error::CapacityExceeded`] is about. More may come.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Capacity {
    /// The model's node capacity `N`.
    Nodes,
    /// The model's spring capacity `S`.
    Springs,
    /// A tetrahedron capacity.
    Tetrahedra,
    /// A node of a tetrahedral mesh has more neighbours than the build's fixed limit
    /// (`mesh::tetra::MAX_DEGREE`, `MAX_INCIDENT`).
    NodeDegree,
    /// The point-force capacity `L` of [`Loads`](crate::Loads).
    Loads,
    /// Storage the caller lends for working data (an index of a mesh's tetrahedra).
    Storage,
    /// The triangle capacity `B` of a [`BoundaryBuffer`](crate::contact::BoundaryBuffer).
    Triangles,
    /// The node capacity `G` of an [`ImplicitCoupling`](crate::contact::ImplicitCoupling).
    Coupling,
}

/// Every way a springmesh call can fail. More may come: match with a wildcard.
///
/// A refusal that has a limit names it: the stiffest coupling accepted, the longest step, the
/// room a probe needs.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Error {
    /// The call needs more room than the compile-time capacity holds.
    CapacityExceeded(Capacity),
    /// A node index at or past the node count.
    IndexOutOfRange,
    /// A parameter is NaN or infinite.
    NonFinite(Param),
    /// A parameter that must be strictly positive is zero or negative.
    NonPositive(Param),
    /// A parameter that must be zero or positive is negative.
    Negative(Param),
    /// A parameter is finite and of the right sign but outside its documented range.
    OutOfRange(Param),
    /// A spring joining a node to itself, or (given no rest length of its own) between two
    /// nodes at the same position. An explicit rest length of 0 is
    /// `NonPositive(Param::RestLength)`.
    DegenerateSpring,
    /// A tetrahedron whose volume is zero or too small against its edges.
    DegenerateTetrahedron,
    /// A tetrahedron with negative signed volume: its nodes are in the wrong order.
    InvertedTetrahedron,
    /// A mesh node that no tetrahedron uses: it would have no mass.
    UnusedNode,
    /// A boundary triangle with a repeated corner, or of no area at rest.
    DegenerateTriangle,
    /// A solid's boundary with an edge that no other triangle holds: not closed.
    OpenBoundary,
    /// Boundary triangles whose neighbours do not hold their shared edge the other way round,
    /// or a closed boundary that encloses a negative volume: wound inward, or inconsistently.
    MisorientedBoundary,
    /// The same spring or tetrahedron given twice.
    Duplicate,
    /// The state was sized for a mesh of another node count: reset it from this mesh
    /// ([`State::reset`](crate::State::reset)).
    StateMismatch,
    /// A probe's coupling force overflowed `f32` (an extreme tool radius, position or speed):
    /// nothing was handed on, and the probe is in its safe state (zero force).
    CouplingOverflow,
    /// A probe used before [`Probe::configure`](crate::Probe::configure) accepted settings,
    /// or an assembled implicit step before its [`Jacobian::set_up`](crate::Jacobian::set_up)
    /// mapped the mesh.
    Unconfigured,
    /// A tetrahedron's edge has no spring: an assembled [`Jacobian`](crate::Jacobian) keeps
    /// its blocks on the springs (the builders and the baker put one on every edge).
    MissingEdge,
    /// A coupling stiffer than the probe's mesh step takes on this mesh
    /// ([`stability::COUPLING_SHARE`](crate::stability::COUPLING_SHARE) of
    /// [`max_coupling_stiffness`](crate::stability::max_coupling_stiffness)).
    CouplingTooStiff {
        /// The stiffest coupling (N/m) accepted at this step.
        ceiling: f32,
    },
    /// A mesh step this mesh cannot take with the probe's coupling at all: the mesh, with
    /// the coupling's damper, is past its stability bound.
    StepTooLong {
        /// The longest step (s) at which the coupling asked for is accepted.
        longest: f32,
    },
    /// A probe with fewer coupling slots `G` than the surface's widest reaction patch
    /// ([`Boundary::widest_patch`](crate::contact::Boundary::widest_patch)).
    ProbeTooSmall {
        /// The slots the surface's widest patch needs.
        needed: u16,
    },
    /// A step produced a non-finite position or velocity at `node`. The state is not
    /// trustworthy: rebuild or reset the model, and use a smaller step.
    Diverged {
        /// The lowest-numbered node that went non-finite.
        node: u16,
    },
    /// A fixed-point step ([`fixed`](crate::fixed)) left a format's range at this node (a
    /// position, a step displacement, a spring's stretch or a relative speed): reported
    /// instead of wrapping.
    Overflow {
        /// The lowest-numbered node of the first spring or node out of range.
        node: u16,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::CapacityExceeded(c) => write!(f, "capacity exceeded: {c:?}"),
            Error::IndexOutOfRange => f.write_str("node index out of range"),
            Error::NonFinite(p) => write!(f, "{p:?} is not finite"),
            Error::NonPositive(p) => write!(f, "{p:?} must be > 0"),
            Error::Negative(p) => write!(f, "{p:?} must be >= 0"),
            Error::OutOfRange(p) => write!(f, "{p:?} is out of its range"),
            Error::DegenerateSpring => f.write_str("degenerate spring"),
            Error::DegenerateTetrahedron => f.write_str("degenerate tetrahedron"),
            Error::InvertedTetrahedron => f.write_str("inverted tetrahedron"),
            Error::UnusedNode => f.write_str("node used by no tetrahedron"),
            Error::DegenerateTriangle => f.write_str("degenerate boundary triangle"),
            Error::OpenBoundary => f.write_str("a solid's boundary is not closed"),
            Error::MisorientedBoundary => f.write_str("boundary triangles not wound outward"),
            Error::Duplicate => f.write_str("duplicate element"),
            Error::StateMismatch => f.write_str("state sized for another mesh"),
            Error::Unconfigured => f.write_str("probe or jacobian not set up"),
            Error::MissingEdge => f.write_str("a tetrahedron edge without a spring"),
            Error::CouplingOverflow => f.write_str("probe coupling overflowed"),
            Error::CouplingTooStiff { ceiling } => {
                write!(f, "coupling stiffer than the {ceiling} N/m this step takes")
            }
            Error::StepTooLong { longest } => {
                write!(
                    f,
                    "step longer than the {longest} s at which the coupling is stable"
                )
            }
            Error::ProbeTooSmall { needed } => {
                write!(
                    f,
                    "probe too small: the surface's widest patch needs {needed} slots"
                )
            }
            Error::Diverged { node } => write!(f, "simulation diverged at node {node}"),
            Error::Overflow { node } => write!(f, "fixed-point range left at node {node}"),
        }
    }
}

impl core::error::Error for Error {}

/// `Ok` when `v` is finite and > 0.
pub(crate) fn positive(v: f32, p: Param) -> Result<(), Error> {
    if !v.is_finite() {
        Err(Error::NonFinite(p))
    } else if v <= 0.0 {
        Err(Error::NonPositive(p))
    } else {
        Ok(())
    }
}

/// `Ok` when `v` is finite and >= 0.
pub(crate) fn non_negative(v: f32, p: Param) -> Result<(), Error> {
    if !v.is_finite() {
        Err(Error::NonFinite(p))
    } else if v < 0.0 {
        Err(Error::Negative(p))
    } else {
        Ok(())
    }
}

/// `Ok` when every component of `v` is finite and so is its squared length: a vector of
/// magnitude past about 1.8e19 would overflow the first force evaluation, and a step would
/// report it as a divergence, so it is refused here as `OutOfRange`. Inline: the step's
/// check calls it once a coupled node a step.
#[inline(always)]
pub(crate) fn finite_vec(v: crate::Vec3, p: Param) -> Result<(), Error> {
    if !(v.x.is_finite() && v.y.is_finite() && v.z.is_finite()) {
        Err(Error::NonFinite(p))
    } else if !v.is_finite() {
        Err(Error::OutOfRange(p))
    } else {
        Ok(())
    }
}

/// `i` as an index when it is below `count`, else [`Error::IndexOutOfRange`].
pub(crate) fn index(i: u16, count: usize) -> Result<usize, Error> {
    let i = i as usize;
    if i < count {
        Ok(i)
    } else {
        Err(Error::IndexOutOfRange)
    }
}

/// The inverse (1/kg) of a node mass `m` (kg): `Ok` when `m` is finite and > 0 and both `m` and
/// `1/m` are normal floats, so that a step can divide by neither zero nor infinity. Masses of
/// 1e-38 kg and below, or 1e38 kg and above, are [`Error::OutOfRange`].
pub(crate) fn inverse_mass(m: f32) -> Result<f32, Error> {
    positive(m, Param::Mass)?;
    let w = 1.0 / m;
    if m.is_normal() && w.is_normal() {
        Ok(w)
    } else {
        Err(Error::OutOfRange(Param::Mass))
    }
}

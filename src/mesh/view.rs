//! [`Mesh`]: the read-only part of a model, borrowed by every step.

use crate::math::Vec3;
use crate::spring::Spring;
use crate::tetrahedron::Tetrahedron;
use crate::volume::VolumeTerm;

/// A mesh as the integrators read it: rest positions, masses, inverse masses, springs and the
/// tetrahedra kept for constraints, all borrowed.
///
/// Nothing in a `Mesh` changes while a simulation steps, so it is only ever borrowed: from
/// `static` tables in flash ([`BakedMesh::mesh`](crate::mesh::BakedMesh::mesh), never copied)
/// or from a [`MeshBuffer`](crate::mesh::MeshBuffer) the caller owns and fills at run time
/// ([`MeshBuffer::mesh`](crate::mesh::MeshBuffer::mesh)). Either way the tables have been
/// checked once (indices in range, values finite and of the right sign), so a step need not
/// check them again. A `Mesh` is a handful of words: pass it by value or reference.
///
/// Springs come in two runs: ordinary springs first, then repulsive (compression-only) ones.
/// A node whose inverse mass is 0 is pinned: no integrator accelerates it.
#[derive(Clone, Copy)]
pub struct Mesh<'a> {
    /// Rest positions (m).
    pub(crate) rest: &'a [Vec3],
    /// Masses (kg).
    pub(crate) mass: &'a [f32],
    /// Inverse masses (1/kg); 0 where pinned.
    pub(crate) inv_mass: &'a [f32],
    pub(crate) springs: &'a [Spring],
    /// Index of the first repulsive spring.
    pub(crate) ordinary: usize,
    pub(crate) tets: &'a [Tetrahedron],
    /// The tetrahedra's volume terms, one a tetrahedron, or none: the force evaluations run
    /// the volume loop when there are (a property of the tables, never of the state).
    pub(crate) volume: &'a [VolumeTerm],
    /// 1 when some volume term has a damper (the volume loop then reads the velocities for the
    /// rate of change of the volume, and skips them when none has), else 0. A `u8`, not a
    /// `bool`: a `bool`'s invalid values would become `Option<Mesh>`'s `None`, which would then
    /// not be zero bits, and a `static` holding one would need a load image in flash.
    pub(crate) volume_damped: u8,
    /// Changes whenever the tables it was borrowed from were edited, so that integrators
    /// keeping history (Stormer Verlet) know theirs is stale. 0 for baked tables.
    pub(crate) revision: u32,
}

impl<'a> Mesh<'a> {
    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.mass.len()
    }

    /// Number of springs, repulsive ones included.
    pub fn spring_count(&self) -> usize {
        self.springs.len()
    }

    /// Rest positions (m).
    pub fn rest_positions(&self) -> &'a [Vec3] {
        self.rest
    }

    /// Masses (kg), kept for pinned nodes too.
    pub fn masses(&self) -> &'a [f32] {
        self.mass
    }

    /// Inverse masses (1/kg); 0 where pinned.
    pub fn inverse_masses(&self) -> &'a [f32] {
        self.inv_mass
    }

    /// True when node `i` is pinned (and in range).
    pub fn is_pinned(&self, i: u16) -> bool {
        self.inv_mass.get(i as usize) == Some(&0.0)
    }

    /// Every spring: the ordinary run, then the repulsive one.
    pub fn springs(&self) -> &'a [Spring] {
        self.springs
    }

    /// The ordinary springs and the repulsive ones.
    pub fn spring_runs(&self) -> (&'a [Spring], &'a [Spring]) {
        self.springs.split_at(self.ordinary.min(self.springs.len()))
    }

    /// Number of repulsive springs (the last ones in [`springs`](Self::springs)).
    pub fn repulsive_spring_count(&self) -> usize {
        self.springs.len() - self.ordinary.min(self.springs.len())
    }

    /// The tetrahedra kept for the position-based direction constraint and the volume terms.
    pub fn tetrahedra(&self) -> &'a [Tetrahedron] {
        self.tets
    }

    /// True when the tetrahedra have volume terms ([`volume`](crate::volume)).
    pub fn has_volume_terms(&self) -> bool {
        !self.volume.is_empty()
    }

    /// True when some volume term has a damper. Without one the steps' volume loop skips the
    /// rate of change of the volume and never reads the velocities (80 instructions a
    /// tetrahedron on a Cortex-M4F, against 101).
    pub fn has_volume_dampers(&self) -> bool {
        self.volume_damped != 0
    }

    /// The tetrahedra's volume terms, one a tetrahedron; empty when they have none.
    pub fn volume_terms(&self) -> &'a [VolumeTerm] {
        self.volume
    }

    /// Total mass (kg).
    pub fn total_mass(&self) -> f32 {
        self.mass.iter().sum()
    }

    /// Revision of the tables (see the field): equal revisions of the same buffer mean
    /// nothing was edited in between.
    pub fn revision(&self) -> u32 {
        self.revision
    }
}

crate::summary::summary!("Mesh", impl['a] Mesh<'a>, |m| {
    nodes: m.node_count(),
    springs: m.spring_count(),
    repulsive: m.repulsive_spring_count(),
    tetrahedra: m.tetrahedra().len(),
    revision: m.revision(),
});

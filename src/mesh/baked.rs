//! Meshes baked ahead of time into `static` tables (by the host's `bake` command): rest
//! positions, masses, inverse masses, springs with their rest lengths, stiffnesses and damping,
//! pins and tetrahedra, already computed for a tissue. They stay where they are, in flash:
//! [`BakedMesh::mesh`] checks them once and lends them to the integrators, copying nothing.

use crate::error::{finite_vec, non_negative, positive, Error, Param};
use crate::math::Vec3;
use crate::mesh::view::Mesh;
use crate::spring::Spring;
use crate::tetrahedron::Tetrahedron;
use crate::volume::VolumeTerm;

/// A mesh as baked tables.
#[derive(Clone, Copy)]
pub struct BakedMesh<'a> {
    /// Rest positions (m).
    pub positions: &'a [Vec3],
    /// Masses (kg).
    pub masses: &'a [f32],
    /// Inverse masses (1/kg), as the baker computed them (0 where pinned).
    pub inverse_masses: &'a [f32],
    /// Springs, in the order the force loop will visit them; all ordinary (none repulsive).
    pub springs: &'a [Spring],
    /// Tetrahedra, for the position-based direction constraint.
    pub tetrahedra: &'a [Tetrahedron],
    /// Their volume terms, one a tetrahedron, or none (empty).
    pub volume_terms: &'a [VolumeTerm],
}

impl<'a> BakedMesh<'a> {
    /// Checks every table and lends them as a [`Mesh`], with no copy: `O(N + S + T)` reads,
    /// once at start-up. Refused: tables of different lengths or of more than 65,536 nodes,
    /// a non-finite or non-positive value, an inverse mass that is neither 0 (pinned) nor
    /// finite and positive, an index out of range or a spring from a node to itself.
    ///
    /// ```
    /// use springmesh::{mesh::BakedMesh, Spring, Vec3};
    /// static POSITIONS: [Vec3; 2] = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.01, 0.0, 0.0)];
    /// static SPRINGS: [Spring; 1] = [Spring::new(0, 1, 0.01, 50.0, 0.01)];
    /// let baked = BakedMesh {
    ///     positions: &POSITIONS,
    ///     masses: &[0.1, 0.1],
    ///     inverse_masses: &[0.0, 10.0],
    ///     springs: &SPRINGS,
    ///     tetrahedra: &[],
    ///     volume_terms: &[],
    /// };
    /// let mesh = baked.mesh().unwrap();
    /// assert!(mesh.is_pinned(0));
    /// // The mesh reads the static tables themselves.
    /// assert!(core::ptr::eq(mesh.springs(), &SPRINGS[..]));
    /// ```
    pub fn mesh(&self) -> Result<Mesh<'a>, Error> {
        let n = self.positions.len();
        if self.masses.len() != n || self.inverse_masses.len() != n || n > u16::MAX as usize + 1 {
            return Err(Error::OutOfRange(Param::Dimension));
        }
        for ((p, m), w) in self
            .positions
            .iter()
            .zip(self.masses)
            .zip(self.inverse_masses)
        {
            finite_vec(*p, Param::Position)?;
            positive(*m, Param::Mass)?;
            if *w != 0.0 {
                positive(*w, Param::Mass)?;
            }
        }
        for s in self.springs {
            if s.i as usize >= n || s.j as usize >= n {
                return Err(Error::IndexOutOfRange);
            }
            if s.i == s.j {
                return Err(Error::DegenerateSpring);
            }
            positive(s.rest, Param::RestLength)?;
            positive(s.k, Param::Stiffness)?;
            non_negative(s.c, Param::Damping)?;
        }
        for t in self.tetrahedra {
            if t.nodes.iter().any(|&i| i as usize >= n) {
                return Err(Error::IndexOutOfRange);
            }
            positive(t.rest_volume, Param::Dimension)?;
        }
        if !self.volume_terms.is_empty() && self.volume_terms.len() != self.tetrahedra.len() {
            return Err(Error::OutOfRange(Param::Dimension));
        }
        for v in self.volume_terms {
            non_negative(v.stiffness, Param::Stiffness)?;
            non_negative(v.damping, Param::Damping)?;
        }
        let (any, damped) = crate::volume::scan(self.volume_terms);
        Ok(Mesh {
            rest: self.positions,
            mass: self.masses,
            inv_mass: self.inverse_masses,
            springs: self.springs,
            ordinary: self.springs.len(),
            tets: self.tetrahedra,
            volume: if any { self.volume_terms } else { &[] },
            volume_damped: u8::from(damped),
            revision: 0,
        })
    }
}

crate::summary::summary!("BakedMesh", impl['a] BakedMesh<'a>, |b| {
    nodes: b.positions.len(),
    springs: b.springs.len(),
    tetrahedra: b.tetrahedra.len(),
});

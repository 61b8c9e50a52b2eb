//! [`Boundary`]: the surface of a mesh as triangles of its nodes, for contact against it.
//!
//! A triangle `[a, b, c]` is wound counter-clockwise seen from outside, so `(b - a) x (c - a)`
//! points out of the tissue. Its edge `e` runs from corner `e` to corner `e + 1` (mod 3), and
//! `neighbours[t][e]` is the triangle across that edge, which holds the same edge the other
//! way round; [`NO_NEIGHBOUR`] where there is none (the rim of an open sheet). A contact walks
//! the surface through these neighbours, so its work is bounded by the steps it takes, not by
//! the size of the mesh. Two `u16`s of three each a triangle: 12 bytes.

use crate::error::{Capacity, Error, Param};
use crate::math::Vec3;
use crate::mesh::{Mesh, TetSource};
use heapless::Vec;

/// The neighbour of an edge on an open rim.
pub const NO_NEIGHBOUR: u16 = u16::MAX;

/// Boundary triangles and their neighbours, borrowed (from `static` tables in flash, or from a
/// [`BoundaryBuffer`]) and checked once against the mesh they wrap.
#[derive(Clone, Copy)]
pub struct Boundary<'a> {
    triangles: &'a [[u16; 3]],
    neighbours: &'a [[u16; 3]],
    /// The most nodes a reaction's patch takes, over the triangles.
    widest: u16,
}

impl<'a> Boundary<'a> {
    /// Checks `triangles` and their `neighbours` against `mesh` and lends them. Refused:
    /// tables of different lengths or of 65,535 triangles or more (`OutOfRange(Dimension)`);
    /// a corner or a neighbour out of range (`IndexOutOfRange`); a triangle with a repeated
    /// corner or of no area at rest (`DegenerateTriangle`); a neighbour that does not hold
    /// the edge the other way round and name this triangle back, or a closed surface that
    /// encloses a negative volume at rest (`MisorientedBoundary`: it faces inward); an edge
    /// with no neighbour on a mesh with tetrahedra (`OpenBoundary`: a solid's surface is
    /// closed). `O(B)`, once, and the [`widest_patch`](Self::widest_patch) counted.
    ///
    /// ```
    /// use springmesh::contact::{Boundary, BoundaryBuffer};
    /// use springmesh::mesh::{MeshBuffer, Split, TetBox, TetSource};
    /// use springmesh::{Error, Material};
    /// const CUBE: TetBox = TetBox::new([1, 1, 1], 0.01, Split::Six);
    /// let mut b: MeshBuffer<8, 19, 6> = MeshBuffer::new();
    /// CUBE.build(&Material::LIVER, &mut b)?;
    /// let mut surface: BoundaryBuffer<12> = BoundaryBuffer::new();
    /// CUBE.boundary(&mut surface)?;
    /// let boundary = surface.boundary(&b.mesh())?;
    /// assert_eq!(boundary.len(), 12); // two triangles a face
    /// // The same triangles wound the other way face inward.
    /// let mut flipped = [[0u16; 3]; 12];
    /// let mut across = [[0u16; 3]; 12];
    /// for (t, (f, a)) in flipped.iter_mut().zip(across.iter_mut()).enumerate() {
    ///     let [p, q, r] = boundary.triangles()[t];
    ///     let [u, v, w] = boundary.neighbours()[t];
    ///     *f = [p, r, q];
    ///     *a = [w, v, u];
    /// }
    /// assert_eq!(Boundary::new(&flipped, &across, &b.mesh()).err(), Some(Error::MisorientedBoundary));
    /// # Ok::<(), springmesh::Error>(())
    /// ```
    pub fn new(
        triangles: &'a [[u16; 3]],
        neighbours: &'a [[u16; 3]],
        mesh: &Mesh<'_>,
    ) -> Result<Self, Error> {
        let count = triangles.len();
        if neighbours.len() != count || count >= NO_NEIGHBOUR as usize {
            return Err(Error::OutOfRange(Param::Dimension));
        }
        let x = mesh.rest_positions();
        let solid = !mesh.tetrahedra().is_empty();
        // The enclosed volume about a point on the surface, not the origin: a mesh far from
        // the origin would lose its sign to cancellation.
        let origin = triangles
            .first()
            .and_then(|t| x.get(t[0] as usize))
            .copied()
            .unwrap_or(Vec3::ZERO);
        let mut volume = 0.0f32;
        for (t, (tri, across)) in triangles.iter().zip(neighbours).enumerate() {
            if tri.iter().any(|&i| i as usize >= x.len()) {
                return Err(Error::IndexOutOfRange);
            }
            let corner = |k: usize| x.get(tri[k] as usize).map(|&p| p - origin);
            let (Some(a), Some(b), Some(c)) = (corner(0), corner(1), corner(2)) else {
                return Err(Error::IndexOutOfRange);
            };
            let area = (b - a).cross(c - a);
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] || area.length() == 0.0 {
                return Err(Error::DegenerateTriangle);
            }
            volume += a.dot(b.cross(c));
            for (&u, (i, j)) in across.iter().zip(edges(*tri)) {
                if u == NO_NEIGHBOUR {
                    if solid {
                        return Err(Error::OpenBoundary);
                    }
                    continue;
                }
                let other = triangles.get(u as usize).ok_or(Error::IndexOutOfRange)?;
                let back = edges(*other).iter().position(|&(p, q)| p == j && q == i);
                match back.and_then(|f| neighbours.get(u as usize).and_then(|n| n.get(f).copied()))
                {
                    Some(v) if v as usize == t => {}
                    Some(NO_NEIGHBOUR) if solid => return Err(Error::OpenBoundary),
                    _ => return Err(Error::MisorientedBoundary),
                }
            }
        }
        if solid && volume.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
            return Err(Error::MisorientedBoundary);
        }
        let mut lent = Boundary {
            triangles,
            neighbours,
            widest: 0,
        };
        let widest = (0..count as u16)
            .map(|t| crate::contact::proxy::patch_size(&lent, t))
            .fold(0, usize::max);
        lent.widest = widest as u16;
        Ok(lent)
    }

    /// No triangles: a mesh with nothing to touch.
    pub const EMPTY: Boundary<'static> = Boundary {
        triangles: &[],
        neighbours: &[],
        widest: 0,
    };

    /// The most nodes the reaction to a contact on this surface is shared by (the contact
    /// triangle's corners and their neighbours): the least `G` of a
    /// [`Probe`](crate::Probe) that touches it with
    /// [`surface_tick`](crate::Probe::surface_tick), which refuses a smaller one, since a
    /// patch cut short jumps as the contact point crosses an edge.
    pub fn widest_patch(&self) -> usize {
        self.widest as usize
    }

    /// The triangles, node indices wound outward.
    pub fn triangles(&self) -> &'a [[u16; 3]] {
        self.triangles
    }

    /// Each triangle's neighbours across its edges (edge `e` from corner `e` to `e + 1`).
    pub fn neighbours(&self) -> &'a [[u16; 3]] {
        self.neighbours
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// True when there are no triangles.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The corners (m) of triangle `t` at positions `x`; `None` out of range.
    pub(crate) fn corners(&self, t: u16, x: &[Vec3]) -> Option<[Vec3; 3]> {
        let tri = self.triangles.get(t as usize)?;
        Some([
            *x.get(tri[0] as usize)?,
            *x.get(tri[1] as usize)?,
            *x.get(tri[2] as usize)?,
        ])
    }
}

crate::summary::summary!("Boundary", impl['a] Boundary<'a>, |b| {
    triangles: b.triangles.len(),
});

/// Room for a boundary of up to `B` triangles, built at run time: `12 B` bytes.
#[derive(Clone)]
pub struct BoundaryBuffer<const B: usize> {
    triangles: Vec<[u16; 3], B>,
    neighbours: Vec<[u16; 3], B>,
}

impl<const B: usize> Default for BoundaryBuffer<B> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const B: usize> BoundaryBuffer<B> {
    /// An empty buffer; `const`, so that it can be a `static`.
    pub const fn new() -> Self {
        BoundaryBuffer {
            triangles: Vec::new(),
            neighbours: Vec::new(),
        }
    }

    /// Removes every triangle.
    pub fn clear(&mut self) {
        self.triangles.clear();
        self.neighbours.clear();
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// True when there are no triangles.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The triangles checked against `mesh` and lent (see [`Boundary::new`]).
    pub fn boundary(&self, mesh: &Mesh<'_>) -> Result<Boundary<'_>, Error> {
        Boundary::new(&self.triangles, &self.neighbours, mesh)
    }

    /// Appends triangle `tri` (node indices, wound outward) with no neighbours yet.
    fn push(&mut self, tri: [u16; 3]) -> Result<(), Error> {
        self.triangles
            .push(tri)
            .map_err(|_| Error::CapacityExceeded(Capacity::Triangles))?;
        self.neighbours
            .push([NO_NEIGHBOUR; 3])
            .map_err(|_| Error::CapacityExceeded(Capacity::Triangles))
    }

    /// Fills every triangle's neighbours: for each edge, the one triangle holding it the other
    /// way round. `MisorientedBoundary` when an edge is held twice the same way or by more
    /// than two triangles. `O(B^2)`, at build time.
    fn link(&mut self) -> Result<(), Error> {
        let tris = &self.triangles;
        for (t, across) in self.neighbours.iter_mut().enumerate() {
            let tri = tris[t];
            for (slot, (i, j)) in across.iter_mut().zip(edges(tri)) {
                for (u, other) in tris.iter().enumerate() {
                    for (p, q) in edges(*other) {
                        if u != t && p == i && q == j {
                            return Err(Error::MisorientedBoundary);
                        }
                        if p == j && q == i {
                            if *slot != NO_NEIGHBOUR {
                                return Err(Error::MisorientedBoundary);
                            }
                            *slot = u as u16;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Makes the boundary of `src`'s tetrahedra into this buffer, which must be empty
    /// (`Duplicate` otherwise): every face that belongs to one tetrahedron, wound as that
    /// tetrahedron's positive orientation winds it outward, then the neighbours. Refused, the
    /// buffer left empty: more triangles than `B` (`CapacityExceeded(Triangles)`), a corner
    /// out of range, an edge held by more than two faces. Faces are matched through
    /// [`TetSource::candidates`], so a box's or an indexed mesh's boundary is found in linear
    /// time; the neighbours in `O(B^2)`.
    pub fn from_tetrahedra(&mut self, src: &impl TetSource) -> Result<(), Error> {
        if !self.is_empty() {
            return Err(Error::Duplicate);
        }
        let r = self.faces(src).and_then(|()| self.link());
        if r.is_err() {
            self.clear();
        }
        r
    }

    fn faces(&mut self, src: &impl TetSource) -> Result<(), Error> {
        let n = src.node_count();
        for t in 0..src.tetrahedron_count() {
            let tet = src.tetrahedron(t);
            if tet.iter().any(|&i| i as usize >= n) {
                return Err(Error::IndexOutOfRange);
            }
            // The faces of a positively oriented [0, 1, 2, 3], each wound outward.
            for face in [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]].map(|f| f.map(|k| tet[k])) {
                let lowest = face[0].min(face[1]).min(face[2]);
                let mut shared = false;
                src.candidates(lowest, &mut |u| {
                    if u != t && !shared {
                        let other = src.tetrahedron(u);
                        shared = face.iter().all(|v| other.contains(v));
                    }
                });
                if !shared {
                    self.push(face)?;
                }
            }
        }
        Ok(())
    }
}

crate::summary::summary!("BoundaryBuffer", impl[const B: usize] BoundaryBuffer<B>, |b| {
    triangles: b.triangles.len(),
    capacity: B,
});

/// A triangle's edges, each from a corner to the next: constant indices, so that nothing here
/// can index out of bounds.
fn edges(tri: [u16; 3]) -> [(u16, u16); 3] {
    [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])]
}

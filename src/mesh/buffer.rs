//! [`MeshBuffer`]: fixed-capacity storage a mesh is built into at run time.

use crate::error::{finite_vec, inverse_mass, non_negative, positive, Capacity, Error, Param};
use crate::math::Vec3;
use crate::mesh::view::Mesh;
use crate::spring::Spring;
use crate::tetrahedron::Tetrahedron;
use crate::volume::VolumeTerm;
use heapless::Vec;

/// Room for a mesh of at most `N` nodes, `S` springs and `T` tetrahedra, built at run time:
/// the builders ([`SquareMesh`](crate::mesh::SquareMesh), [`TetBox`](crate::mesh::TetBox),
/// [`TetMesh`](crate::mesh::TetMesh)) and the methods below fill it, and
/// [`mesh`](Self::mesh) lends it to the integrators as a [`Mesh`].
///
/// `T` defaults to 0: a tetrahedral build keeps its tetrahedra (for the position-based
/// direction constraint) only if there is room for them.
///
/// RAM: `20 N + 16 S + 20 T` bytes plus a few words ([`MeshBuffer::BYTES`]): rest position,
/// mass and inverse mass a node, a spring two `u16` indices and three `f32`, a tetrahedron
/// four `u16` indices and its rest volume, and room for its volume term (two `f32`). A mesh
/// baked ahead of time needs none of it: its [`Mesh`] borrows tables in flash.
///
/// `new` is `const` and every method works in place, so a buffer can live in a `static` and
/// never passes through the stack.
///
/// ```
/// use springmesh::{mesh::MeshBuffer, Vec3};
/// let mut b: MeshBuffer<2, 1> = MeshBuffer::new();
/// let a = b.add_node(Vec3::ZERO, 0.1).unwrap();
/// let c = b.add_node(Vec3::new(0.01, 0.0, 0.0), 0.1).unwrap();
/// b.add_spring(a, c, 50.0, 0.01).unwrap();
/// assert_eq!(b.mesh().springs()[0].rest_length(), 0.01);
/// // Full: the third node is refused and nothing changes.
/// assert!(b.add_node(Vec3::ZERO, 0.1).is_err());
/// assert_eq!(b.node_count(), 2);
/// ```
#[derive(Clone)]
pub struct MeshBuffer<const N: usize, const S: usize, const T: usize = 0> {
    nodes: usize,
    /// Rest positions (m), where the nodes were when added.
    rest: [Vec3; N],
    /// Masses (kg), kept for pinned nodes too so that they can be unpinned.
    mass: [f32; N],
    /// Inverse masses (1/kg); 0 for a pinned node.
    inv_mass: [f32; N],
    springs: Vec<Spring, S>,
    /// Index of the first repulsive spring; `springs.len()` when there are none.
    ordinary: usize,
    tets: Vec<Tetrahedron, T>,
    /// One volume term a tetrahedron, zero where it has none.
    volume: Vec<VolumeTerm, T>,
    revision: u32,
}

impl<const N: usize, const S: usize, const T: usize> Default for MeshBuffer<N, S, T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const S: usize, const T: usize> MeshBuffer<N, S, T> {
    /// Bytes of RAM the buffer takes, for sizing a chip.
    pub const BYTES: usize = core::mem::size_of::<Self>();

    /// An empty buffer. `const`, so it can live in a `static`.
    pub const fn new() -> Self {
        MeshBuffer {
            nodes: 0,
            rest: [Vec3::ZERO; N],
            mass: [0.0; N],
            inv_mass: [0.0; N],
            springs: Vec::new(),
            ordinary: 0,
            tets: Vec::new(),
            volume: Vec::new(),
            revision: 0,
        }
    }

    /// The mesh held, lent to the integrators.
    pub fn mesh(&self) -> Mesh<'_> {
        let n = self.node_count();
        let (any, damped) = crate::volume::scan(&self.volume);
        Mesh {
            rest: &self.rest[..n],
            mass: &self.mass[..n],
            inv_mass: &self.inv_mass[..n],
            springs: &self.springs,
            ordinary: self.ordinary.min(self.springs.len()),
            tets: &self.tets,
            volume: if any { &self.volume } else { &[] },
            volume_damped: u8::from(damped),
            revision: self.revision,
        }
    }

    /// Runs `build`, and if it fails undoes whatever it added: the buffer is then bit for bit
    /// as it was. `build` may add nodes, ordinary springs (by `add_spring`) and tetrahedra.
    pub(crate) fn transaction(
        &mut self,
        build: impl FnOnce(&mut Self) -> Result<(), Error>,
    ) -> Result<(), Error> {
        let (nodes, springs, ordinary, tets, revision) = (
            self.nodes,
            self.springs.len(),
            self.ordinary,
            self.tets.len(),
            self.revision,
        );
        let result = build(self);
        if result.is_err() {
            // Undo the ordinary springs added, last to first: each was inserted at the end of
            // the ordinary run, ahead of the repulsive ones.
            while self.springs.len() > springs && self.ordinary > ordinary {
                self.ordinary -= 1;
                if self.ordinary < self.springs.len() {
                    let _ = self.springs.remove(self.ordinary);
                }
            }
            self.springs.truncate(springs);
            self.ordinary = ordinary;
            self.tets.truncate(tets);
            self.volume.truncate(tets);
            self.nodes = nodes;
            self.revision = revision;
        }
        result
    }

    /// Removes every node, spring and tetrahedron, in place.
    pub fn clear(&mut self) {
        self.nodes = 0;
        self.springs.clear();
        self.ordinary = 0;
        self.tets.clear();
        self.volume.clear();
        self.edited();
    }

    fn edited(&mut self) {
        self.revision = self.revision.wrapping_add(1);
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.min(N)
    }

    /// Number of springs.
    pub fn spring_count(&self) -> usize {
        self.springs.len()
    }

    /// Adds a node at rest position `position` (m) with `mass` (kg) and returns its index.
    ///
    /// ```
    /// use springmesh::{mesh::MeshBuffer, Error, Param, Vec3};
    /// let mut b: MeshBuffer<4, 0> = MeshBuffer::new();
    /// assert_eq!(b.add_node(Vec3::ZERO, 0.0), Err(Error::NonPositive(Param::Mass)));
    /// assert_eq!(b.add_node(Vec3::ZERO, 1.0), Ok(0));
    /// ```
    pub fn add_node(&mut self, position: Vec3, mass: f32) -> Result<u16, Error> {
        finite_vec(position, Param::Position)?;
        let w = inverse_mass(mass)?;
        self.push_node(position, mass, w)
    }

    /// Appends a node with its inverse mass as given (checked by the caller).
    pub(crate) fn push_node(&mut self, position: Vec3, mass: f32, inv: f32) -> Result<u16, Error> {
        let i = self.nodes;
        match (
            self.rest.get_mut(i),
            self.mass.get_mut(i),
            self.inv_mass.get_mut(i),
        ) {
            (Some(r), Some(m), Some(w)) if i <= u16::MAX as usize => {
                *r = position;
                *m = mass;
                *w = inv;
            }
            _ => return Err(Error::CapacityExceeded(Capacity::Nodes)),
        }
        self.nodes = i + 1;
        self.edited();
        Ok(i as u16)
    }

    /// Adds a spring between `i` and `j` whose rest length is their rest distance, with
    /// `stiffness` (N/m) and axial `damping` (N s/m). Returns its index in
    /// [`Mesh::springs`]. Refused with [`Error::DegenerateSpring`] when `i == j` or the two
    /// rest positions coincide.
    ///
    /// Indices: the ordinary springs come first, in the order added, and keep their indices;
    /// the repulsive ones follow, in the order added, and each moves up by one whenever an
    /// ordinary spring is added after it. Add the ordinary springs first (every builder does)
    /// and every index stays as returned.
    ///
    /// Duplicates are not searched for here (that is quadratic); the mesh builders never make
    /// them.
    pub fn add_spring(
        &mut self,
        i: u16,
        j: u16,
        stiffness: f32,
        damping: f32,
    ) -> Result<usize, Error> {
        let rest = self.rest_distance(i, j)?;
        self.add_spring_with_rest(i, j, rest, stiffness, damping)
    }

    /// Distance (m) between the rest positions of `i` and `j`; coincident positions (or
    /// `i == j`) are a degenerate spring.
    fn rest_distance(&self, i: u16, j: u16) -> Result<f32, Error> {
        let (a, b) = (self.node_index(i)?, self.node_index(j)?);
        let l = (self.rest[b] - self.rest[a]).length();
        if a == b || l == 0.0 {
            return Err(Error::DegenerateSpring);
        }
        Ok(l)
    }

    /// Adds a spring with an explicit `rest` length (m), `stiffness` (N/m) and `damping`
    /// (N s/m).
    pub fn add_spring_with_rest(
        &mut self,
        i: u16,
        j: u16,
        rest: f32,
        stiffness: f32,
        damping: f32,
    ) -> Result<usize, Error> {
        self.check_spring(i, j, rest, Some(stiffness), damping)?;
        // The ordinary run stays first: the new spring goes at its end, and the repulsive
        // run, in the order added, moves up by one.
        let at = self.ordinary.min(self.springs.len());
        self.springs
            .insert(at, Spring::new(i, j, rest, stiffness, damping))
            .map_err(|_| Error::CapacityExceeded(Capacity::Springs))?;
        self.ordinary = at + 1;
        self.edited();
        Ok(self.ordinary - 1)
    }

    /// Adds a repulsive (penalty) spring between `i` and `j`: it pushes them apart when they
    /// come closer than their rest distance and never pulls. Its stiffness is that of the
    /// stiffest spring already in the mesh (Teschner et al.'s penalty rule) and its damping
    /// `damping` (N s/m). Returns its index (see [`add_spring`](Self::add_spring) for how
    /// indices move).
    pub fn add_repulsive_spring(&mut self, i: u16, j: u16, damping: f32) -> Result<usize, Error> {
        let rest = self.rest_distance(i, j)?;
        self.add_repulsive_spring_with_rest(i, j, rest, damping)
    }

    /// [`add_repulsive_spring`](Self::add_repulsive_spring) with an explicit `rest` length
    /// (m).
    pub fn add_repulsive_spring_with_rest(
        &mut self,
        i: u16,
        j: u16,
        rest: f32,
        damping: f32,
    ) -> Result<usize, Error> {
        self.check_spring(i, j, rest, None, damping)?;
        let k = self.springs.iter().map(|s| s.k).fold(0.0, f32::max);
        positive(k, Param::Stiffness)?;
        self.springs
            .push(Spring::new(i, j, rest, k, damping))
            .map_err(|_| Error::CapacityExceeded(Capacity::Springs))?;
        self.edited();
        Ok(self.springs.len() - 1)
    }

    /// The checks every new spring passes, in this order: both ends in range and distinct,
    /// `rest` (m) > 0, the `stiffness` (N/m) if given > 0, `damping` (N s/m) >= 0.
    fn check_spring(
        &self,
        i: u16,
        j: u16,
        rest: f32,
        stiffness: Option<f32>,
        damping: f32,
    ) -> Result<(), Error> {
        self.node_index(i)?;
        self.node_index(j)?;
        if i == j {
            return Err(Error::DegenerateSpring);
        }
        positive(rest, Param::RestLength)?;
        if let Some(k) = stiffness {
            positive(k, Param::Stiffness)?;
        }
        non_negative(damping, Param::Damping)
    }

    pub(crate) fn push_tetrahedron(
        &mut self,
        t: Tetrahedron,
        term: VolumeTerm,
    ) -> Result<(), Error> {
        self.tets
            .push(t)
            .map_err(|_| Error::CapacityExceeded(Capacity::Tetrahedra))?;
        // The two have the same capacity and length.
        let _ = self.volume.push(term);
        self.edited();
        Ok(())
    }

    /// Sets the stiffness (N/m) and damping (N s/m) of spring `s`.
    pub fn set_spring(&mut self, s: usize, stiffness: f32, damping: f32) -> Result<(), Error> {
        positive(stiffness, Param::Stiffness)?;
        non_negative(damping, Param::Damping)?;
        let sp = self.springs.get_mut(s).ok_or(Error::IndexOutOfRange)?;
        sp.k = stiffness;
        sp.c = damping;
        self.edited();
        Ok(())
    }

    /// Sets the volume term of tetrahedron `t`: stiffness `k_v` (Pa) and damping `c_v` (Pa s),
    /// 0 for none ([`volume`](crate::volume)). `IndexOutOfRange`, or `Negative`/`NonFinite`
    /// of `Stiffness` or `Damping`; nothing changes then.
    pub fn set_volume_term(&mut self, t: usize, k_v: f32, c_v: f32) -> Result<(), Error> {
        non_negative(k_v, Param::Stiffness)?;
        non_negative(c_v, Param::Damping)?;
        let term = self.volume.get_mut(t).ok_or(Error::IndexOutOfRange)?;
        *term = VolumeTerm::new(k_v, c_v);
        self.edited();
        Ok(())
    }

    fn node_index(&self, i: u16) -> Result<usize, Error> {
        crate::error::index(i, self.node_count())
    }

    /// Pins node `i`: no integrator accelerates it any more. A [`State`](crate::State) keeps
    /// the node's velocity; give it zero there to hold the node still.
    pub fn pin(&mut self, i: u16) -> Result<(), Error> {
        self.pin_all(&[i])
    }

    /// Pins every node in `nodes`, or none of them if one index is out of range.
    pub fn pin_all(&mut self, nodes: &[u16]) -> Result<(), Error> {
        nodes
            .iter()
            .try_for_each(|&i| self.node_index(i).map(|_| ()))?;
        for &i in nodes {
            if let Some(w) = self.inv_mass.get_mut(i as usize) {
                *w = 0.0;
            }
        }
        self.edited();
        Ok(())
    }

    /// Frees a pinned node, giving it back its mass.
    pub fn unpin(&mut self, i: u16) -> Result<(), Error> {
        let i = self.node_index(i)?;
        self.inv_mass[i] = 1.0 / self.mass[i];
        self.edited();
        Ok(())
    }

    /// Sets the mass (kg) of node `i`, keeping it pinned if it was.
    pub fn set_mass(&mut self, i: u16, mass: f32) -> Result<(), Error> {
        let w = inverse_mass(mass)?;
        let i = self.node_index(i)?;
        self.mass[i] = mass;
        if self.inv_mass[i] != 0.0 {
            self.inv_mass[i] = w;
        }
        self.edited();
        Ok(())
    }

    /// Replaces the contents with a copy of `mesh` (for editing a baked mesh's pins or
    /// springs at run time), or refuses with nothing written when it does not fit.
    pub fn copy_from(&mut self, mesh: &Mesh<'_>) -> Result<(), Error> {
        if mesh.node_count() > N {
            return Err(Error::CapacityExceeded(Capacity::Nodes));
        }
        if mesh.spring_count() > S {
            return Err(Error::CapacityExceeded(Capacity::Springs));
        }
        if T > 0 && mesh.tetrahedra().len() > T {
            return Err(Error::CapacityExceeded(Capacity::Tetrahedra));
        }
        self.clear();
        for ((p, m), w) in mesh.rest.iter().zip(mesh.mass).zip(mesh.inv_mass) {
            let _ = self.push_node(*p, *m, *w);
        }
        for s in mesh.springs {
            let _ = self.springs.push(*s);
        }
        self.ordinary = mesh.ordinary;
        if T > 0 {
            for (k, t) in mesh.tets.iter().enumerate() {
                let term = mesh.volume.get(k).copied().unwrap_or_default();
                let _ = self.push_tetrahedron(*t, term);
            }
        }
        self.edited();
        Ok(())
    }
}

crate::summary::summary!("MeshBuffer", impl[const N: usize, const S: usize, const T: usize] MeshBuffer<N, S, T>, |b| {
    nodes: b.node_count(),
    springs: b.spring_count(),
    repulsive: b.mesh().repulsive_spring_count(),
    tetrahedra: b.mesh().tetrahedra().len(),
    capacity: [N, S, T],
});

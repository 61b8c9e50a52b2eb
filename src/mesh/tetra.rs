//! Tetrahedral meshes: box lattices split into tetrahedra, and meshes from caller-supplied
//! tables (which may live in flash as `static`s). A material turns either into a model:
//! lumped masses `m_i = sum rho V_t / 4`, one spring per unique edge with Lloyd's stiffness
//! `K(i, j) = (2 sqrt 2 / 25) E sum l_t`, and damping by the material's rule.
//!
//! The build is passes over the nodes, each visiting the tetrahedra that may hold the node
//! ([`TetSource::candidates`]): every tetrahedron for tables (`O(nodes x tetrahedra)` time), the
//! eight cells around it for a box lattice (linear time); under 1 KiB of stack and no scratch
//! arrays. The first pass checks everything and counts, the next ones write; a refused build
//! writes nothing. Meshes baked ahead of time avoid the set-up cost entirely.

use crate::error::{finite_vec, positive, Capacity, Error, Param};
use crate::material::{Damping, Elasticity, Material, LLOYD_FACTOR};
use crate::math::Vec3;
use crate::mesh::MeshBuffer;
use crate::tetrahedron::{equivalent_edge, quality, signed_volume, Tetrahedron, MIN_QUALITY};
use crate::volume::VolumeTerm;
use heapless::Vec;

/// Most neighbours with a higher index one node may have in a tetrahedral mesh build (the
/// TetGen sample lobe needs 23, a box lattice 7). Kept small so that a build's stack frame
/// stays under 1 KiB.
pub const MAX_DEGREE: usize = 48;
/// Most tetrahedra whose lowest node is one given node (the sample lobe needs 39, a box
/// lattice 6).
pub const MAX_INCIDENT: usize = 48;

/// Anything that can be read as nodes (m) and tetrahedra.
pub trait TetSource {
    /// Number of nodes.
    fn node_count(&self) -> usize;
    /// Position (m) of node `i < node_count()`.
    fn node(&self, i: usize) -> Vec3;
    /// Number of tetrahedra.
    fn tetrahedron_count(&self) -> usize;
    /// Node indices of tetrahedron `t < tetrahedron_count()`.
    fn tetrahedron(&self, t: usize) -> [u16; 4];

    /// Calls `visit(t)`, in increasing `t`, for every tetrahedron that may hold node `a` (at
    /// least all that do). The default visits every tetrahedron, which makes a build
    /// `O(nodes x tetrahedra)`; a source that knows its neighbourhoods (a box lattice, an
    /// [`IndexedTetMesh`]) visits only those, and its build is linear.
    fn candidates(&self, a: u16, visit: &mut dyn FnMut(usize)) {
        let _ = a;
        for t in 0..self.tetrahedron_count() {
            visit(t);
        }
    }

    /// Adds this mesh to `model` with masses, springs and damping from `material`; keeps the
    /// tetrahedra too when `T > 0`.
    fn build<const N: usize, const S: usize, const T: usize>(
        &self,
        material: &Material,
        model: &mut MeshBuffer<N, S, T>,
    ) -> Result<(), Error>
    where
        Self: Sized,
    {
        build(self, material, model)
    }

    /// This mesh's boundary into `out`, which must be empty: every face that belongs to one
    /// tetrahedron, wound outward, with its neighbours (see
    /// [`BoundaryBuffer::from_tetrahedra`](crate::contact::BoundaryBuffer::from_tetrahedra)).
    fn boundary<const B: usize>(
        &self,
        out: &mut crate::contact::BoundaryBuffer<B>,
    ) -> Result<(), Error>
    where
        Self: Sized,
    {
        out.from_tetrahedra(self)
    }

    /// What a build of this mesh would refuse, whatever the buffer's capacities, with nothing
    /// written: the material's own ranges ([`Material::validate`]), the mesh's checks, and a
    /// Poisson's ratio this mesh cannot have (`OutOfRange(PoissonsRatio)` when it is below
    /// what its springs alone give, for [`Elasticity::SpringsAndVolume`]: that floor is set by
    /// the mesh's geometry, so `validate` cannot know it). `O(nodes x candidates)`, like the build.
    fn check_material(&self, material: &Material) -> Result<(), Error>
    where
        Self: Sized,
    {
        check_material(self, material)
    }
}

/// How a box lattice splits each cube.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Split {
    /// Five tetrahedra: one central (volume a^3 / 3) and four corners, mirrored in
    /// alternating cells so the face diagonals match. Stiffer: about 1.14 E for an infinite
    /// lattice.
    Five,
    /// Six tetrahedra around the main diagonal (Kuhn / Freudenthal), the same in every cell.
    /// Softer: about 0.82 E for an infinite lattice.
    Six,
}

const fn saturate(n: u64) -> usize {
    if n > usize::MAX as u64 {
        usize::MAX
    } else {
        n as usize
    }
}

/// Corner `c` of a cube is at offset `(c & 1, c >> 1 & 1, c >> 2 & 1)`.
const KUHN: [[usize; 4]; 6] = [
    [0, 1, 3, 7],
    [0, 1, 5, 7],
    [0, 2, 3, 7],
    [0, 2, 6, 7],
    [0, 4, 5, 7],
    [0, 4, 6, 7],
];
/// Central tetrahedron of the odd corners and the four even-corner tetrahedra.
const FIVE_ODD: [[usize; 4]; 5] = [
    [1, 2, 4, 7],
    [0, 1, 2, 4],
    [3, 1, 2, 7],
    [5, 1, 4, 7],
    [6, 2, 4, 7],
];
/// The mirror image: central tetrahedron of the even corners.
const FIVE_EVEN: [[usize; 4]; 5] = [
    [0, 3, 5, 6],
    [1, 0, 3, 5],
    [2, 0, 3, 6],
    [4, 0, 5, 6],
    [7, 3, 5, 6],
];

/// A box of `cells[0] x cells[1] x cells[2]` cubes of side `spacing` (m), each split into
/// tetrahedra. Node `(i, j, k)` is at `origin + (i, j, k) * spacing` with index
/// `i + (cx + 1) (j + (cy + 1) k)`.
///
/// ```
/// use springmesh::{material::Material, mesh::{MeshBuffer, TetBox, Split}};
/// const BOX: TetBox = TetBox::new([4, 2, 2], 0.005, Split::Six);
/// let mut m: MeshBuffer<{ BOX.node_count() }, { BOX.spring_count() }> = MeshBuffer::new();
/// BOX.build(&Material::LIVER, &mut m).unwrap();
/// // Mass is rho times the box volume.
/// let v = 0.02 * 0.01 * 0.01;
/// assert!((m.mesh().total_mass() - 1060.0 * v).abs() < 1e-6 * 1060.0 * v * 10.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct TetBox {
    /// Cells along x, y and z.
    pub cells: [u16; 3],
    /// Cube side (m).
    pub spacing: f32,
    /// Position of node (0, 0, 0) (m).
    pub origin: Vec3,
    /// How each cube is split.
    pub split: Split,
}

impl TetBox {
    /// A box at the origin.
    pub const fn new(cells: [u16; 3], spacing: f32, split: Split) -> Self {
        TetBox {
            cells,
            spacing,
            origin: Vec3::ZERO,
            split,
        }
    }

    const fn dims(&self) -> (usize, usize, usize) {
        (
            self.cells[0] as usize,
            self.cells[1] as usize,
            self.cells[2] as usize,
        )
    }

    /// Nodes the box needs.
    pub const fn node_count(&self) -> usize {
        // In u64 and saturated: on a 32-bit MCU a huge box must not wrap into a small count
        // that passes the capacity check.
        let (a, b, c) = self.dims();
        saturate((a as u64 + 1) * (b as u64 + 1) * (c as u64 + 1))
    }

    /// Tetrahedra the box makes.
    pub const fn tetrahedron_count(&self) -> usize {
        let (a, b, c) = self.dims();
        let per = match self.split {
            Split::Five => 5,
            Split::Six => 6,
        };
        saturate(a as u64 * b as u64 * c as u64 * per)
    }

    /// Springs the box makes: the cube edges, one diagonal per face, and for the 6-split the
    /// main diagonal of every cube.
    pub const fn spring_count(&self) -> usize {
        let (a, b, c) = self.dims();
        let (a, b, c) = (a as u64, b as u64, c as u64);
        let axis = a * (b + 1) * (c + 1) + (a + 1) * b * (c + 1) + (a + 1) * (b + 1) * c;
        let faces = a * b * (c + 1) + a * (b + 1) * c + (a + 1) * b * c;
        let body = match self.split {
            Split::Five => 0,
            Split::Six => a * b * c,
        };
        saturate(axis + faces + body)
    }

    /// Index of node `(i, j, k)`; `None` when it is outside the box or its index does not fit
    /// a `u16`.
    pub const fn node_at(&self, i: u16, j: u16, k: u16) -> Option<u16> {
        let (a, b, c) = self.dims();
        let (i, j, k) = (i as u64, j as u64, k as u64);
        let n = i + (a as u64 + 1) * (j + (b as u64 + 1) * k);
        if i <= a as u64 && j <= b as u64 && k <= c as u64 && n <= u16::MAX as u64 {
            Some(n as u16)
        } else {
            None
        }
    }

    fn corner(&self, cell: (usize, usize, usize), c: usize) -> u16 {
        // A validated box's corners are all in it and their indices fit a u16 (at most
        // 65,536 nodes), so no check is needed here; on a box that would not validate the
        // index is wrong but nothing panics.
        let (a, b, _) = self.dims();
        let (row, plane) = (a + 1, (a + 1).wrapping_mul(b + 1));
        let (i, j, k) = (
            cell.0 + (c & 1),
            cell.1 + (c >> 1 & 1),
            cell.2 + (c >> 2 & 1),
        );
        i.wrapping_add(row.wrapping_mul(j))
            .wrapping_add(plane.wrapping_mul(k)) as u16
    }
}

/// Six times the signed volume of the tetrahedron of unit-cube corners `c` (bit 0 x, bit 1 y,
/// bit 2 z).
fn unit_cube_volume(c: [usize; 4]) -> i32 {
    let o = |c: usize| [(c & 1) as i32, (c >> 1 & 1) as i32, (c >> 2 & 1) as i32];
    let (p, a, b, d) = (o(c[0]), o(c[1]), o(c[2]), o(c[3]));
    let e = |q: [i32; 3]| [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
    let (a, b, d) = (e(a), e(b), e(d));
    a[0] * (b[1] * d[2] - b[2] * d[1]) - a[1] * (b[0] * d[2] - b[2] * d[0])
        + a[2] * (b[0] * d[1] - b[1] * d[0])
}

impl TetSource for TetBox {
    fn node_count(&self) -> usize {
        TetBox::node_count(self)
    }

    /// The tetrahedra of the (at most eight) cells around node `a`, in increasing index.
    fn candidates(&self, a: u16, visit: &mut dyn FnMut(usize)) {
        let (ca, cb, cc) = self.dims();
        let (row, layer) = (ca + 1, ((ca + 1) * (cb + 1)).max(1));
        let a = a as usize;
        let (x, y, z) = (a % row, (a / row) % (cb + 1), a / layer);
        let per = match self.split {
            Split::Five => 5,
            Split::Six => 6,
        };
        // Cells (i, j, k) with i in {x - 1, x} and so on, inside the box; the linear cell
        // index i + ca (j + cb k) grows with k, then j, then i, so visiting in that order
        // keeps t increasing.
        let around = |c: usize, n: usize| c.saturating_sub(1)..(c + 1).min(n);
        for k in around(z, cc) {
            for j in around(y, cb) {
                for i in around(x, ca) {
                    let cell = i + ca * (j + cb * k);
                    for local in 0..per {
                        visit(cell * per + local);
                    }
                }
            }
        }
    }

    fn node(&self, i: usize) -> Vec3 {
        let (a, b, _) = self.dims();
        // max(1): no division-by-zero panic path, even though a validated box cannot make
        // the product wrap to 0.
        let (row, layer) = (a + 1, ((a + 1) * (b + 1)).max(1));
        let (x, y, z) = (i % row, (i / row) % (b + 1), i / layer);
        self.origin
            .mul_add(Vec3::new(x as f32, y as f32, z as f32), self.spacing)
    }

    fn tetrahedron_count(&self) -> usize {
        TetBox::tetrahedron_count(self)
    }

    fn tetrahedron(&self, t: usize) -> [u16; 4] {
        // A box has no zero dimension (validate); max(1) keeps a division-by-zero panic path
        // out of the code all the same.
        let (a, b, _) = self.dims();
        let (a, b) = (a.max(1), b.max(1));
        // Literal moduli, so that every table index below is provably in range.
        let cell = match self.split {
            Split::Five => t / 5,
            Split::Six => t / 6,
        };
        let cell = (cell % a, (cell / a) % b, cell / (a * b));
        let corners = match self.split {
            Split::Six => KUHN[t % 6],
            Split::Five if (cell.0 + cell.1 + cell.2) % 2 == 0 => FIVE_ODD[t % 5],
            Split::Five => FIVE_EVEN[t % 5],
        };
        let mut tet = corners.map(|c| self.corner(cell, c));
        // Every cell is a translate of the unit cube (the spacing is positive), so the
        // orientation is the sign of the corners' integer offsets' determinant: exact, and
        // no node positions to compute.
        if unit_cube_volume(corners) < 0 {
            tet.swap(2, 3);
        }
        tet
    }
}

impl TetBox {
    /// Checks the box's own parameters.
    pub fn validate(&self) -> Result<(), Error> {
        if self.cells.contains(&0) || self.node_count() > u16::MAX as usize + 1 {
            return Err(Error::OutOfRange(Param::Dimension));
        }
        positive(self.spacing, Param::Spacing)?;
        finite_vec(self.origin, Param::Position)
    }

    /// Adds the box to `model`; see [`TetSource::build`].
    pub fn build<const N: usize, const S: usize, const T: usize>(
        &self,
        material: &Material,
        model: &mut MeshBuffer<N, S, T>,
    ) -> Result<(), Error> {
        self.validate()?;
        build(self, material, model)
    }
}

/// A mesh from tables: node positions (m) and tetrahedra as node indices, each positively
/// oriented (see [`signed_volume`]). The tables can be `static`, in flash. Its build scans every
/// tetrahedron for every node; [`index`](Self::index) it first for a build linear in the mesh.
#[derive(Clone, Copy)]
pub struct TetMesh<'a> {
    /// Node positions (m).
    pub nodes: &'a [[f32; 3]],
    /// Tetrahedra, four node indices each.
    pub tetrahedra: &'a [[u16; 4]],
}

impl TetSource for TetMesh<'_> {
    fn node_count(&self) -> usize {
        self.nodes.len()
    }
    fn node(&self, i: usize) -> Vec3 {
        let p = self.nodes.get(i).copied().unwrap_or([0.0; 3]);
        Vec3::new(p[0], p[1], p[2])
    }
    fn tetrahedron_count(&self) -> usize {
        self.tetrahedra.len()
    }
    fn tetrahedron(&self, t: usize) -> [u16; 4] {
        self.tetrahedra.get(t).copied().unwrap_or([0; 4])
    }
}

impl<'a> TetMesh<'a> {
    /// Words of storage [`index`](Self::index) needs for `nodes` nodes and `tetrahedra`
    /// tetrahedra: one a node and one more, four a tetrahedron.
    pub const fn index_words(nodes: usize, tetrahedra: usize) -> usize {
        nodes + 1 + 4 * tetrahedra
    }

    /// Lists the tetrahedra around each node into `storage` (a counting sort, `O(N + T)`), so
    /// that a build visits only those: `O(N + T)` instead of `O(N T)`, the same mesh bit for
    /// bit. Refused with `CapacityExceeded(Storage)` when `storage` is shorter than
    /// [`index_words`](Self::index_words), `IndexOutOfRange` when a tetrahedron names a node
    /// past the table; either way the tables are untouched (they are only read).
    ///
    /// ```
    /// use springmesh::mesh::{MeshBuffer, TetMesh, TetSource};
    /// use springmesh::Material;
    /// let nodes = [[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]];
    /// let tets = [[0, 1, 2, 3]];
    /// let mesh = TetMesh { nodes: &nodes, tetrahedra: &tets };
    /// let mut storage = [0u32; TetMesh::index_words(4, 1)];
    /// let mut b: MeshBuffer<4, 6> = MeshBuffer::new();
    /// mesh.index(&mut storage)?.build(&Material::LIVER, &mut b)?;
    /// assert_eq!(b.spring_count(), 6);
    /// # Ok::<(), springmesh::Error>(())
    /// ```
    pub fn index<'s>(&self, storage: &'s mut [u32]) -> Result<IndexedTetMesh<'s>, Error>
    where
        'a: 's,
    {
        let (n, t) = (self.nodes.len(), self.tetrahedra.len());
        let words = Self::index_words(n, t);
        let Some(storage) = storage.get_mut(..words) else {
            return Err(Error::CapacityExceeded(Capacity::Storage));
        };
        let (start, incident) = storage.split_at_mut(n + 1);
        start.fill(0);
        for tet in self.tetrahedra {
            for &v in tet {
                match start.get_mut(v as usize + 1) {
                    Some(c) if (v as usize) < n => *c += 1,
                    _ => return Err(Error::IndexOutOfRange),
                }
            }
        }
        for i in 1..start.len() {
            let before = start.get(i - 1).copied().unwrap_or(0);
            if let Some(c) = start.get_mut(i) {
                *c += before;
            }
        }
        // Each node's list in increasing tetrahedron order: `start[v]` runs as the cursor,
        // ending at the next node's start, and is then shifted back.
        for (k, tet) in self.tetrahedra.iter().enumerate() {
            for &v in tet {
                if let Some(c) = start.get_mut(v as usize) {
                    if let Some(slot) = incident.get_mut(*c as usize) {
                        *slot = k as u32;
                    }
                    *c += 1;
                }
            }
        }
        for i in (1..start.len()).rev() {
            let before = start.get(i - 1).copied().unwrap_or(0);
            if let Some(c) = start.get_mut(i) {
                *c = before;
            }
        }
        if let Some(c) = start.first_mut() {
            *c = 0;
        }
        let (start, incident): (&'s [u32], &'s [u32]) = (start, incident);
        Ok(IndexedTetMesh {
            mesh: *self,
            start,
            incident,
        })
    }
}

/// A [`TetMesh`] with the tetrahedra around each node listed ([`TetMesh::index`]), so that a
/// build visits only those. Builds the same mesh as the `TetMesh`, bit for bit.
#[derive(Clone, Copy)]
pub struct IndexedTetMesh<'a> {
    mesh: TetMesh<'a>,
    /// Where each node's list starts in `incident`; one more for the end.
    start: &'a [u32],
    /// Tetrahedron indices, node by node, each node's increasing.
    incident: &'a [u32],
}

impl TetSource for IndexedTetMesh<'_> {
    fn node_count(&self) -> usize {
        self.mesh.node_count()
    }
    fn node(&self, i: usize) -> Vec3 {
        self.mesh.node(i)
    }
    fn tetrahedron_count(&self) -> usize {
        self.mesh.tetrahedron_count()
    }
    fn tetrahedron(&self, t: usize) -> [u16; 4] {
        self.mesh.tetrahedron(t)
    }
    /// The tetrahedra listed for `a`, each once (a tetrahedron naming `a` twice is listed
    /// twice, and refused by the build as degenerate anyway).
    fn candidates(&self, a: u16, visit: &mut dyn FnMut(usize)) {
        let a = a as usize;
        let (Some(&s), Some(&e)) = (self.start.get(a), self.start.get(a + 1)) else {
            return;
        };
        let mut last = None;
        for &t in self.incident.get(s as usize..e as usize).unwrap_or(&[]) {
            if last != Some(t) {
                visit(t as usize);
            }
            last = Some(t);
        }
    }
}

/// Neighbours `b > a` of node `a` with the summed equivalent edge `sum l_t` (m) of the
/// tetrahedra sharing edge `(a, b)`, `sum V_t` (m^3) of the tetrahedra around `a`, and the
/// other three nodes of each tetrahedron whose lowest node is `a` (for the duplicate check).
/// One lives in the build's frame and is refilled for every node: about 700 bytes.
struct Star {
    partners: Vec<(u16, f32), MAX_DEGREE>,
    lowest: Vec<[u16; 3], MAX_INCIDENT>,
    volume: f32,
}

impl Star {
    const fn new() -> Self {
        Star {
            partners: Vec::new(),
            lowest: Vec::new(),
            volume: 0.0,
        }
    }
}

/// Refills `out` by scanning every tetrahedron for those holding node `a` (all indices
/// already checked). Checks, among the tetrahedra whose lowest node is `a`, that none is
/// repeated.
fn star(
    src: &impl TetSource,
    a: u16,
    volumes: impl Fn([u16; 4]) -> f32,
    out: &mut Star,
) -> Result<(), Error> {
    out.partners.clear();
    out.lowest.clear();
    out.volume = 0.0;
    let count = src.tetrahedron_count();
    let mut result = Ok(());
    src.candidates(a, &mut |t| {
        if result.is_err() || t >= count {
            return;
        }
        let tet = src.tetrahedron(t);
        if tet.contains(&a) {
            result = add_to_star(out, a, tet, volumes(tet));
        }
    });
    result?;
    // Partners in index order, so that a build's springs come sorted by (i, j): the force
    // loop then walks memory in order, and a baked copy of the mesh matches it bit for bit.
    insertion_sort(&mut out.partners, |p| p.0);
    Ok(())
}

/// Adds tetrahedron `tet` of volume `v` (m^3), which holds node `a`, to `a`'s star.
fn add_to_star(out: &mut Star, a: u16, tet: [u16; 4], v: f32) -> Result<(), Error> {
    out.volume += v;
    let l = equivalent_edge(v);
    for &b in tet.iter().filter(|&&b| b > a) {
        match out.partners.iter_mut().find(|p| p.0 == b) {
            Some(p) => p.1 += l,
            None => out
                .partners
                .push((b, l))
                .map_err(|_| Error::CapacityExceeded(Capacity::NodeDegree))?,
        }
    }
    let mut sorted = tet;
    insertion_sort(&mut sorted, |x| *x);
    if sorted[0] == a {
        let rest = [sorted[1], sorted[2], sorted[3]];
        if out.lowest.contains(&rest) {
            return Err(Error::Duplicate);
        }
        out.lowest
            .push(rest)
            .map_err(|_| Error::CapacityExceeded(Capacity::NodeDegree))?;
    }
    Ok(())
}

/// Sorts a short slice by `key`. Not `sort_unstable`: its order-violation check is a panic
/// path, and these slices hold at most `MAX_INCIDENT` items.
fn insertion_sort<X>(v: &mut [X], key: impl Fn(&X) -> u16) {
    for i in 1..v.len() {
        let mut j = i;
        while j > 0 && key(&v[j - 1]) > key(&v[j]) {
            v.swap(j - 1, j);
            j -= 1;
        }
    }
}

/// Checks `material`, then writes the mesh as one transaction: a failure anywhere leaves
/// `model` as it was.
fn build<const N: usize, const S: usize, const T: usize>(
    src: &impl TetSource,
    material: &Material,
    model: &mut MeshBuffer<N, S, T>,
) -> Result<(), Error> {
    material.validate()?;
    model.transaction(|model| write(src, material, model))
}

// Out of line: its star of a node's neighbours is most of a kilobyte, which a caller that
// inlined it would keep in its own frame (the STM32F405's main, 1,112 B).
#[inline(never)]
fn write<const N: usize, const S: usize, const T: usize>(
    src: &impl TetSource,
    material: &Material,
    model: &mut MeshBuffer<N, S, T>,
) -> Result<(), Error> {
    let n = src.node_count();
    let base = model.node_count();
    if base + n > N.min(u16::MAX as usize + 1) {
        return Err(Error::CapacityExceeded(Capacity::Nodes));
    }
    if T > 0 && model.mesh().tetrahedra().len() + src.tetrahedron_count() > T {
        return Err(Error::CapacityExceeded(Capacity::Tetrahedra));
    }
    let volume = volumes(src);
    let mut s = Star::new();
    let edges = check_mesh(src, &mut s)?;
    if model.spring_count() + edges > S {
        return Err(Error::CapacityExceeded(Capacity::Springs));
    }
    let (scale, volume_stiffness) = match material.elasticity {
        Elasticity::Springs => (1.0, 0.0),
        Elasticity::SpringsAndVolume => {
            if T == 0 {
                return Err(Error::CapacityExceeded(Capacity::Tetrahedra));
            }
            calibrate(src, material, volume, &mut s)?
        }
    };
    let volume_damping = match material.damping {
        Damping::StiffnessProportional { time } => time * volume_stiffness,
        Damping::Ratio { .. } => 0.0,
    };
    // Everything is checked: from here on nothing fails.
    let rho = material.density;
    for a in (0..n).map(|a| a as u16) {
        star(src, a, volume, &mut s)?;
        model.add_node(src.node(a as usize), rho * s.volume / 4.0)?;
    }
    for a in (0..n).map(|a| a as u16) {
        star(src, a, volume, &mut s)?;
        for &(b, sum_l) in s.partners.iter() {
            let (ia, ib) = (base as u16 + a, base as u16 + b);
            let k = scale * LLOYD_FACTOR * material.youngs_modulus * sum_l;
            let mass = |i: u16| {
                model
                    .mesh()
                    .masses()
                    .get(i as usize)
                    .copied()
                    .unwrap_or(0.0)
            };
            let c = material.damping_for(k, mass(ia), mass(ib));
            model.add_spring(ia, ib, k, c)?;
        }
    }
    if T > 0 {
        for t in 0..src.tetrahedron_count() {
            let tet = src.tetrahedron(t);
            model.push_tetrahedron(
                Tetrahedron {
                    nodes: tet.map(|i| base as u16 + i),
                    rest_volume: volume(tet),
                },
                VolumeTerm::new(volume_stiffness, volume_damping),
            )?;
        }
    }
    Ok(())
}

/// Checks `src`'s positions, indices, tetrahedra and nodes, as a build does; returns its
/// number of edges (the springs it would make). `s` is the build's star, lent as scratch.
fn check_mesh(src: &impl TetSource, s: &mut Star) -> Result<usize, Error> {
    let n = src.node_count();
    for i in 0..n {
        finite_vec(src.node(i), Param::Position)?;
    }
    let corners = |tet: [u16; 4]| tet.map(|i| src.node(i as usize));
    for t in 0..src.tetrahedron_count() {
        let tet = src.tetrahedron(t);
        if tet.iter().any(|&i| i as usize >= n) {
            return Err(Error::IndexOutOfRange);
        }
        let q = quality(corners(tet));
        if q < 0.0 {
            return Err(Error::InvertedTetrahedron);
        }
        if q.is_nan() || q < MIN_QUALITY {
            return Err(Error::DegenerateTetrahedron);
        }
    }
    let volume = volumes(src);
    let mut edges = 0;
    for a in (0..n).map(|a| a as u16) {
        star(src, a, volume, s)?;
        if s.volume <= 0.0 {
            return Err(Error::UnusedNode);
        }
        edges += s.partners.len();
    }
    Ok(edges)
}

/// The signed volume (m^3) of a tetrahedron of `src` by its nodes: one closure type for every
/// caller, so that `star` and `calibrate` are built once.
fn volumes(src: &impl TetSource) -> impl Fn([u16; 4]) -> f32 + Copy + '_ {
    move |tet| signed_volume(tet.map(|i| src.node(i as usize)))
}

/// [`TetSource::check_material`]: the build's checks of the mesh and the material, and the
/// calibration of the volume terms, with nothing written.
fn check_material(src: &impl TetSource, material: &Material) -> Result<(), Error> {
    material.validate()?;
    let mut s = Star::new();
    check_mesh(src, &mut s)?;
    if material.elasticity == Elasticity::SpringsAndVolume {
        let volume = volumes(src);
        calibrate(src, material, volume, &mut s)?;
    }
    Ok(())
}

/// The springs' scale and the volume stiffness (Pa) that give `src`'s mesh `material`'s E and
/// nu: `OutOfRange(PoissonsRatio)` when nu is below what its springs alone give (a volume
/// term cannot lower it).
///
/// Under a uniform strain every spring stretches affinely, so the springs store the elastic
/// tensor `C = sum k l^2 m m^T / V` (Voigt, `m = (n_x^2, n_y^2, n_z^2, n_y n_z, n_x n_z,
/// n_x n_y)`, `n` a spring's direction, `l` its length, `V` the mesh's volume), and a volume
/// term of stiffness `k_v` adds `k_v` to its upper 3 x 3 block (see
/// [`volume`](crate::volume)). A mesh pulled along an axis then has `E = 1 / S_aa` and
/// `nu = -S_ba / S_aa` (`S = C^-1`), averaged over the three axes: the full tensor, as a
/// lattice's diagonal springs couple stretch to shear (the 6-split's one body diagonal does).
/// Scaling the springs scales `E` and leaves `nu`, which rises with `k_v / scale`: a fixed
/// bisection finds that ratio for the material's nu, then the scale for its E.
/// `s` is the build's star, lent as scratch.
fn calibrate(
    src: &impl TetSource,
    material: &Material,
    volume: impl Fn([u16; 4]) -> f32 + Copy,
    s: &mut Star,
) -> Result<(f32, f32), Error> {
    let mut c = [[0.0f32; 6]; 6];
    let mut total = 0.0f32;
    for a in (0..src.node_count()).map(|a| a as u16) {
        star(src, a, volume, s)?;
        total += s.volume / 4.0;
        let xa = src.node(a as usize);
        for &(b, sum_l) in s.partners.iter() {
            let k = LLOYD_FACTOR * material.youngs_modulus * sum_l;
            let d = src.node(b as usize) - xa;
            let l2 = d.length_squared();
            let m = [
                d.x * d.x,
                d.y * d.y,
                d.z * d.z,
                d.y * d.z,
                d.x * d.z,
                d.x * d.y,
            ];
            for (row, mi) in c.iter_mut().zip(m) {
                for (cij, mj) in row.iter_mut().zip(m) {
                    *cij += k * mi * mj / l2;
                }
            }
        }
    }
    if total.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
        return Err(Error::OutOfRange(Param::Dimension));
    }
    for row in c.iter_mut() {
        for cij in row.iter_mut() {
            *cij /= total;
        }
    }
    let (e, nu) = (material.youngs_modulus, material.poissons_ratio);
    // k_v / scale = c_11 t / (1 - t) maps t in [0, 1) onto [0, inf).
    let unit = (c[0][0] + c[1][1] + c[2][2]) / 3.0;
    let ratio = |t: f32| unit * t / (1.0 - t);
    let (e0, nu0) = uniaxial(&c, 0.0).ok_or(Error::OutOfRange(Param::Dimension))?;
    if e0.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
        return Err(Error::OutOfRange(Param::Dimension));
    }
    if nu0 > nu {
        return Err(Error::OutOfRange(Param::PoissonsRatio));
    }
    let (mut lo, mut hi) = (0.0f32, 1.0f32);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        match uniaxial(&c, ratio(mid)) {
            Some((_, n)) if n < nu => lo = mid,
            _ => hi = mid,
        }
    }
    let beta = ratio(0.5 * (lo + hi));
    let (e1, _) = uniaxial(&c, beta).ok_or(Error::OutOfRange(Param::PoissonsRatio))?;
    let scale = e / e1;
    let k_v = scale * beta;
    if !(scale.is_finite() && scale > 0.0 && k_v.is_finite()) {
        return Err(Error::OutOfRange(Param::PoissonsRatio));
    }
    Ok((scale, k_v))
}

/// Young's modulus and Poisson's ratio of the elastic tensor `c` (Voigt, Pa) with `beta`
/// (Pa) added to its upper 3 x 3 block, each pulled along x, y and z and averaged; `None`
/// when the tensor is not positive definite.
fn uniaxial(c: &[[f32; 6]; 6], beta: f32) -> Option<(f32, f32)> {
    let mut a = *c;
    for row in a.iter_mut().take(3) {
        for cij in row.iter_mut().take(3) {
            *cij += beta;
        }
    }
    // Cholesky, a = L L^T, in place in the lower triangle.
    for j in 0..6 {
        let row_j = a[j];
        let d = row_j[j] - row_j.iter().take(j).map(|v| v * v).sum::<f32>();
        if d.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
            return None;
        }
        let d = crate::math::sqrt(d);
        a[j][j] = d;
        for row_i in a.iter_mut().skip(j + 1) {
            let dot: f32 = row_i.iter().zip(&row_j).take(j).map(|(x, y)| x * y).sum();
            row_i[j] = (row_i[j] - dot) / d;
        }
    }
    let (mut e, mut nu) = (0.0f32, 0.0f32);
    for axis in 0..3 {
        // s = S e_axis: forward and back substitution.
        let mut s = [0.0f32; 6];
        s[axis] = 1.0;
        for i in 0..6 {
            let mut v = s[i];
            for k in 0..i {
                v -= a[i][k] * s[k];
            }
            s[i] = v / a[i][i];
        }
        for i in (0..6).rev() {
            let mut v = s[i];
            for k in i + 1..6 {
                v -= a[k][i] * s[k];
            }
            s[i] = v / a[i][i];
        }
        let saa = s[axis];
        e += 1.0 / saa / 3.0;
        let others: f32 = (0..3).filter(|&b| b != axis).map(|b| s[b]).sum();
        nu += -others / (2.0 * saa) / 3.0;
    }
    Some((e, nu))
}

crate::summary::summary!("TetMesh", impl['a] TetMesh<'a>, |m| {
    nodes: m.nodes.len(),
    tetrahedra: m.tetrahedra.len(),
});

crate::summary::summary!("IndexedTetMesh", impl['a] IndexedTetMesh<'a>, |m| {
    nodes: m.mesh.nodes.len(),
    tetrahedra: m.mesh.tetrahedra.len(),
    incidences: m.incident.len(),
});

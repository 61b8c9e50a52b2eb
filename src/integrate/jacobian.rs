//! The implicit step's matrix `h D + h^2 K`, assembled once a step into 3 x 3
//! blocks, one a node and one an edge, instead of rebuilt inside every conjugate-gradient
//! product.
//!
//! The matrix-free product ([`ImplicitEuler`](super::ImplicitEuler)'s default) takes a square
//! root and a division a spring, and a tetrahedron's gradients, in every CG iteration: most of
//! a step's work. At fixed positions the matrix is sparse with the mesh's own pattern: a block
//! on each node and one on each edge, and every tetrahedron edge carries a spring. So a
//! spring adds its `B = a I + b n n^T` (`a = h^2 k (1 - l0/l)^+`, `b = h^2 k l0/l + h c`) to
//! its two nodes' blocks and `-B` to its edge's; a tetrahedron its `c g_a g_b^T` to its four
//! nodes' and six edges' blocks (its edges found once, by [`Jacobian::set_up`]). A CG product
//! is then a 3 x 3 multiply a node and two an edge: loads, multiplies and adds. The caller
//! owns the storage, sized by the mesh's capacities: `24 N + 36 S + 12 T` bytes.

use crate::block_loop::{add_product, add_springs, add_tetrahedron, FLIP, PAIRS};
use crate::error::{Capacity, Error};
use crate::math::{sqrt, Vec3};
use crate::mesh::Mesh;

/// The assembled matrix of a mesh of up to `N` nodes, `S` springs and `T` tetrahedra, for
/// [`ImplicitEuler::step_assembled`](super::ImplicitEuler::step_assembled).
#[derive(Clone)]
pub struct Jacobian<const N: usize, const S: usize, const T: usize> {
    /// A node's block (kg), symmetric: `xx yy zz xy xz yz`.
    nodes: [[f32; 6]; N],
    /// An edge's block (kg), row-major: spring `(i, j)`'s `J_ij`; `J_ji` is its transpose.
    edges: [[f32; 9]; S],
    /// A tetrahedron's six edges (in [`PAIRS`]' order) as spring indices; the high bit set
    /// where the spring runs from the pair's second corner to its first.
    map: [[u16; 6]; T],
    /// The node, spring and tetrahedron counts of the mesh [`set_up`](Self::set_up) mapped.
    mapped: Option<(usize, usize, usize)>,
}

impl<const N: usize, const S: usize, const T: usize> Default for Jacobian<N, S, T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const S: usize, const T: usize> Jacobian<N, S, T> {
    /// Empty storage. `const`, so that it can be a `static`.
    pub const fn new() -> Self {
        Jacobian {
            nodes: [[0.0; 6]; N],
            edges: [[0.0; 9]; S],
            map: [[0; 6]; T],
            mapped: None,
        }
    }

    /// Finds each tetrahedron's six edges among the mesh's springs: set-up work, once a mesh
    /// (`O(T S)`, a scan of the springs an edge). Refused, and the storage left unmapped, with
    /// [`Error::CapacityExceeded`] where the mesh does not fit, or [`Error::MissingEdge`] where
    /// a tetrahedron's edge has no spring (the builders and the baker put one on every edge),
    /// or more than `2^15` springs.
    pub fn set_up(&mut self, mesh: &Mesh<'_>) -> Result<(), Error> {
        self.mapped = None;
        let springs = mesh.springs();
        if mesh.node_count() > N {
            return Err(Error::CapacityExceeded(Capacity::Nodes));
        }
        if springs.len() > S || springs.len() >= FLIP as usize {
            return Err(Error::CapacityExceeded(Capacity::Springs));
        }
        if mesh.tetrahedra().len() > T {
            return Err(Error::CapacityExceeded(Capacity::Tetrahedra));
        }
        for (t, map) in mesh.tetrahedra().iter().zip(&mut self.map) {
            for ((a, b), entry) in PAIRS.iter().zip(map.iter_mut()) {
                let (na, nb) = (t.nodes[*a], t.nodes[*b]);
                let found = springs
                    .iter()
                    .position(|s| (s.i == na && s.j == nb) || (s.i == nb && s.j == na));
                let Some(k) = found else {
                    return Err(Error::MissingEdge);
                };
                let flip = springs.get(k).is_some_and(|s| s.i == nb);
                *entry = k as u16 | if flip { FLIP } else { 0 };
            }
        }
        self.mapped = Some((mesh.node_count(), springs.len(), mesh.tetrahedra().len()));
        Ok(())
    }

    /// Whether [`set_up`](Self::set_up) mapped a mesh of `mesh`'s counts.
    pub(crate) fn is_set_up_for(&self, mesh: &Mesh<'_>) -> bool {
        self.mapped
            == Some((
                mesh.node_count(),
                mesh.springs().len(),
                mesh.tetrahedra().len(),
            ))
    }

    /// Assembles `h D + h^2 K` of `mesh` at positions `x` (m), `h` in s: the springs' blocks
    /// (a repulsive spring's only while it is compressed) and the volume terms' Gauss-Newton
    /// part, as the matrix-free product has them.
    #[allow(unsafe_code)]
    pub(crate) fn assemble(&mut self, mesh: &Mesh<'_>, x: &[Vec3], h: f32) {
        for b in self.nodes.iter_mut() {
            *b = [0.0; 6];
        }
        add_springs(mesh, x, (h * h, h), (&mut self.nodes, &mut self.edges));
        if x.len() < mesh.node_count() {
            // Positions shorter than the mesh, which every step refuses before it gets here:
            // NaN blocks make the step report divergence.
            self.nodes.fill([f32::NAN; 6]);
            return;
        }
        let terms = mesh.volume_terms();
        for ((t, term), map) in mesh.tetrahedra().iter().zip(terms).zip(&self.map) {
            let k = (h * h * term.stiffness + h * term.damping) / (36.0 * t.rest_volume);
            let root = sqrt(if k > 0.0 { k } else { 0.0 });
            // SAFETY: `mesh` is the one `set_up` mapped (`is_set_up_for`, checked by every
            // caller): its node count is at most `N` and at most `x`'s length (checked
            // above), each tetrahedron's corners are below it (a `Mesh`'s invariant), and
            // every map entry set up is a spring below `S`.
            unsafe { add_tetrahedron(x, (&mut self.nodes, &mut self.edges), t, map, root) };
        }
    }

    /// `q += (h D + h^2 K) p`, from the last [`assemble`](Self::assemble) of `mesh`
    /// ([`block_loop`](crate::block_loop)).
    pub(crate) fn add_product(&self, mesh: &Mesh<'_>, p: &[Vec3], q: &mut [Vec3]) {
        add_product(mesh, (&self.nodes, &self.edges), p, q);
    }

    /// A third of each node block's trace (kg) into `diag`, where the entry is not a pinned
    /// node's 0: the assembled matrix's part of the Jacobi preconditioner.
    pub(crate) fn add_diagonal(&self, diag: &mut [f32]) {
        for (d, b) in diag.iter_mut().zip(&self.nodes) {
            if *d != 0.0 {
                *d += (b[0] + b[1] + b[2]) / 3.0;
            }
        }
    }
}

crate::summary::summary!("Jacobian", impl[const N: usize, const S: usize, const T: usize] Jacobian<N, S, T>, |j| {
    nodes: N,
    springs: S,
    tetrahedra: T,
    set_up: j.mapped.is_some(),
});

//! [`State`]: what a step changes, positions, velocities and the force scratch, in RAM.

use crate::error::{finite_vec, Error, Param};
use crate::lengths::SpringLengths;
use crate::load::Load;
use crate::math::Vec3;
use crate::mesh::Mesh;
use crate::spring::Spring;

/// The moving part of a simulation of at most `N` nodes: positions (m), velocities (m/s) and
/// the net force (N) of the last evaluation, 36 bytes a node plus two words
/// ([`State::BYTES`]). The mesh it moves is borrowed by each call, never held.
///
/// A state belongs to one mesh: [`reset`](Self::reset) sizes it for a mesh and puts every node
/// at rest there, and a step refuses ([`Error::StateMismatch`]) a mesh of another node count.
///
/// ```
/// use springmesh::{mesh::MeshBuffer, State, Vec3};
/// let mut b: MeshBuffer<2, 0> = MeshBuffer::new();
/// b.add_node(Vec3::ZERO, 1.0).unwrap();
/// b.add_node(Vec3::new(0.01, 0.0, 0.0), 1.0).unwrap();
/// let mut state: State<2> = State::new();
/// state.reset(&b.mesh());
/// assert_eq!(state.positions()[1], Vec3::new(0.01, 0.0, 0.0));
/// assert_eq!(state.set_position(2, Vec3::ZERO), Err(springmesh::Error::IndexOutOfRange));
/// ```
#[derive(Clone)]
pub struct State<const N: usize> {
    nodes: usize,
    /// Positions (m).
    pub(crate) pos: [Vec3; N],
    /// Velocities (m/s).
    pub(crate) vel: [Vec3; N],
    /// Net force (N) of the last evaluation: springs, dampers and loads. Scratch for the
    /// stability bounds too.
    pub(crate) force: [Vec3; N],
    /// Bumped by every change of velocity (and every step), so that integrators keeping
    /// history (Stormer Verlet's `x - x_old`, a velocity) know when theirs is stale. Moving a
    /// node does not bump it: the history is a velocity, still valid at the new position.
    pub(crate) revision: u32,
    /// Bumped by every move of a node from outside a step ([`set_position`](Self::set_position),
    /// a reset), so that kept spring lengths know when theirs are stale.
    pub(crate) placement: u32,
}

impl<const N: usize> Default for State<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> State<N> {
    /// Bytes of RAM the state takes, for sizing a chip.
    pub const BYTES: usize = core::mem::size_of::<Self>();

    /// A state of no nodes. `const`, so it can live in a `static`.
    pub const fn new() -> Self {
        State {
            nodes: 0,
            pos: [Vec3::ZERO; N],
            vel: [Vec3::ZERO; N],
            force: [Vec3::ZERO; N],
            revision: 0,
            placement: 0,
        }
    }

    /// Sizes the state for `mesh` and puts every node at its rest position, at rest; or
    /// refuses, changing nothing, when the mesh has more than `N` nodes.
    pub fn reset(&mut self, mesh: &Mesh<'_>) -> Result<(), Error> {
        let n = mesh.node_count();
        if n > N {
            return Err(Error::CapacityExceeded(crate::error::Capacity::Nodes));
        }
        // Every node is then new: `follow` puts each at rest.
        self.nodes = 0;
        self.follow(mesh);
        Ok(())
    }

    /// Appends the nodes of `mesh` past this state's count at their rest positions, at rest,
    /// keeping the others (for a mesh that grew); drops nodes the mesh no longer has.
    pub(crate) fn follow(&mut self, mesh: &Mesh<'_>) {
        let n = mesh.node_count().min(N);
        for i in self.nodes.min(n)..n {
            if let (Some(x), Some(v), Some(f), Some(r)) = (
                self.pos.get_mut(i),
                self.vel.get_mut(i),
                self.force.get_mut(i),
                mesh.rest_positions().get(i),
            ) {
                *x = *r;
                *v = Vec3::ZERO;
                *f = Vec3::ZERO;
            }
        }
        self.nodes = n;
        self.touch();
        self.placement = self.placement.wrapping_add(1);
    }

    pub(crate) fn touch(&mut self) {
        self.revision = self.revision.wrapping_add(1);
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.min(N)
    }

    /// Positions (m), one per node.
    pub fn positions(&self) -> &[Vec3] {
        &self.pos[..self.node_count()]
    }

    /// Velocities (m/s), one per node.
    pub fn velocities(&self) -> &[Vec3] {
        &self.vel[..self.node_count()]
    }

    /// Net forces (N) of the last step's force evaluation (a fixed-work implicit step's is
    /// where its last Newton iteration started, not its end). At a pinned node this is the
    /// force the pin must hold against, negated: the reaction. The stability bounds use this
    /// buffer as scratch: after them it holds nothing meaningful until the next step.
    pub fn forces(&self) -> &[Vec3] {
        &self.force[..self.node_count()]
    }

    fn node_index(&self, i: u16) -> Result<usize, Error> {
        crate::error::index(i, self.node_count())
    }

    /// Moves node `i` to `position` (m), keeping its velocity. For a pinned node this is how
    /// an attachment or a grasped node is driven, every tick if need be: integrators that keep
    /// history keep it (the free nodes' motion goes on as it was).
    pub fn set_position(&mut self, i: u16, position: Vec3) -> Result<(), Error> {
        finite_vec(position, Param::Position)?;
        let i = self.node_index(i)?;
        self.pos[i] = position;
        self.placement = self.placement.wrapping_add(1);
        Ok(())
    }

    /// Sets the velocity (m/s) of node `i`. A pinned node is never accelerated, so a
    /// velocity given to it is kept: zero holds it still, anything else drives it.
    pub fn set_velocity(&mut self, i: u16, velocity: Vec3) -> Result<(), Error> {
        finite_vec(velocity, Param::Velocity)?;
        let i = self.node_index(i)?;
        self.vel[i] = velocity;
        self.touch();
        Ok(())
    }

    /// Distance (m) of node `i` from its rest position in `mesh`; 0 for an index out of
    /// range.
    pub fn displacement(&self, mesh: &Mesh<'_>, i: u16) -> f32 {
        match (
            self.positions().get(i as usize),
            mesh.rest_positions().get(i as usize),
        ) {
            (Some(p), Some(r)) => (*p - *r).length(),
            _ => 0.0,
        }
    }

    /// The largest displacement (m) of any node from its rest position.
    pub fn max_displacement(&self, mesh: &Mesh<'_>) -> f32 {
        self.positions()
            .iter()
            .zip(mesh.rest_positions())
            .map(|(p, r)| (*p - *r).length())
            .fold(0.0, f32::max)
    }

    /// Kinetic energy (J).
    pub fn kinetic_energy(&self, mesh: &Mesh<'_>) -> f32 {
        self.velocities()
            .iter()
            .zip(mesh.masses())
            .map(|(v, m)| 0.5 * m * v.length_squared())
            .sum()
    }

    /// Elastic energy (J) stored in the springs.
    pub fn elastic_energy(&self, mesh: &Mesh<'_>) -> f32 {
        let (ordinary, repulsive) = mesh.spring_runs();
        let x = self.positions();
        let e = |s: &Spring, only_compressed: bool| {
            let at = |i: u16| x.get(i as usize).copied().unwrap_or(Vec3::ZERO);
            let d = at(s.j) - at(s.i);
            if only_compressed && d.length() > s.rest {
                0.0
            } else {
                s.energy(d)
            }
        };
        ordinary.iter().map(|s| e(s, false)).sum::<f32>()
            + repulsive.iter().map(|s| e(s, true)).sum::<f32>()
            + crate::volume::energy(mesh.tetrahedra(), mesh.volume_terms(), x)
    }

    /// Potential energy (J) of the free nodes in gravity and in the point forces, both taken
    /// as constant fields: `-sum (m g + f) . x`.
    pub fn load_energy(&self, mesh: &Mesh<'_>, loads: &dyn Load) -> f32 {
        let g = loads.gravity();
        let x = self.positions();
        let free = |i: usize| mesh.inverse_masses().get(i).is_some_and(|w| *w != 0.0);
        let mut e: f32 = x
            .iter()
            .zip(mesh.masses())
            .enumerate()
            .filter(|(i, _)| free(*i))
            .map(|(_, (p, m))| -(g * *m).dot(*p))
            .sum();
        loads.point_forces(&mut |i, f| {
            if let (true, Some(p)) = (free(i as usize), x.get(i as usize)) {
                e -= f.dot(*p);
            }
        });
        e
    }

    /// Total mechanical energy (J): kinetic, elastic and load.
    pub fn energy(&self, mesh: &Mesh<'_>, loads: &dyn Load) -> f32 {
        self.kinetic_energy(mesh) + self.elastic_energy(mesh) + self.load_energy(mesh, loads)
    }

    /// Linear momentum (kg m/s) of the free nodes.
    pub fn momentum(&self, mesh: &Mesh<'_>) -> Vec3 {
        self.velocities()
            .iter()
            .zip(mesh.masses().iter().zip(mesh.inverse_masses()))
            .filter(|(_, (_, w))| **w != 0.0)
            .fold(Vec3::ZERO, |p, (v, (m, _))| p.mul_add(*v, *m))
    }

    /// Writes the loads into the force buffer: `m g` on every node, then the point forces.
    pub(crate) fn apply_loads(&mut self, mesh: &Mesh<'_>, loads: &dyn Load) {
        let n = self.node_count();
        crate::node_loop::weights(&mut self.force[..n], mesh.masses(), loads.gravity());
        self.add_point_forces(loads);
    }

    fn add_point_forces(&mut self, loads: &dyn Load) {
        let force = &mut self.force[..self.nodes.min(N)];
        loads.point_forces(&mut |i, f| {
            if let Some(x) = force.get_mut(i as usize) {
                *x += f;
            }
        });
    }

    /// Inlined, so that each integrator links only the spring loops of the lengths it uses.
    #[inline(always)]
    fn add_spring_forces(&mut self, mesh: &Mesh<'_>, lengths: SpringLengths<'_>) {
        self.add_springs_alone(mesh, lengths);
        if mesh.has_volume_terms() {
            let n = self.node_count();
            let (x, v, f) = (&self.pos[..n], &self.vel[..n], &mut self.force[..n]);
            // SAFETY: a Mesh's tetrahedra index its nodes (checked when it was built or lent),
            // and x, v and f hold exactly its node count (the step's start checked the state
            // against the mesh).
            #[allow(unsafe_code)]
            unsafe {
                crate::volume_loop::accumulate(
                    mesh.tets,
                    mesh.volume,
                    mesh.has_volume_dampers(),
                    x,
                    v,
                    f,
                )
            };
        }
    }

    /// The springs' forces, not the volume terms'.
    #[inline(always)]
    fn add_springs_alone(&mut self, mesh: &Mesh<'_>, lengths: SpringLengths<'_>) {
        let n = self.node_count();
        let (x, v, f) = (&self.pos[..n], &self.vel[..n], &mut self.force[..n]);
        match lengths {
            SpringLengths::Exact => crate::spring_loop::accumulate(mesh, x, v, f),
            SpringLengths::Refined { inv, fresh } => {
                if !fresh {
                    crate::lengths::set_exactly(inv, mesh, x);
                }
                crate::spring_loop::accumulate_refined(mesh, x, v, f, inv)
            }
        }
    }

    /// Evaluates the net force on every node into the force buffer from the present
    /// positions and velocities: loads, springs and dampers. Same work for any state.
    pub(crate) fn compute_forces(&mut self, mesh: &Mesh<'_>, loads: &dyn Load) {
        self.compute_forces_with(mesh, loads, SpringLengths::Exact);
    }

    /// [`compute_forces`](Self::compute_forces) without the volume terms, for an integrator
    /// that applies them as constraints (PBD).
    pub(crate) fn compute_spring_forces(&mut self, mesh: &Mesh<'_>, loads: &dyn Load) {
        self.apply_loads(mesh, loads);
        self.add_springs_alone(mesh, SpringLengths::Exact);
    }

    /// [`compute_forces`](Self::compute_forces), the springs' lengths found as `lengths` says.
    #[inline(always)]
    pub(crate) fn compute_forces_with(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        lengths: SpringLengths<'_>,
    ) {
        self.apply_loads(mesh, loads);
        self.add_spring_forces(mesh, lengths);
    }

    /// Drifts every node by `x += v h` (`h` in s), then evaluates the forces at the new
    /// positions, as [`compute_forces`](Self::compute_forces): the first half of position
    /// Verlet, with the drift and the weights in one pass.
    #[inline(always)]
    pub(crate) fn drift_then_forces(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        h: f32,
        lengths: SpringLengths<'_>,
    ) {
        let n = self.node_count();
        crate::node_loop::drift_weights(
            &mut self.pos[..n],
            &self.vel[..n],
            &mut self.force[..n],
            mesh.masses(),
            h,
            loads.gravity(),
        );
        self.add_point_forces(loads);
        self.add_spring_forces(mesh, lengths);
    }

    /// The kick `v += f (w a)` and the drift `x += v b` (`a`, `b` in s) of every node, kick
    /// first or drift first (with the old velocities), with the forces of the last evaluation;
    /// returns the divergence sum for [`finish`](Self::finish). `FEWEST_CYCLES` picks the loop
    /// written for cycles over the one written for instructions (the same results).
    pub(crate) fn update_nodes<const KICK_FIRST: bool, const FEWEST_CYCLES: bool>(
        &mut self,
        mesh: &Mesh<'_>,
        a: f32,
        b: f32,
    ) -> f32 {
        let n = self.node_count();
        crate::node_loop::update::<KICK_FIRST, FEWEST_CYCLES>(
            &mut self.pos[..n],
            &mut self.vel[..n],
            &self.force[..n],
            mesh.inverse_masses(),
            a,
            b,
        )
    }

    /// The divergence sum of [`finish`](Self::finish), for integrators that update the nodes
    /// their own way.
    pub(crate) fn square_sum(&self) -> f32 {
        self.positions()
            .iter()
            .zip(self.velocities())
            .fold(0.0, |s, (x, v)| {
                s + (x.length_squared() + v.length_squared())
            })
    }

    /// Ends a step: reports divergence when a position or velocity is not finite, or so large
    /// that its square is not ([`Vec3::is_finite`]). `sum` is `|x|^2 + |v|^2` over every node,
    /// summed by the node loop: finite exactly when every term is, so one compare tells a
    /// good step, which is then the same work whatever the state. Only a step whose sum is not
    /// finite scans the nodes again, to name the first bad one (or to find that only the sum
    /// overflowed: then the step is good).
    pub(crate) fn finish(&mut self, sum: f32) -> Result<(), Error> {
        self.touch();
        if sum.is_finite() {
            return Ok(());
        }
        match self
            .positions()
            .iter()
            .zip(self.velocities())
            .position(|(p, v)| !(p.is_finite() && v.is_finite()))
        {
            Some(bad) => Err(Error::Diverged { node: bad as u16 }),
            None => Ok(()),
        }
    }

    /// [`finish`](Self::finish) for integrators that updated the nodes their own way.
    pub(crate) fn finish_step(&mut self) -> Result<(), Error> {
        let sum = self.square_sum();
        self.finish(sum)
    }
}

crate::summary::summary!("State", impl[const N: usize] State<N>, |s| {
    nodes: s.node_count(),
    capacity: N,
});

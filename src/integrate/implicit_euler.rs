//! Implicit Euler by Newton-Raphson with matrix-free conjugate gradients, and its settings.

use super::jacobian::Jacobian;
use super::{begin, Integrator, StepReport};
use crate::cg_loop::{direction, dot, update};
use crate::contact::coupling::{ImplicitCoupling, View};
use crate::error::{positive, Error, Param};
use crate::load::Load;
use crate::math::Vec3;
use crate::mesh::Mesh;
use crate::spring::Spring;
use crate::state::State;

/// The settings field of a new integrator: all zero bits (see [`ImplicitEuler::new`]).
const UNSET: NewtonSettings = NewtonSettings {
    newton_iterations: 0,
    cg_iterations: 0,
    tolerance: 0.0,
    termination: Termination::FixedWork,
    start: NewtonStart::Prediction,
};

/// Most Newton iterations a step may be set to run.
pub const MAX_NEWTON_ITERATIONS: u16 = 64;
/// Most conjugate-gradient iterations per Newton iteration.
pub const MAX_CG_ITERATIONS: u16 = 4096;

/// `r . z` (preconditioned residual squared, kg m^2) below which CG's direction is zeroed: far below
/// any tolerance a step can ask for, far above f32's subnormal range.
const CG_FLOOR: f32 = 1.0e-30;
/// The same floor relative to the start of the solve, 1e-5 in the residual: f32's round-off in
/// the Jacobian products is about there, and below it the products of small directions and
/// small steps reach subnormals (seen on a 200-node sheet at 0.1 ms: 3 times slower). Newton's
/// next iteration starts from a fresh residual, so the step's accuracy is not capped by it.
const CG_RELATIVE_FLOOR: f32 = 1.0e-10;

/// When the solver loops stop.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Termination {
    /// Run exactly the caps, every step: the same work whatever the state, for loops that
    /// need constant time. The default. Nothing reads a residual after the last iteration,
    /// so none is evaluated: the report's residual, and the state's forces, are those that
    /// iteration started from.
    FixedWork,
    /// Stop Newton when the residual norm is below the tolerance and CG when its residual is
    /// below a tenth of it: less work on easy steps, never more than the caps.
    Tolerance,
}

/// Where a step's Newton iterations start.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum NewtonStart {
    /// The explicit prediction `x_n + h v_n`: exact in free flight, the better start for
    /// several iterations. The default.
    Prediction,
    /// The present positions `x_n`, at rest relative to them: the matrix and a pushing-only
    /// coupling are linearised where the mesh is, and one iteration is Baraff and Witkin's
    /// step. From the prediction, one iteration against a stiff pushing-only coupling lets
    /// go wherever the prediction lifts off and comes back deep the step after: held under
    /// 2 kN/m, the coarse lobe rings from step to step, where this start holds the force of
    /// two iterations (the host test `stiff_tissue_one_newton_iteration_from_the_present_state`).
    Current,
}

/// Settings of [`ImplicitEuler`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct NewtonSettings {
    /// Newton iterations, 1 to [`MAX_NEWTON_ITERATIONS`]. One from [`NewtonStart::Current`]
    /// is the Baraff-Witkin step.
    pub newton_iterations: u16,
    /// Conjugate-gradient iterations per Newton iteration, 1 to [`MAX_CG_ITERATIONS`].
    pub cg_iterations: u16,
    /// Residual norm (N) below which [`Termination::Tolerance`] stops; > 0.
    pub tolerance: f32,
    /// When to stop.
    pub termination: Termination,
    /// Where the iterations start.
    pub start: NewtonStart,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl NewtonSettings {
    /// Fixed work: `newton_iterations` Newton iterations of `cg_iterations` CG iterations
    /// each, every step. Checked by [`validate`](Self::validate) where it is used.
    pub const fn new(newton_iterations: u16, cg_iterations: u16) -> Self {
        NewtonSettings {
            newton_iterations,
            cg_iterations,
            ..Self::DEFAULT
        }
    }

    /// These settings with the iterations starting at `start`.
    pub const fn starting_at(self, start: NewtonStart) -> Self {
        NewtonSettings { start, ..self }
    }

    /// Four Newton iterations of 32 CG iterations each from the prediction, fixed work.
    pub const DEFAULT: NewtonSettings = NewtonSettings {
        newton_iterations: 4,
        cg_iterations: 32,
        tolerance: 1.0e-6,
        termination: Termination::FixedWork,
        start: NewtonStart::Prediction,
    };

    /// Checks the caps and the tolerance.
    pub fn validate(&self) -> Result<(), Error> {
        if !(1..=MAX_NEWTON_ITERATIONS).contains(&self.newton_iterations)
            || !(1..=MAX_CG_ITERATIONS).contains(&self.cg_iterations)
        {
            return Err(Error::OutOfRange(Param::Iterations));
        }
        positive(self.tolerance, Param::Tolerance)
    }
}

/// Implicit (backward) Euler, `x' = x + h v'`, `v' = v + h M^-1 f(x', v')`, solved by
/// Newton-Raphson on the positions (the paper's §III.1.3; Baraff and Witkin 1998 is the
/// one-iteration form):
///
/// `g(x) = M (x - x_n - h v_n) - h^2 f(x, (x - x_n) / h) = 0`, with Jacobian
/// `J = M + h D + h^2 K` (`D = -df/dv`, `K = -df/dx`, both from [`Spring::jacobian_products`],
/// the `(1 - l0/l)` term clamped at 0 so `J` stays positive definite).
///
/// Each Newton iteration solves `J delta = -g` by conjugate gradients, matrix-free: `J u` is
/// a loop over the springs, so `J` is never stored. CG is preconditioned by the diagonal
/// estimate `m_i + sum_j (h c_ij + h^2 k_ij)`. Pinned nodes are held: their rows are the
/// identity with zero residual. Stable at any step for linear springs, and it damps energy
/// numerically: the price of the large step.
///
/// Scratch: five vectors and two scalars per node (`68 N` bytes), here, on fixed capacity.
/// The velocity is carried from iteration to iteration (`v += delta / h`), never rebuilt as
/// `(x - x_n) / h`, which would lose every motion below half an ulp of the position.
///
/// ```
/// use springmesh::mesh::MeshBuffer;
/// use springmesh::{Integrator, Loads, State, Vec3};
/// use springmesh::{ImplicitEuler, NewtonSettings};
/// // A 10 g mass on a 40 N/m spring to a pinned node, pulled 1 mm past its rest length.
/// let mut b: MeshBuffer<2, 1> = MeshBuffer::new();
/// b.add_node(Vec3::ZERO, 1.0)?;
/// b.add_node(Vec3::new(0.01, 0.0, 0.0), 0.01)?;
/// b.add_spring(0, 1, 40.0, 0.0)?;
/// b.pin(0)?;
/// let mesh = b.mesh();
/// let mut state: State<2> = State::new();
/// state.reset(&mesh)?;
/// state.set_position(1, Vec3::new(0.011, 0.0, 0.0))?;
/// let mut ie: ImplicitEuler<2> = ImplicitEuler::new();
/// ie.set_settings(NewtonSettings { newton_iterations: 2, ..NewtonSettings::DEFAULT })?;
/// // 50 ms steps, three times the explicit limit 2 / w: stable, and numerically damped.
/// for _ in 0..200 {
///     let report = ie.step(&mesh, &(), &mut state, 0.05)?;
///     assert_eq!(report.newton_iterations, 2);
/// }
/// assert!((state.positions()[1].x - 0.01).abs() < 1.0e-4);
/// # Ok::<(), springmesh::Error>(())
/// ```
#[derive(Clone)]
pub struct ImplicitEuler<const N: usize> {
    /// All zero bits until set: then [`NewtonSettings::DEFAULT`] applies. Zero bits let a
    /// `static` of this integrator live in `.bss` instead of `.data`, whose load image would
    /// cost `68 N` bytes of flash.
    settings: NewtonSettings,
    /// Velocities at the start of the step (m/s).
    v0: [Vec3; N],
    /// CG residual (kg m, the units of `M u`).
    r: [Vec3; N],
    /// CG search direction (m).
    p: [Vec3; N],
    /// `J p` (kg m).
    q: [Vec3; N],
    /// The solution `u` of `J u = b` (m): the Newton update.
    delta: [Vec3; N],
    /// Jacobi preconditioner `m_i + sum (h c + h^2 k)` (kg); 0 for a pinned node.
    diag: [f32; N],
    /// `1 / diag` (1/kg), 0 where `diag` is not positive: once a solve, not a division a node
    /// in every iteration.
    inverse: [f32; N],
}

impl<const N: usize> Default for ImplicitEuler<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> ImplicitEuler<N> {
    /// An implicit Euler integrator with `settings`, or the settings' error.
    pub fn with_settings(settings: NewtonSettings) -> Result<Self, Error> {
        let mut ie = Self::new();
        ie.set_settings(settings)?;
        Ok(ie)
    }

    /// An implicit Euler integrator with [`NewtonSettings::DEFAULT`]. `const`, so that its
    /// `68 N` bytes of scratch can live in a `static`; change the settings in place with
    /// [`set_settings`](Self::set_settings).
    pub const fn new() -> Self {
        ImplicitEuler {
            settings: UNSET,
            v0: [Vec3::ZERO; N],
            r: [Vec3::ZERO; N],
            p: [Vec3::ZERO; N],
            q: [Vec3::ZERO; N],
            delta: [Vec3::ZERO; N],
            diag: [0.0; N],
            inverse: [0.0; N],
        }
    }

    /// The settings.
    pub fn settings(&self) -> NewtonSettings {
        if self.settings == UNSET {
            NewtonSettings::DEFAULT
        } else {
            self.settings
        }
    }

    /// Replaces the settings; refused (and the old ones kept) if they are out of range.
    pub fn set_settings(&mut self, settings: NewtonSettings) -> Result<(), Error> {
        settings.validate()?;
        self.settings = settings;
        Ok(())
    }

    /// Solves `J u = b` (`b` in kg m, the units of `M u`) by the step's own
    /// CG, `J = M + h D + h^2 K` at the state's present positions, `h` in s. Entries of `b`
    /// past its length, and rows of pinned nodes, are taken as 0. Returns `u` (m) and the
    /// iterations run; the settings' CG cap and termination apply, with `tol` the residual
    /// norm to stop at.
    pub fn solve_linear(
        &mut self,
        mesh: &Mesh<'_>,
        state: &State<N>,
        h: f32,
        b: &[Vec3],
        tol: f32,
    ) -> (&[Vec3], u16) {
        let n = state.node_count().min(mesh.node_count());
        for (i, r) in self.r[..n].iter_mut().enumerate() {
            *r = b.get(i).copied().unwrap_or(Vec3::ZERO);
        }
        let x = (&state.pos[..n], &state.vel[..n]);
        let it = self.cg(mesh, x, (View::EMPTY, &mut MatrixFree), h, tol);
        (&self.delta[..n], it)
    }

    /// The mesh's compliance (m/N) at `coupling`'s contact point along its normal: how far
    /// the point gives over a step of `h` (s) under 1 N pushed in there, `h^2 s^T J^-1 s`
    /// with `J = M + h D + h^2 K` the step's matrix rebuilt at the state's present positions
    /// (the coupling's stiffness left out: the haptic loop puts it in series). Solved by the
    /// step's CG, the settings' CG cap and termination applying; an empty coupling gives 0
    /// after the same work. For a step of soft tissue at 10 ms, `h^2 K` outweighs `M`, and
    /// this is nearly the static compliance; at a small step, the mass's share shows.
    /// Matrix-free: each CG product rebuilds the volume terms', which on the coarse lobe costs
    /// more than a whole assembled step; [`compliance_assembled`](Self::compliance_assembled)
    /// reuses the step's matrix.
    pub fn compliance<const G: usize>(
        &mut self,
        mesh: &Mesh<'_>,
        state: &State<N>,
        h: f32,
        coupling: &ImplicitCoupling<G>,
    ) -> f32 {
        self.compliance_with(mesh, state, h, coupling, &mut MatrixFree)
    }

    /// [`compliance`](Self::compliance) with the matrix `jacobian` holds: the last
    /// [`step_assembled`](Self::step_assembled)'s own, as it assembled it at that step's
    /// prediction, not assembled again. Each CG product is then a 3 x 3 multiply a node and
    /// two an edge. Refused with [`Error::Unconfigured`] unless
    /// [`Jacobian::set_up`](super::Jacobian::set_up) mapped this mesh.
    pub fn compliance_assembled<const G: usize, const S: usize, const T: usize>(
        &mut self,
        mesh: &Mesh<'_>,
        state: &State<N>,
        h: f32,
        (coupling, jacobian): (&ImplicitCoupling<G>, &mut Jacobian<N, S, T>),
    ) -> Result<f32, Error> {
        if !jacobian.is_set_up_for(mesh) {
            return Err(Error::Unconfigured);
        }
        Ok(self.compliance_with(mesh, state, h, coupling, &mut { jacobian }))
    }

    fn compliance_with<const G: usize>(
        &mut self,
        mesh: &Mesh<'_>,
        state: &State<N>,
        h: f32,
        coupling: &ImplicitCoupling<G>,
        op: &mut dyn Operator,
    ) -> f32 {
        let n = state.node_count().min(mesh.node_count());
        let normal = coupling.contact().normal;
        for r in &mut self.r[..n] {
            *r = Vec3::ZERO;
        }
        for s in coupling.slots() {
            if let Some(r) = self.r[..n].get_mut(s.node as usize) {
                *r += normal * (h * h * s.share);
            }
        }
        let x = (&state.pos[..n], &state.vel[..n]);
        self.cg(mesh, x, (View::EMPTY, op), h, 0.0);
        coupling.slots().iter().fold(0.0, |w, s| {
            let u = self.delta[..n]
                .get(s.node as usize)
                .copied()
                .unwrap_or(Vec3::ZERO);
            w + s.share * normal.dot(u)
        })
    }

    /// Solves `J u = b` by preconditioned CG from `u = 0`, for `b` in `self.r`, into
    /// `self.delta`. Returns the iterations run.
    fn cg(
        &mut self,
        m: &Mesh<'_>,
        (x, v): (&[Vec3], &[Vec3]),
        (coupling, op): (View<'_>, &mut dyn Operator),
        h: f32,
        tol: f32,
    ) -> u16 {
        let n = x.len().min(m.node_count()).min(N);
        let fixed = self.settings().termination == Termination::FixedWork;
        // Preconditioner and masks.
        for ((d, mass), w) in self.diag[..n]
            .iter_mut()
            .zip(m.masses())
            .zip(m.inverse_masses())
        {
            *d = if *w == 0.0 { 0.0 } else { *mass };
        }
        op.add_preconditioner(m, x, h, &mut self.diag[..n]);
        coupling.add_diagonal((h * h, h), &mut self.diag[..n]);
        for (i, d) in self.inverse[..n].iter_mut().zip(&self.diag[..n]) {
            *i = if *d > 0.0 { 1.0 / *d } else { 0.0 };
        }
        let mut rz = 0.0;
        for (((u, r), p), (d, i)) in self.delta[..n]
            .iter_mut()
            .zip(&mut self.r[..n])
            .zip(&mut self.p[..n])
            .zip(self.diag[..n].iter().zip(&self.inverse[..n]))
        {
            *u = Vec3::ZERO;
            *r = *r * if *d > 0.0 { 1.0 } else { 0.0 };
            *p = *r * *i;
            rz += r.dot(*p);
        }
        let rz0 = rz;
        let mut iterations = 0;
        for _ in 0..self.settings().cg_iterations {
            // The residual's norm only where a tolerance can stop the solve.
            if !fixed && self.r[..n].iter().map(|r| r.length_squared()).sum::<f32>() <= tol * tol {
                break;
            }
            iterations += 1;
            let products = (&self.p[..n], &mut self.q[..n]);
            apply_jacobian(m, (x, v), (coupling, &*op), h, products, &self.diag[..n]);
            let pq = dot(&self.p[..n], &self.q[..n]);
            // Guarded so that a converged system (r = 0) in fixed-work mode stays at rest
            // instead of dividing 0 by 0.
            let alpha = if pq > 0.0 { rz / pq } else { 0.0 };
            let rz_new = update(
                (&mut self.delta[..n], &mut self.r[..n]),
                (&self.p[..n], &self.q[..n]),
                &self.inverse[..n],
                alpha,
            );
            let beta = if rz > 0.0 { rz_new / rz } else { 0.0 };
            rz = rz_new;
            // Once converged to f32's floor, the search direction is set to zero rather than
            // left to shrink into subnormals, which cost a hundred cycles an operation on some
            // FPUs (x86 here: fixed-work steps ran 3 times slower). The loops still run; they
            // move zeros.
            let live = if rz > CG_FLOOR && rz > rz0 * CG_RELATIVE_FLOOR {
                1.0
            } else {
                0.0
            };
            direction(
                &mut self.p[..n],
                &self.r[..n],
                &self.inverse[..n],
                beta,
                live,
            );
            if !fixed && live == 0.0 {
                // Converged as far as f32 goes: in tolerance mode, stop here.
                break;
            }
        }
        iterations
    }

    /// Residual `-g` into `self.r` at the state's present positions (velocities already set
    /// to the iterate); returns `|g|` (N).
    fn residual(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        coupling: View<'_>,
        m: &mut State<N>,
        h: f32,
    ) -> f32 {
        m.compute_forces(mesh, loads);
        let n = m.node_count();
        coupling.add_forces(&m.pos[..n], &m.vel[..n], &mut m.force[..n]);
        let mut norm2 = 0.0;
        for ((((r, v), v0), f), (mass, w)) in self.r[..n]
            .iter_mut()
            .zip(&m.vel[..n])
            .zip(&self.v0[..n])
            .zip(&m.force[..n])
            .zip(mesh.masses().iter().zip(mesh.inverse_masses()))
        {
            // x - x_n - h v_n, as h (v - v_n): the velocity is carried, so the difference of
            // two nearby positions (which loses every motion below half an ulp of x) is
            // never formed.
            let g = (*v - *v0) * (h * *mass) - *f * (h * h);
            *r = if *w == 0.0 { Vec3::ZERO } else { -g };
            norm2 += r.length_squared();
        }
        crate::math::sqrt(norm2)
    }
}

/// How CG forms `(h D + h^2 K) p`: rebuilt from the positions in every product, or from a
/// [`Jacobian`] assembled once a step.
trait Operator {
    /// Readies the products at positions `x` (m), step `h` (s).
    fn prepare(&mut self, m: &Mesh<'_>, x: &[Vec3], h: f32);
    /// `q += (h D + h^2 K) p` at the prepared positions `x`.
    fn add(&self, m: &Mesh<'_>, x: &[Vec3], h: f32, p: &[Vec3], q: &mut [Vec3]);
    /// The mesh's part of the Jacobi preconditioner (kg) into `diag`, pinned rows (0) left
    /// at 0.
    fn add_preconditioner(&self, m: &Mesh<'_>, x: &[Vec3], h: f32, diag: &mut [f32]);
}

/// The product rebuilt from the positions each time: no storage.
struct MatrixFree;

impl Operator for MatrixFree {
    fn prepare(&mut self, _: &Mesh<'_>, _: &[Vec3], _: f32) {}

    /// The estimate `m_i + sum_j (h c_ij + h^2 k_ij)` and the volume terms' diagonal.
    fn add_preconditioner(&self, m: &Mesh<'_>, x: &[Vec3], h: f32, diag: &mut [f32]) {
        for s in m.springs() {
            let add = h * s.damping() + h * h * s.stiffness();
            for i in [s.i(), s.j()] {
                if let Some(d) = diag.get_mut(i as usize) {
                    if *d != 0.0 {
                        *d += add;
                    }
                }
            }
        }
        let (tets, terms) = (m.tetrahedra(), m.volume_terms());
        crate::volume::add_diagonal(tets, terms, x, (h * h, h), diag);
    }

    /// The springs' blocks ([`Spring::jacobian_products`]) and the volume terms' damping and
    /// the Gauss-Newton part of their stiffness ([`volume`](crate::volume)).
    fn add(&self, m: &Mesh<'_>, x: &[Vec3], h: f32, p: &[Vec3], q: &mut [Vec3]) {
        let (ordinary, repulsive) = m.spring_runs();
        let mut add = |s: &Spring, active: bool| {
            let (i, j) = (s.i as usize, s.j as usize);
            let (Some(xi), Some(xj), Some(pi), Some(pj)) = (x.get(i), x.get(j), p.get(i), p.get(j))
            else {
                return;
            };
            let d = *xj - *xi;
            let (ku, du) = s.jacobian_products(d, *pj - *pi);
            let f = (ku * (h * h) + du * h) * if active { 1.0 } else { 0.0 };
            if let Some(qi) = q.get_mut(i) {
                *qi -= f;
            }
            if let Some(qj) = q.get_mut(j) {
                *qj += f;
            }
        };
        for s in ordinary {
            add(s, true);
        }
        for s in repulsive {
            let d = x.get(s.j as usize).copied().unwrap_or(Vec3::ZERO)
                - x.get(s.i as usize).copied().unwrap_or(Vec3::ZERO);
            add(s, d.length_squared() < s.rest * s.rest);
        }
        crate::volume::add_jacobian_product(m.tetrahedra(), m.volume_terms(), x, p, (h * h, h), q);
    }
}

impl<const M: usize, const S: usize, const T: usize> Operator for &mut Jacobian<M, S, T> {
    fn prepare(&mut self, m: &Mesh<'_>, x: &[Vec3], h: f32) {
        self.assemble(m, x, h);
    }

    fn add(&self, m: &Mesh<'_>, _: &[Vec3], _: f32, p: &[Vec3], q: &mut [Vec3]) {
        self.add_product(m, p, q);
    }

    /// A third of the assembled node blocks' traces.
    fn add_preconditioner(&self, _: &Mesh<'_>, _: &[Vec3], _: f32, diag: &mut [f32]) {
        self.add_diagonal(diag);
    }
}

/// `q = J p` with `J = M + h D + h^2 K` at the present positions `x` (and velocities, which
/// say whether the coupling pushes), the mesh's part by `op` and the coupling's stiffness
/// added; rows of pinned nodes (`diag = 0`) are zero, so CG never moves them.
fn apply_jacobian(
    m: &Mesh<'_>,
    (x, v): (&[Vec3], &[Vec3]),
    (coupling, op): (View<'_>, &dyn Operator),
    h: f32,
    (p, q): (&[Vec3], &mut [Vec3]),
    diag: &[f32],
) {
    for ((q, p), mass) in q.iter_mut().zip(p).zip(m.masses()) {
        *q = *p * *mass;
    }
    op.add(m, x, h, p, q);
    coupling.add_product(x, v, (h * h, h), p, q);
    for (q, d) in q.iter_mut().zip(diag) {
        if *d == 0.0 {
            *q = Vec3::ZERO;
        }
    }
}

impl<const N: usize> ImplicitEuler<N> {
    /// One step as [`Integrator::step`], with `coupling` inside the solve: its force in the
    /// residual at each Newton iterate, its stiffness in the matrix
    /// ([`contact::coupling`](crate::contact::coupling)). The coupling's force on the mesh at
    /// the step's end, `coupling.force(state.positions(), state.velocities())`, is what the
    /// step applied (backward Euler takes the forces at the end), so the device's force is its
    /// opposite. A coupling node past the mesh's is refused with [`Error::IndexOutOfRange`]
    /// before anything changes.
    pub fn step_coupled<const G: usize>(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        m: &mut State<N>,
        h: f32,
        coupling: &ImplicitCoupling<G>,
    ) -> Result<StepReport, Error> {
        if !coupling.fits(mesh.node_count()) {
            return Err(Error::IndexOutOfRange);
        }
        self.step_with(mesh, loads, (coupling.view(), &mut MatrixFree), m, h)
    }

    /// [`step_coupled`](Self::step_coupled) with the mesh's matrix assembled into `jacobian`
    /// once a step, where the iterations start ([`NewtonStart`], [`jacobian`](super::jacobian)): each
    /// Newton iteration solves with it (a chord), against the residual and with the
    /// coupling's stiffness at the iterate, by the same CG (preconditioned by the assembled
    /// blocks' diagonal), for a fraction of the work: a product is a 3 x 3 multiply a node
    /// and two an edge. Refused with
    /// [`Error::Unconfigured`] before anything changes unless
    /// [`Jacobian::set_up`](super::Jacobian::set_up) mapped this mesh.
    pub fn step_assembled<const G: usize, const S: usize, const T: usize>(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        m: &mut State<N>,
        h: f32,
        (coupling, jacobian): (&ImplicitCoupling<G>, &mut Jacobian<N, S, T>),
    ) -> Result<StepReport, Error> {
        if !jacobian.is_set_up_for(mesh) {
            return Err(Error::Unconfigured);
        }
        if !coupling.fits(mesh.node_count()) {
            return Err(Error::IndexOutOfRange);
        }
        self.step_with(mesh, loads, (coupling.view(), &mut { jacobian }), m, h)
    }

    fn step_with(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        (coupling, op): (View<'_>, &mut dyn Operator),
        m: &mut State<N>,
        h: f32,
    ) -> Result<StepReport, Error> {
        begin(mesh, loads, m, h)?;
        let n = m.node_count();
        let settings = self.settings();
        let fixed = settings.termination == Termination::FixedWork;
        let tol = settings.tolerance;
        self.v0[..n].copy_from_slice(&m.vel[..n]);
        match settings.start {
            // The explicit prediction x_n + h v_n, velocity unchanged.
            NewtonStart::Prediction => {
                for (x, v) in m.pos[..n].iter_mut().zip(&m.vel[..n]) {
                    *x = x.mul_add(*v, h);
                }
            }
            // x_n, and the iterate's velocity (x - x_n) / h is 0.
            NewtonStart::Current => {
                for v in &mut m.vel[..n] {
                    *v = Vec3::ZERO;
                }
            }
        }
        let inv_h = 1.0 / h;
        let mut report = StepReport::default();
        // The assembled matrix once a step, at the start: its Newton iterations are then
        // chords, each with the residual (and the coupling's stiffness) where the iterate is.
        op.prepare(mesh, &m.pos[..n], h);
        let mut residual = self.residual(mesh, loads, coupling, m, h);
        for k in 0..settings.newton_iterations {
            if !fixed && residual <= tol {
                break;
            }
            report.newton_iterations += 1;
            let x = (&m.pos[..n], &m.vel[..n]);
            let cg = self.cg(mesh, x, (coupling, &mut *op), h, 0.1 * tol);
            report.cg_iterations += u32::from(cg);
            for (((x, v), u), w) in m.pos[..n]
                .iter_mut()
                .zip(&mut m.vel[..n])
                .zip(&self.delta[..n])
                .zip(mesh.inverse_masses())
            {
                if *w != 0.0 {
                    *x += *u;
                    *v = v.mul_add(*u, inv_h);
                }
            }
            // After the last iteration of fixed work, nothing reads a new residual: its force
            // pass (a fifth of the coarse lobe's step) is left out.
            if !fixed || k + 1 < settings.newton_iterations {
                residual = self.residual(mesh, loads, coupling, m, h);
            }
        }
        report.residual = residual;
        m.finish_step()?;
        Ok(report)
    }
}

impl<const N: usize> Integrator<N> for ImplicitEuler<N> {
    fn step(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        m: &mut State<N>,
        h: f32,
    ) -> Result<StepReport, Error> {
        self.step_with(mesh, loads, (View::EMPTY, &mut MatrixFree), m, h)
    }

    fn safe_step(&self, _mesh: &Mesh<'_>, _state: &mut State<N>) -> Option<f32> {
        // Unconditionally stable for linear springs; the Newton caps, not stability, limit
        // the step, so the largest step the contract allows.
        Some(super::MAX_STEP)
    }
}

crate::summary::summary!("ImplicitEuler", impl[const N: usize] ImplicitEuler<N>, |ie| {
    settings: ie.settings(),
    capacity: N,
});

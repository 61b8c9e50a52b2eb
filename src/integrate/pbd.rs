//! The paper's position-based mass-spring step (§III.1.4, after Xu, Lu and Liu 2018).

use super::position_based::{
    check_iterations, finish, move_pair, predict, volume_constraints, volume_sweep,
};
use super::{begin, Integrator, StepReport};
use crate::error::{non_negative, Error, Param};
use crate::load::Load;
use crate::math::Vec3;
use crate::mesh::Mesh;
use crate::spring::MIN_LENGTH;
use crate::state::State;
use crate::tetrahedron::signed_volume;

/// Settings of [`Pbd`]: the constraint iteration count and the three constraints' bounds.
///
/// The paper names its constraints and does not define them; springmesh reads them as:
/// - stretch: `|p_i - p_j| <= (1 + stretch) l0` for every spring, projected only when
///   violated;
/// - compress: `|p_i - p_j| >= (1 - compress) l0`, likewise (a repulsive spring is a
///   compress constraint with no slack and no stretch limit);
/// - direction: every tetrahedron kept by the model keeps its orientation, with signed
///   volume `V >= min_volume V0`, projected along the volume gradient when violated.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PbdSettings {
    /// Constraint iterations per step, 1 to `MAX_CONSTRAINT_ITERATIONS` (256).
    pub iterations: u16,
    /// Stretch slack (1), >= 0: a spring may reach `(1 + stretch) l0`.
    pub stretch: f32,
    /// Compress slack (1), 0 to < 1: a spring may shrink to `(1 - compress) l0`.
    pub compress: f32,
    /// Smallest volume fraction (1), 0 to < 1, a tetrahedron may keep.
    pub min_volume: f32,
}

impl Default for PbdSettings {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl PbdSettings {
    /// `iterations` sweeps, `stretch` and `compress` slack (1) and the smallest volume
    /// fraction `min_volume` (1). Checked by [`validate`](Self::validate) where it is used.
    pub const fn new(iterations: u16, stretch: f32, compress: f32, min_volume: f32) -> Self {
        PbdSettings {
            iterations,
            stretch,
            compress,
            min_volume,
        }
    }

    /// Ten sweeps, 10% stretch and compress slack, volume kept above 20%.
    pub const DEFAULT: PbdSettings = PbdSettings {
        iterations: 10,
        stretch: 0.1,
        compress: 0.1,
        min_volume: 0.2,
    };

    /// Checks every field.
    pub fn validate(&self) -> Result<(), Error> {
        check_iterations(self.iterations)?;
        non_negative(self.stretch, Param::Compliance)?;
        non_negative(self.compress, Param::Compliance)?;
        non_negative(self.min_volume, Param::Compliance)?;
        if self.compress >= 1.0 || self.min_volume >= 1.0 {
            return Err(Error::OutOfRange(Param::Compliance));
        }
        Ok(())
    }
}

/// The settings field of a new integrator: all zero bits, so that a `static` of it lives in
/// `.bss` (no load image in flash); [`PbdSettings::DEFAULT`] applies until settings are set.
const UNSET: PbdSettings = PbdSettings {
    iterations: 0,
    stretch: 0.0,
    compress: 0.0,
    min_volume: 0.0,
};

/// The paper's position-based MSM: predict with the spring forces, `p = x + v dt + f dt^2 / m`;
/// attachment (pinned nodes, inverse mass 0, stay where they are or where they were moved
/// by hand: grasped nodes); a fixed number of Gauss-Seidel sweeps over the stretch, compress
/// and direction constraints ([`PbdSettings`]); then `v = (p - x) / dt`, `x = p`.
///
/// The springs give the elasticity and the constraints only keep deformation within bounds,
/// so the response depends on the step and on the iteration count wherever a constraint
/// acts ([`Xpbd`](crate::integrate::Xpbd) is the variant whose stiffness does not).
///
/// Tetrahedra with volume terms ([`volume`](crate::volume)) are not forces here but XPBD's
/// compliant volume constraints, swept with the others, so that a Poisson's ratio near 1/2
/// stays stable at a step where the force form is not. Scratch: the step's displacements
/// (`12 N` bytes) and one multiplier per tetrahedron (`4 T`); a mesh with volume terms and
/// more than `T` tetrahedra is refused (`Error::CapacityExceeded(Capacity::Tetrahedra)`).
///
/// ```
/// use springmesh::mesh::MeshBuffer;
/// use springmesh::{Integrator, Loads, State, Vec3};
/// use springmesh::{Pbd, PbdSettings};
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
/// let mut pbd: Pbd<2> = Pbd::new();
/// pbd.set_settings(PbdSettings { stretch: 0.05, ..PbdSettings::DEFAULT })?;
/// // A 5 N pull would stretch the spring 12 cm; the stretch constraint holds it near 5%.
/// let mut loads: Loads<1> = Loads::new();
/// loads.set_force(1, Vec3::new(5.0, 0.0, 0.0))?;
/// for _ in 0..500 {
///     pbd.step(&mesh, &loads, &mut state, 1.0e-3)?;
/// }
/// assert!(state.positions()[1].x < 0.0106);
/// # Ok::<(), springmesh::Error>(())
/// ```
#[derive(Clone)]
pub struct Pbd<const N: usize, const T: usize = 0> {
    settings: PbdSettings,
    /// This step's displacement per node (m).
    disp: [Vec3; N],
    /// This step's multiplier of each tetrahedron's volume constraint.
    volume_lambda: [f32; T],
}

impl<const N: usize, const T: usize> Default for Pbd<N, T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const T: usize> Pbd<N, T> {
    /// A position-based integrator with [`PbdSettings::DEFAULT`]. `const`, so it can live in a
    /// `static`.
    pub const fn new() -> Self {
        Pbd {
            settings: UNSET,
            disp: [Vec3::ZERO; N],
            volume_lambda: [0.0; T],
        }
    }

    /// A position-based integrator with `settings`, or the settings' error.
    pub fn with_settings(settings: PbdSettings) -> Result<Self, Error> {
        let mut p = Self::new();
        p.set_settings(settings)?;
        Ok(p)
    }

    /// The settings.
    pub fn settings(&self) -> PbdSettings {
        if self.settings == UNSET {
            PbdSettings::DEFAULT
        } else {
            self.settings
        }
    }

    /// Replaces the settings; refused (and the old ones kept) if they are out of range.
    pub fn set_settings(&mut self, settings: PbdSettings) -> Result<(), Error> {
        settings.validate()?;
        self.settings = settings;
        Ok(())
    }
}

impl<const N: usize, const T: usize> Integrator<N> for Pbd<N, T> {
    fn step(
        &mut self,
        mesh: &Mesh<'_>,
        loads: &dyn Load,
        m: &mut State<N>,
        dt: f32,
    ) -> Result<StepReport, Error> {
        begin(mesh, loads, m, dt)?;
        // Volume terms are constraints here, as in XPBD, not forces.
        let terms = volume_constraints(mesh, &mut self.volume_lambda)?;
        m.compute_spring_forces(mesh, loads);
        predict(mesh, m, &mut self.disp, dt);
        let n = m.node_count();
        let s = self.settings();
        let ordinary = mesh.spring_runs().0.len();
        let inv_mass = mesh.inverse_masses();
        for _ in 0..s.iterations {
            for (idx, sp) in mesh.springs().iter().enumerate() {
                let (i, j) = (sp.i as usize, sp.j as usize);
                let (lo, hi) = if idx < ordinary {
                    ((1.0 - s.compress) * sp.rest, (1.0 + s.stretch) * sp.rest)
                } else {
                    (sp.rest, f32::INFINITY)
                };
                let (Some(pi), Some(pj)) = (m.pos.get(i), m.pos.get(j)) else {
                    continue;
                };
                let d = *pi - *pj;
                let l = d.length();
                let inv_l = if l > MIN_LENGTH { 1.0 / l } else { 0.0 };
                // max/min, not clamp: clamp asserts lo <= hi, a panic path.
                let c = l - l.max(lo).min(hi);
                let w = |k: usize| inv_mass.get(k).copied().unwrap_or(0.0);
                let (wi, wj) = (w(i), w(j));
                move_pair(
                    &mut m.pos[..n],
                    &mut self.disp[..n],
                    i,
                    j,
                    wi,
                    wj,
                    d * inv_l,
                    c,
                );
            }
            for t in mesh.tetrahedra() {
                let idx = t.nodes.map(|i| i as usize);
                let x = idx.map(|i| m.pos.get(i).copied().unwrap_or(Vec3::ZERO));
                let c = signed_volume(x) - s.min_volume * t.rest_volume;
                // Gradients of V: dV/dx1 = (x2 - x0) x (x3 - x0) / 6, and so on; the four sum
                // to zero.
                let (a, b, e) = (x[1] - x[0], x[2] - x[0], x[3] - x[0]);
                let g1 = b.cross(e) * (1.0 / 6.0);
                let g2 = e.cross(a) * (1.0 / 6.0);
                let g3 = a.cross(b) * (1.0 / 6.0);
                let g = [-(g1 + g2 + g3), g1, g2, g3];
                let w = idx.map(|i| inv_mass.get(i).copied().unwrap_or(0.0));
                let denom: f32 = (0..4).map(|k| w[k] * g[k].length_squared()).sum();
                let lambda = if c < 0.0 && denom > 0.0 {
                    -c / denom
                } else {
                    0.0
                };
                for k in 0..4 {
                    if let (Some(p), Some(dp)) = (m.pos.get_mut(idx[k]), self.disp.get_mut(idx[k]))
                    {
                        *p = p.mul_add(g[k], lambda * w[k]);
                        *dp = dp.mul_add(g[k], lambda * w[k]);
                    }
                }
            }
            volume_sweep(mesh, terms, m, &mut self.disp, &mut self.volume_lambda, dt);
        }
        finish(mesh, m, &self.disp, dt)?;
        Ok(StepReport::default())
    }

    fn safe_step(&self, mesh: &Mesh<'_>, state: &mut State<N>) -> Option<f32> {
        // The prediction is a symplectic-Euler kick and drift with the spring forces; the
        // constraints only ever shorten what would have moved.
        super::usable_step(Some(
            crate::stability::bounds(mesh, state).symplectic_step(),
        ))
    }
}

crate::summary::summary!("Pbd", impl[const N: usize, const T: usize] Pbd<N, T>, |p| {
    settings: p.settings(),
    capacity: [N, T],
});

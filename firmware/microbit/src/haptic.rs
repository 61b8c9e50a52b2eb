//! The probe on the fixed-point mesh: the f32 haptic probe (software floating point on the
//! M0, outside the step) reads a mirror of the fixed-point state each tick, and its mesh forces
//! go to the fixed-point step as point loads. The golden liver box, pinned at x = 0, pressed
//! 5 mm into its top at 0.25 m/s, one probe tick and one position Verlet step a millisecond.

use springmesh::fixed::{FixedForce, Method};
use springmesh::{stability, Error, Probe, ProbeSettings, State, Tool, Vec3};
use springmesh_scenarios::fixed_golden::{FixedScenario, NODES, TET};

/// Ticks of the run.
pub const TICKS: u32 = 200;
/// The tick and the step (s).
pub const DT: f32 = 1.0e-3;

/// What the run did.
pub struct Run {
    /// Ticks run.
    pub ticks: u32,
    /// Largest device force (uN).
    pub peak_force: u32,
    /// Largest displacement (um) of a node.
    pub moved: u32,
}

/// The probe and the f32 state it reads.
pub struct Haptic {
    probe: Probe<8>,
    mirror: State<NODES>,
}

impl Haptic {
    /// Empty storage.
    pub const fn new() -> Self {
        Haptic {
            probe: Probe::new(),
            mirror: State::new(),
        }
    }

    /// Builds the box into `sc`, converts it for [`DT`], configures the probe; then runs
    /// [`TICKS`] ticks, `tick(k)` around each (for counting), and returns what it saw.
    pub fn run(
        &mut self,
        sc: &mut FixedScenario,
        mut mark: impl FnMut(bool),
    ) -> Result<Run, Error> {
        springmesh_scenarios::golden::build_tet(&mut sc.buffer)?;
        let mesh = sc.buffer.mesh();
        sc.fixed.convert(&mesh, DT, Vec3::new(0.0, 0.0, -9.81))?;
        let fixed = sc.fixed.mesh();
        sc.state.reset(&fixed)?;
        self.mirror.reset(&mesh)?;
        let k = stability::max_coupling_stiffness(&mesh, &mut self.mirror, DT, 0.005);
        let settings = ProbeSettings {
            stiffness: 0.5 * k,
            damping: 0.005,
            max_force: 2.0,
            max_slew: 0.5,
            dt: DT,
            device_dt: DT,
        };
        self.probe.configure(settings, &mesh, &mut self.mirror)?;
        let top = TET.node_at(2, 1, 2).ok_or(Error::IndexOutOfRange)?;
        let above = mesh
            .rest_positions()
            .get(top as usize)
            .copied()
            .unwrap_or(Vec3::ZERO);
        let radius = 0.004;
        let mut run = Run {
            ticks: 0,
            peak_force: 0,
            moved: 0,
        };
        let mut loads = [FixedForce::default(); 8];
        for t in 0..TICKS {
            mark(true);
            for i in 0..fixed.node_count() as u16 {
                self.mirror.set_position(i, sc.state.position(i))?;
                self.mirror.set_velocity(i, sc.state.velocity(i, &fixed))?;
            }
            // In 5 mm over 20 ticks, then held.
            let depth = 0.005 * (t.min(20) as f32 / 20.0);
            let tool = Tool {
                position: above + Vec3::new(0.0, 0.0, radius - depth),
                radius,
            };
            let device = self.probe.tick(&mesh, &self.mirror, tool)?;
            let mut count = 0;
            for ((node, f), slot) in self.probe.mesh_forces().zip(loads.iter_mut()) {
                let c = [f.x, f.y, f.z].map(|c| fixed.force(c));
                let [Some(x), Some(y), Some(z)] = c else {
                    return Err(Error::OutOfRange(springmesh::Param::Force));
                };
                *slot = FixedForce {
                    node,
                    force: [x, y, z],
                };
                count += 1;
            }
            let step = Method::PositionVerlet.step(&fixed, &loads[..count], &mut sc.state);
            mark(false);
            step?;
            run.ticks = t + 1;
            run.peak_force = run.peak_force.max((device.length() * 1.0e6) as u32);
        }
        run.moved = (sc.state.max_displacement(&fixed) * 1.0e6) as u32;
        Ok(run)
    }
}

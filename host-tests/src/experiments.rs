//! The seed's experiments, run on the kernel. Each function returns its table; the
//! reproduction program writes them, and the `reproduce` tests check what can be decided
//! without timing.

use crate::scenario::*;
use springmesh::mesh::SquareMesh;
use springmesh::{
    Error, ExplicitEuler, ImplicitEuler, Integrator, Model, NewtonSettings, NewtonStart, Pbd,
    PbdSettings, PositionVerlet, SemiImplicitEuler, StormerVerlet, Termination, Vec3, Xpbd,
};
use std::time::Instant;

/// Node capacity of the reproduction's model: the largest timing grid.
pub const NODES: usize = 4000;
/// Spring capacity: the largest timing grid's structural and shear springs.
pub const SPRINGS: usize = 15_700;
/// One model type for every scenario (loops run over the nodes in use, not the capacity).
pub type Sheet = Model<NODES, SPRINGS>;

/// The integrators compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Explicit (forward) Euler.
    ExplicitEuler,
    /// Semi-implicit (symplectic) Euler.
    SemiImplicitEuler,
    /// Stormer Verlet, the seed's Verlet.
    StormerVerlet,
    /// Position Verlet from the Trotter splitting.
    PositionVerlet,
    /// Implicit Euler, 3 Newton x 30 CG iterations, fixed work.
    ImplicitEuler,
    /// The seed's position-based MSM, 10 sweeps, 10% slack.
    Pbd,
    /// XPBD, 10 sweeps.
    Xpbd,
}

impl Method {
    /// Every method, in table order.
    pub const ALL: [Method; 7] = [
        Method::ExplicitEuler,
        Method::SemiImplicitEuler,
        Method::StormerVerlet,
        Method::PositionVerlet,
        Method::ImplicitEuler,
        Method::Pbd,
        Method::Xpbd,
    ];

    /// Name in tables and file names.
    pub fn name(self) -> &'static str {
        match self {
            Method::ExplicitEuler => "explicit_euler",
            Method::SemiImplicitEuler => "semi_implicit_euler",
            Method::StormerVerlet => "stormer_verlet",
            Method::PositionVerlet => "position_verlet",
            Method::ImplicitEuler => "implicit_euler",
            Method::Pbd => "pbd",
            Method::Xpbd => "xpbd",
        }
    }

    /// The seed's row of table 2.2.2 for this method, if it has one: its "verlet" is compared
    /// with Stormer Verlet, the form its conclusion gives.
    pub fn seed_row(self, seed: &[(String, f64, f64)]) -> Option<&(String, f64, f64)> {
        seed.iter().find(|(name, _, _)| {
            name == self.name() || (name == "verlet" && self == Method::StormerVerlet)
        })
    }

    /// Settings of the implicit Euler runs.
    pub const NEWTON: NewtonSettings = NewtonSettings {
        newton_iterations: 3,
        cg_iterations: 30,
        tolerance: 1.0e-6,
        termination: Termination::FixedWork,
        start: NewtonStart::Prediction,
    };

    /// A fresh integrator.
    pub fn make(self) -> Box<dyn Integrator<NODES>> {
        match self {
            Method::ExplicitEuler => Box::new(ExplicitEuler),
            Method::SemiImplicitEuler => Box::new(SemiImplicitEuler),
            Method::StormerVerlet => Box::new(StormerVerlet::<NODES>::new()),
            Method::PositionVerlet => Box::new(PositionVerlet),
            Method::ImplicitEuler => {
                Box::new(ImplicitEuler::<NODES>::with_settings(Self::NEWTON).unwrap())
            }
            Method::Pbd => Box::new(Pbd::<NODES>::with_settings(PbdSettings::default()).unwrap()),
            Method::Xpbd => Box::new(Xpbd::<NODES, SPRINGS>::with_iterations(10).unwrap()),
        }
    }
}

/// A mesh built into a fresh model, its left edge pinned.
pub fn build(mesh: &SquareMesh) -> Box<Sheet> {
    let mut m: Box<Sheet> = Box::new(Model::new());
    mesh.build(&mut *m.edit()).expect("scenario mesh fits");
    mesh.pin_left_edge(&mut *m.edit()).unwrap();
    m
}

/// Linear static displacement (m) of `node` of `model` under its loads.
pub fn static_displacement(model: &Sheet, node: u16) -> f32 {
    let u = crate::static_solve(model)[node as usize];
    (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt() as f32
}

/// One row of table 2.2.1.
pub struct TimingRow {
    /// Points (nodes).
    pub points: usize,
    /// Springs.
    pub springs: usize,
    /// Step (s) every method ran at.
    pub dt: f32,
    /// Wall time (s) of [`TIMING_STEPS`] steps, per method in [`Method::ALL`] order.
    pub seconds: Vec<f64>,
}

/// Table 2.2.1: wall time of [`TIMING_STEPS`] steps per method and grid, at half explicit
/// Euler's safe step of each grid. `tick` is called after each run.
pub fn computation_time(mut tick: impl FnMut()) -> Vec<TimingRow> {
    TIMING_GRIDS
        .iter()
        .map(|&(c, r)| {
            let mesh = SquareMesh::from_material(c, r, 0.005, THICKNESS, &TISSUE).unwrap();
            let mut base = build(&mesh);
            base.set_force(mesh.middle().unwrap(), Vec3::new(0.0, -TIMING_FORCE, 0.0))
                .unwrap();
            let dt = 0.5 * base.safe_step(&ExplicitEuler).unwrap();
            let seconds = Method::ALL
                .iter()
                .map(|m| {
                    let mut model = base.clone();
                    let mut integ = m.make();
                    let start = Instant::now();
                    for _ in 0..TIMING_STEPS {
                        model.step(&mut *integ, dt).expect("timing run diverged");
                    }
                    let s = start.elapsed().as_secs_f64();
                    tick();
                    s
                })
                .collect();
            TimingRow {
                points: base.node_count(),
                springs: base.spring_count(),
                dt,
                seconds,
            }
        })
        .collect()
}

/// What a push run found.
pub struct PushRun {
    /// The pushed node's position (m) at each step's end, with its time (s).
    pub trajectory: Vec<(f32, Vec3)>,
    /// Largest rise of the total energy over its start (J).
    pub energy_rise: f32,
    /// Wall time (s) of the stepping.
    pub seconds: f64,
}

/// Pushes the small mesh's middle node with `force` (N) for `duration` (s) at step `dt`.
pub fn push_run(method: Method, dt: f32, duration: f32, force: f32) -> Result<PushRun, Error> {
    let mesh = small_mesh();
    let mut m = build(&mesh);
    let node = mesh.middle().unwrap();
    m.set_force(node, Vec3::new(0.0, -force, 0.0))?;
    let e0 = m.energy();
    let mut integ = method.make();
    let steps = (duration / dt).round().max(1.0) as usize;
    let mut trajectory = Vec::with_capacity(steps);
    let mut energy_rise = 0.0f32;
    let start = Instant::now();
    for k in 1..=steps {
        m.step(&mut *integ, dt)?;
        trajectory.push((k as f32 * dt, m.positions()[node as usize]));
        energy_rise = energy_rise.max(m.energy() - e0);
    }
    Ok(PushRun {
        trajectory,
        energy_rise,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// What table 2.2.2 judges against.
pub struct StepReference {
    /// Linear static displacement (m) of the pushed node.
    pub u_static: Vec3,
    /// The load's work scale `F |u_static|` (J).
    pub work: f32,
}

/// The static solution of the table 2.2.2 scenario.
pub fn step_reference() -> StepReference {
    let mesh = small_mesh();
    let mut m = build(&mesh);
    m.set_force(mesh.middle().unwrap(), Vec3::new(0.0, -STEP_FORCE, 0.0))
        .unwrap();
    let u = crate::static_solve(&*m)[mesh.middle().unwrap() as usize];
    let u_static = Vec3::new(u[0] as f32, u[1] as f32, u[2] as f32);
    StepReference {
        u_static,
        work: STEP_FORCE * u_static.length(),
    }
}

/// Why a step is usable or not.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Verdict {
    /// Usable; wall time (s) of the run.
    Usable(f64),
    /// Diverged (non-finite state).
    Diverged,
    /// Gained energy: the rise over the load's work.
    GainedEnergy(f32),
    /// Off the static solution: the distance of the mean over the static displacement.
    Inaccurate(f32),
}

/// Judges one step size of one method.
pub fn judge(method: Method, dt: f32, reference: &StepReference) -> Verdict {
    let run = match push_run(method, dt, STEP_DURATION, STEP_FORCE) {
        Ok(r) => r,
        Err(_) => return Verdict::Diverged,
    };
    let rise = run.energy_rise / reference.work;
    if rise > STEP_ENERGY_TOLERANCE {
        return Verdict::GainedEnergy(rise);
    }
    let rest = small_mesh().origin.mul_add(
        Vec3::new(
            (small_mesh().columns / 2) as f32,
            (small_mesh().rows / 2) as f32,
            0.0,
        ),
        small_mesh().spacing,
    );
    let half = &run.trajectory[run.trajectory.len() / 2..];
    let mean = half.iter().fold(Vec3::ZERO, |a, (_, p)| a + *p) * (1.0 / half.len() as f32);
    let off = ((mean - rest) - reference.u_static).length() / reference.u_static.length();
    if off > STEP_ACCURACY {
        return Verdict::Inaccurate(off);
    }
    Verdict::Usable(run.seconds)
}

/// One row of table 2.2.2.
pub struct StepRow {
    /// The method.
    pub method: Method,
    /// Largest usable step found (s).
    pub dt: f32,
    /// Why the next step up failed.
    pub failure: Verdict,
    /// Wall time per step (s) at the usable step.
    pub seconds_per_step: f64,
    /// Wall time per simulated second (s) at the usable step.
    pub seconds_per_second: f64,
}

/// Table 2.2.2: the largest usable step per method, by bisection on a log scale between half
/// the method's safe step (at most 1 ms) and 0.25 s. A method not usable even there gets NaN.
pub fn largest_steps(reference: &StepReference, mut tick: impl FnMut()) -> Vec<StepRow> {
    let mut m = build(&small_mesh());
    Method::ALL
        .iter()
        .map(|&method| {
            let floor_dt = (0.5 * m.safe_step(&*method.make()).unwrap_or(1.0e-6)).min(1.0e-3);
            let (mut lo, mut hi) = (floor_dt, STEP_DURATION);
            let mut failure = judge(method, hi, reference);
            let mut seconds = None;
            let floor = judge(method, lo, reference);
            if !matches!(floor, Verdict::Usable(_)) {
                tick();
                return StepRow {
                    method,
                    dt: f32::NAN,
                    failure: floor,
                    seconds_per_step: f64::NAN,
                    seconds_per_second: f64::NAN,
                };
            }
            if let Verdict::Usable(s) = failure {
                lo = hi;
                seconds = Some(s);
            } else {
                for _ in 0..STEP_BISECTIONS {
                    let mid = (lo * hi).sqrt();
                    match judge(method, mid, reference) {
                        Verdict::Usable(s) => {
                            lo = mid;
                            seconds = Some(s);
                        }
                        v => {
                            hi = mid;
                            failure = v;
                        }
                    }
                }
            }
            let secs = seconds.unwrap_or_else(|| match judge(method, lo, reference) {
                Verdict::Usable(s) => s,
                _ => f64::NAN,
            });
            let steps = (STEP_DURATION / lo).round().max(1.0) as f64;
            tick();
            StepRow {
                method,
                dt: lo,
                failure,
                seconds_per_step: secs / steps,
                seconds_per_second: secs / STEP_DURATION as f64,
            }
        })
        .collect()
}

/// One row of table 2.2.3.
pub struct ErrorRow {
    /// Force (N).
    pub force: f32,
    /// The seed's deformation error (mm): the largest displacement left [`RELEASE_DURATION`]
    /// after the release, for explicit Euler and Stormer Verlet.
    pub residual_mm: [f32; 2],
    /// Error (mm) against the converged reference (the scenario at a step
    /// [`ERROR_REFERENCE_DIVISOR`] times smaller, in f64): the largest distance between the
    /// two runs' nodes at the end.
    pub reference_mm: [f32; 2],
}

/// The two methods of table 2.2.3.
pub const ERROR_METHODS: [Method; 2] = [Method::ExplicitEuler, Method::StormerVerlet];

/// The table 2.2.3 scenario under position Verlet in f64 on the same springs, masses, pins
/// and loads: the converged reference. Returns the final positions (m).
pub fn reference_positions(dt: f64, force: f64) -> Vec<[f64; 3]> {
    let mesh = small_mesh();
    let m = build(&mesh);
    let n = m.node_count();
    let v3 = |v: Vec3| [v.x as f64, v.y as f64, v.z as f64];
    let mut x: Vec<[f64; 3]> = m.positions().iter().map(|p| v3(*p)).collect();
    let mut v = vec![[0.0f64; 3]; n];
    let w: Vec<f64> = m.inverse_masses().iter().map(|w| *w as f64).collect();
    let springs: Vec<_> = m
        .springs()
        .iter()
        .map(|s| {
            (
                s.i() as usize,
                s.j() as usize,
                s.rest_length() as f64,
                s.stiffness() as f64,
                s.damping() as f64,
            )
        })
        .collect();
    let node = mesh.middle().unwrap() as usize;
    let step = |x: &mut Vec<[f64; 3]>, v: &mut Vec<[f64; 3]>, load: f64| {
        for (xi, vi) in x.iter_mut().zip(v.iter()) {
            for a in 0..3 {
                xi[a] += 0.5 * dt * vi[a];
            }
        }
        let mut f = vec![[0.0f64; 3]; n];
        f[node][1] = -load;
        for &(i, j, l0, k, c) in &springs {
            let d: [f64; 3] = std::array::from_fn(|a| x[j][a] - x[i][a]);
            let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let nrm = d.map(|c| c / l);
            let rate: f64 = (0..3).map(|a| (v[j][a] - v[i][a]) * nrm[a]).sum();
            let s = k * (l - l0) + c * rate;
            for a in 0..3 {
                f[i][a] += s * nrm[a];
                f[j][a] -= s * nrm[a];
            }
        }
        for ((xi, vi), (fi, wi)) in x.iter_mut().zip(v.iter_mut()).zip(f.iter().zip(&w)) {
            for a in 0..3 {
                vi[a] += dt * wi * fi[a];
                xi[a] += 0.5 * dt * vi[a];
            }
        }
    };
    for _ in 0..(PUSH_DURATION as f64 / dt).round() as usize {
        step(&mut x, &mut v, force);
    }
    for _ in 0..(RELEASE_DURATION as f64 / dt).round() as usize {
        step(&mut x, &mut v, 0.0);
    }
    x
}

/// Push, release, wait: the final positions (m).
fn push_release(method: Method, dt: f32, force: f32) -> Vec<Vec3> {
    let mesh = small_mesh();
    let mut m = build(&mesh);
    m.set_force(mesh.middle().unwrap(), Vec3::new(0.0, -force, 0.0))
        .unwrap();
    let mut integ = method.make();
    for _ in 0..(PUSH_DURATION / dt).round() as usize {
        m.step(&mut *integ, dt).expect("deformation run diverged");
    }
    m.clear_forces();
    for _ in 0..(RELEASE_DURATION / dt).round() as usize {
        m.step(&mut *integ, dt).expect("deformation run diverged");
    }
    m.positions().to_vec()
}

/// The step (s) of table 2.2.3.
pub fn error_step() -> f32 {
    let mut m = build(&small_mesh());
    ERROR_STEP_FRACTION * m.safe_step(&ExplicitEuler).unwrap()
}

/// Table 2.2.3.
pub fn deformation_error(mut tick: impl FnMut()) -> Vec<ErrorRow> {
    let dt = error_step();
    let rest: Vec<Vec3> = build(&small_mesh()).rest_positions().to_vec();
    let worst = |a: &[Vec3], b: &[Vec3]| {
        a.iter()
            .zip(b)
            .map(|(p, q)| (*p - *q).length())
            .fold(0.0, f32::max)
            * 1e3
    };
    FORCES
        .iter()
        .map(|&force| {
            let mut residual_mm = [0.0; 2];
            let mut reference_mm = [0.0; 2];
            let fine: Vec<Vec3> =
                reference_positions((dt / ERROR_REFERENCE_DIVISOR) as f64, force as f64)
                    .iter()
                    .map(|p| Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32))
                    .collect();
            for (k, &method) in ERROR_METHODS.iter().enumerate() {
                let run = push_release(method, dt, force);
                residual_mm[k] = worst(&run, &rest);
                reference_mm[k] = worst(&run, &fine);
                tick();
            }
            ErrorRow {
                force,
                residual_mm,
                reference_mm,
            }
        })
        .collect()
}

/// For figure 5: the largest energy rise over the load's work (capped at 1e3, and 1e3 for a
/// divergence) against the step (ms), for each method, on [`SWEEP_POINTS`] log-spaced steps
/// from 20 us to 100 ms, each run [`SWEEP_DURATION`] long.
pub fn stability_sweep(
    reference: &StepReference,
    mut tick: impl FnMut(),
) -> Vec<(Method, Vec<(f64, f64)>)> {
    Method::ALL
        .iter()
        .map(|&method| {
            let curve = (0..SWEEP_POINTS)
                .map(|k| {
                    let dt = 2.0e-5 * 5.0e3f32.powf(k as f32 / (SWEEP_POINTS - 1) as f32);
                    let rise = match push_run(method, dt, SWEEP_DURATION, STEP_FORCE) {
                        Ok(r) => (r.energy_rise / reference.work).clamp(1e-6, 1e3),
                        Err(_) => 1e3,
                    };
                    (dt as f64 * 1e3, rise as f64)
                })
                .collect();
            tick();
            (method, curve)
        })
        .collect()
}

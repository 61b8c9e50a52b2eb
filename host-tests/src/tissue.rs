//! The baked lobes rebuilt from their tables with another tissue (the liver preset at a
//! Young's modulus of choice, with or without the volume terms, their nodes pinned as baked),
//! settled by the implicit step, pressed by it with the coupling in the solve, and rung.

use crate::haptic::lobe_coarse;
use crate::surface::Lobe;
use springmesh::contact::{ImplicitCoupling, ProxySettings};
use springmesh::integrate::Jacobian;
use springmesh::mesh::{TetMesh, TetSource};
use springmesh::{
    ImplicitEuler, Integrator, Loads, Material, Model, NewtonSettings, PositionVerlet, Probe,
    ProbeSettings, State, Tetrahedron, Tool, Vec3,
};

/// Nodes, springs and tetrahedra of the coarse lobe.
pub type LobeModel =
    Model<{ lobe_coarse::NODES }, { lobe_coarse::SPRINGS }, { lobe_coarse::TETRAHEDRA }>;

/// The liver preset at Young's modulus `e` (Pa), with the volume terms at Poisson's ratio
/// `nu` where it is given, else springs alone.
pub fn material(e: f32, nu: Option<f32>) -> Material {
    let m = Material::LIVER.with_youngs_modulus(e);
    match nu {
        Some(nu) => m.with_poissons_ratio(nu).with_volume_term(),
        None => m,
    }
}

/// The coarse lobe of `material`, pinned where the baked one is; leaked, so that its mesh
/// lives as long as a baked one's.
pub fn lobe(material: &Material) -> &'static LobeModel {
    model(
        &lobe_coarse::POSITIONS,
        &lobe_coarse::TETRAHEDRON_TABLE,
        &lobe_coarse::INVERSE_MASSES,
        material,
    )
}

/// A baked mesh's tables (rest positions in m, tetrahedra, inverse masses) rebuilt with
/// `material`, its nodes pinned where the tables' are (inverse mass 0); leaked, so that its
/// mesh lives as long as a baked one's.
pub fn model<const M: usize, const S: usize, const T: usize>(
    positions: &[Vec3],
    tetrahedra: &[Tetrahedron],
    inverse_masses: &[f32],
    material: &Material,
) -> &'static Model<M, S, T> {
    let nodes: Vec<[f32; 3]> = positions.iter().map(|p| [p.x, p.y, p.z]).collect();
    let tets: Vec<[u16; 4]> = tetrahedra.iter().map(|t| t.nodes()).collect();
    let mut m: Box<Model<M, S, T>> = Box::default();
    TetMesh {
        nodes: &nodes,
        tetrahedra: &tets,
    }
    .build(material, &mut *m.edit())
    .expect("the baked tables build");
    for (i, w) in inverse_masses.iter().enumerate() {
        if *w == 0.0 {
            m.pin(i as u16).expect("a node of the mesh");
        }
    }
    Box::leak(m)
}

/// The implicit step's settings for the haptic loop: the stiff scenario's.
pub const SETTINGS: NewtonSettings = crate::stiff::SETTINGS;

/// The coarse lobe of Young's modulus `e` (Pa) with the volume terms at Poisson's ratio 0.45,
/// settled under gravity (2 s of implicit steps of 10 ms, converged: 4 Newton iterations of
/// 64 CG), for a coupling of `gain` (N/m, N s/m) at mesh step `h` (s): the lobe the static
/// reference [`static_press`](crate::surface::static_press) reads.
pub fn settled(e: f32, gain: (f32, f32), h: f32) -> Lobe<{ lobe_coarse::NODES }, 24> {
    settled_of(&material(e, Some(0.45)), gain, h)
}

/// [`settled`] of any `material`.
pub fn settled_of(
    material: &Material,
    gain: (f32, f32),
    h: f32,
) -> Lobe<{ lobe_coarse::NODES }, 24> {
    settle(lobe(material), gain, h)
}

/// `model` settled under gravity as [`settled`]'s, for a coupling of `gain` (N/m, N s/m) at
/// mesh step `h` (s).
pub fn settle<const M: usize, const S: usize, const T: usize>(
    model: &'static Model<M, S, T>,
    gain: (f32, f32),
    h: f32,
) -> Lobe<M, 24> {
    let mesh = model.mesh();
    let mut loads: Loads<0> = Loads::new();
    loads.set_gravity(Vec3::new(0.0, 0.0, -9.81)).unwrap();
    let mut state: Box<State<M>> = Box::default();
    state.reset(&mesh).unwrap();
    let mut ie: Box<ImplicitEuler<M>> = Box::default();
    ie.set_settings(NewtonSettings::new(4, 64)).unwrap();
    for _ in 0..200 {
        ie.step(&mesh, &loads, &mut state, 0.01).unwrap();
    }
    Lobe {
        surface: crate::surface::boundary_of(&mesh),
        mesh,
        loads,
        settled: state,
        // The proxy's contact does not depend on the probe's own step, which is not taken:
        // a short one, so that `configure` takes the coupling.
        settings: ProbeSettings {
            stiffness: gain.0,
            damping: gain.1,
            max_force: 1e6,
            max_slew: 1e6,
            dt: 1e-6,
            device_dt: h,
        },
        proxy: ProxySettings::DEFAULT,
        dt: h,
    }
}

/// The implicit step's haptic loop on a settled lobe: the proxy finds the contact on the
/// deformed surface each step, and the coupling is solved inside the implicit step.
pub struct Press<
    'a,
    const M: usize = { lobe_coarse::NODES },
    const S: usize = { lobe_coarse::SPRINGS },
    const T: usize = { lobe_coarse::TETRAHEDRA },
> {
    /// The lobe.
    pub lobe: &'a Lobe<M, 24>,
    /// The state stepped, from the lobe's settled one.
    pub state: Box<State<M>>,
    /// The proxy (its own coupling unused: only its contact and patch).
    pub probe: Box<Probe<24>>,
    /// The coupling of each step.
    pub coupling: ImplicitCoupling<24>,
    /// The step.
    pub integrator: Box<ImplicitEuler<M>>,
    /// Its matrix, assembled once a Newton iteration.
    pub jacobian: Box<Jacobian<M, S, T>>,
    last: Option<Vec3>,
}

impl<'a, const M: usize, const S: usize, const T: usize> Press<'a, M, S, T> {
    /// A press of the settled `lobe` with `settings` Newton and CG iterations.
    pub fn new(lobe: &'a Lobe<M, 24>, settings: NewtonSettings) -> Self {
        let mut integrator: Box<ImplicitEuler<M>> = Box::default();
        integrator.set_settings(settings).unwrap();
        Press {
            lobe,
            state: lobe.settled.clone(),
            probe: lobe.probe(),
            coupling: ImplicitCoupling::new(),
            integrator,
            jacobian: {
                let mut j: Box<Jacobian<_, _, _>> = Box::default();
                j.set_up(&lobe.mesh)
                    .expect("every edge of the lobe has a spring");
                j
            },
            last: None,
        }
    }

    /// One mesh step with the tool at `tool`: the device force (N), minus the coupling's
    /// force on the mesh at the step's end.
    pub fn step(&mut self, tool: Tool) -> Result<Vec3, springmesh::Error> {
        let lobe = self.lobe;
        let boundary = lobe.boundary();
        let h = lobe.dt;
        self.probe
            .surface_tick(&lobe.mesh, &boundary, &self.state, tool)?;
        let v = self
            .last
            .map_or(Vec3::ZERO, |q| (tool.position - q) * (1.0 / h));
        self.last = Some(tool.position);
        let gain = (lobe.settings.stiffness, lobe.settings.damping);
        self.probe
            .implicit_coupling(&self.state, tool, v, gain, &mut self.coupling)?;
        let system = (&self.coupling, &mut *self.jacobian);
        self.integrator
            .step_assembled(&lobe.mesh, &lobe.loads, &mut self.state, h, system)?;
        Ok(-self
            .coupling
            .force(self.state.positions(), self.state.velocities()))
    }
}

/// The lowest mode of `lobe` about its settled state, linear, in f64: its frequency (Hz) and
/// shape (m, mass-normalised), by 60 inverse iterations on the rest stiffness (springs and
/// volume terms, pinned nodes held).
pub fn lowest_mode(lobe: &Lobe<{ lobe_coarse::NODES }, 24>) -> (f64, Vec<[f64; 3]>) {
    let k = crate::stiffness::Stiffness::of_mesh(&lobe.mesh);
    let free = crate::free_nodes(&lobe.mesh);
    let m: Vec<f64> = lobe.mesh.masses().iter().map(|m| *m as f64).collect();
    let mut x: Vec<[f64; 3]> = free
        .iter()
        .enumerate()
        .map(|(i, f)| {
            if *f {
                [0.0, 0.0, 1.0 + (i % 7) as f64 * 0.01]
            } else {
                [0.0; 3]
            }
        })
        .collect();
    for _ in 0..60 {
        let f: Vec<[f64; 3]> = x.iter().zip(&m).map(|(v, m)| v.map(|c| c * m)).collect();
        x = crate::solve(&k, &free, &f);
        let norm = x
            .iter()
            .zip(&m)
            .map(|(v, m)| m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]))
            .sum::<f64>()
            .sqrt();
        for v in &mut x {
            *v = v.map(|c| c / norm);
        }
    }
    let kx = k.apply(1.0, &x);
    let w2: f64 = x
        .iter()
        .zip(&kx)
        .map(|(a, b)| a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
        .sum();
    (w2.sqrt() / (2.0 * core::f64::consts::PI), x)
}

/// The lobe let go from its settled state displaced 0.1 mm (at its largest) along `shape`,
/// stepped for 0.5 s at `h` (s), by position Verlet or, with `implicit`, by the assembled
/// implicit step with those settings: the mode's coordinate `phi^T M (x - x_settled)` each
/// step, from the start.
pub fn ring(
    lobe: &Lobe<{ lobe_coarse::NODES }, 24>,
    shape: &[[f64; 3]],
    h: f32,
    implicit: Option<NewtonSettings>,
) -> Vec<f64> {
    let peak = shape
        .iter()
        .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
        .fold(0.0, f64::max);
    let scale = 1e-4 / peak;
    let mut s = lobe.settled.clone();
    for (i, d) in shape.iter().enumerate() {
        let p = s.positions()[i]
            + Vec3::new(
                (d[0] * scale) as f32,
                (d[1] * scale) as f32,
                (d[2] * scale) as f32,
            );
        s.set_position(i as u16, p).unwrap();
    }
    let masses = lobe.mesh.masses();
    let q = |s: &State<{ lobe_coarse::NODES }>| -> f64 {
        s.positions()
            .iter()
            .zip(lobe.settled.positions())
            .zip(shape)
            .zip(masses)
            .map(|(((p, r), phi), m)| {
                *m as f64
                    * ((p.x - r.x) as f64 * phi[0]
                        + (p.y - r.y) as f64 * phi[1]
                        + (p.z - r.z) as f64 * phi[2])
            })
            .sum()
    };
    let mut ie: Box<ImplicitEuler<{ lobe_coarse::NODES }>> = Box::default();
    let mut jacobian: Box<
        Jacobian<{ lobe_coarse::NODES }, { lobe_coarse::SPRINGS }, { lobe_coarse::TETRAHEDRA }>,
    > = Box::default();
    jacobian.set_up(&lobe.mesh).unwrap();
    let none: ImplicitCoupling<1> = ImplicitCoupling::new();
    if let Some(settings) = implicit {
        ie.set_settings(settings).unwrap();
    }
    let mut out = vec![q(&s)];
    for _ in 0..(0.5 / h).round() as usize {
        match implicit {
            Some(_) => ie
                .step_assembled(&lobe.mesh, &lobe.loads, &mut s, h, (&none, &mut *jacobian))
                .map(|_| ()),
            None => PositionVerlet
                .step(&lobe.mesh, &lobe.loads, &mut s, h)
                .map(|_| ()),
        }
        .unwrap();
        out.push(q(&s));
    }
    out
}

/// A ringing's frequency (Hz), from its downward zero crossings, and the amplitude left after
/// one period of `f0` (Hz) as a share of the first: 1 undamped.
pub fn frequency_and_decay(q: &[f64], h: f32, f0: f64) -> (f64, f64) {
    let h = h as f64;
    let crossings: Vec<f64> = (1..q.len())
        .filter(|&j| q[j - 1] > 0.0 && q[j] <= 0.0)
        .map(|j| (j as f64 - 1.0 + q[j - 1] / (q[j - 1] - q[j])) * h)
        .collect();
    let f = match crossings.len() {
        0 => f64::NAN,
        1 => 0.25 / crossings[0],
        c => (c - 1) as f64 / (crossings[c - 1] - crossings[0]),
    };
    let period = ((1.0 / f0) / h).round() as usize;
    let after = q[period / 2..=period.min(q.len() - 1)]
        .iter()
        .fold(0.0f64, |a, b| a.max(b.abs()));
    (f, after / q[0].abs())
}

//! The coarse lobe as the proxy tests and the force-depth figure press it: its boundary, the
//! lobe settled under gravity, the haptic loop's probe settings, a press at a point of its
//! top and the linear f64 reference for that press.

use crate::haptic::{lobe_coarse, DT};
use springmesh::contact::{Boundary, BoundaryBuffer, ProxySettings};
use springmesh::mesh::{Mesh, TetMesh, TetSource};
use springmesh::{
    stability, Integrator, Loads, PositionVerlet, Probe, ProbeSettings, State, Tool, Vec3,
};

/// Nodes of the coarse lobe.
pub const N: usize = lobe_coarse::NODES;
/// Room for a lobe's boundary.
pub const B: usize = 2048;
/// The tool's radius (m), as the haptic loop's.
pub const RADIUS: f32 = crate::haptic::TOOL_RADIUS;

/// Points of a 3 mm grid within 12.4 mm of the top's axis (57 points).
pub fn grid() -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for i in -4i32..=4 {
        for j in -4i32..=4 {
            if i * i + j * j <= 17 {
                out.push((i as f64 * 3e-3, j as f64 * 3e-3));
            }
        }
    }
    out
}

/// The boundary of a baked mesh's tetrahedra.
pub fn boundary_of(mesh: &Mesh<'_>) -> Box<BoundaryBuffer<B>> {
    let nodes: Vec<[f32; 3]> = mesh
        .rest_positions()
        .iter()
        .map(|p| [p.x, p.y, p.z])
        .collect();
    let tets: Vec<[u16; 4]> = mesh.tetrahedra().iter().map(|t| t.nodes()).collect();
    let mut out: Box<BoundaryBuffer<B>> = Box::default();
    TetMesh {
        nodes: &nodes,
        tetrahedra: &tets,
    }
    .boundary(&mut *out)
    .expect("the lobe's boundary");
    out
}

/// A lobe of `M` nodes, its boundary, the state settled under gravity, and room for `G`
/// nodes in its probe's reaction (the haptic loop's 16 by default).
#[derive(Clone)]
pub struct Lobe<const M: usize = N, const G: usize = 24> {
    /// The baked mesh.
    pub mesh: Mesh<'static>,
    /// Its boundary triangles.
    pub surface: Box<BoundaryBuffer<B>>,
    /// Gravity.
    pub loads: Loads<0>,
    /// At rest under gravity.
    pub settled: Box<State<M>>,
    /// The haptic loop's probe settings: half the stiffest stable coupling at `dt`.
    pub settings: ProbeSettings,
    /// How its probe renders the surface: the default, the mesh's own reach.
    pub proxy: ProxySettings,
    /// The step (s).
    pub dt: f32,
}

impl Lobe {
    /// The coarse lobe the haptic loop steps, at its 1 ms.
    pub fn new() -> Lobe {
        Lobe::of(lobe_coarse::MESH.mesh().expect("baked lobe"), DT)
    }
}

impl<const M: usize, const G: usize> Lobe<M, G> {
    /// `mesh` at step `dt` (s): 3 s of position Verlet under gravity from rest, and the probe
    /// coupled at half the stiffest coupling stable at `dt`, as the haptic loop's (its
    /// damper and slew scaled by `dt / 1 ms`).
    pub fn of(mesh: Mesh<'static>, dt: f32) -> Lobe<M, G> {
        let surface = boundary_of(&mesh);
        let mut loads: Loads<0> = Loads::new();
        loads.set_gravity(Vec3::new(0.0, 0.0, -9.81)).unwrap();
        let mut settled: Box<State<M>> = Box::default();
        settled.reset(&mesh).unwrap();
        // The haptic loop's damper, in proportion to the step: its share of a node's
        // stability budget stays the same.
        let damping = 0.01 * dt / DT;
        let k = stability::max_coupling_stiffness(&mesh, &mut settled, dt, damping);
        for _ in 0..(3.0 / dt).round() as usize {
            PositionVerlet
                .step(&mesh, &loads, &mut settled, dt)
                .unwrap();
        }
        let settings = ProbeSettings {
            stiffness: 0.5 * k,
            damping,
            max_force: 5.0,
            max_slew: 0.5 * dt / DT,
            dt,
            device_dt: dt,
        };
        Lobe {
            mesh,
            surface,
            loads,
            settled,
            settings,
            proxy: ProxySettings::DEFAULT,
            dt,
        }
    }

    /// Brings the settled state to rest: `seconds` (s) more of steps, each velocity taken down
    /// by 0.2% a step (a lobe that hangs far, as the 840-node one does, 73 mm at its tip,
    /// still swings after the 3 s of `of`). The kinetic energy left (J).
    pub fn come_to_rest(&mut self, seconds: f32) -> f32 {
        for _ in 0..(seconds / self.dt).round() as usize {
            PositionVerlet
                .step(&self.mesh, &self.loads, &mut self.settled, self.dt)
                .unwrap();
            for i in 0..self.settled.node_count() as u16 {
                let v = self.settled.velocities()[i as usize];
                self.settled.set_velocity(i, v * 0.998).unwrap();
            }
        }
        self.settled.kinetic_energy(&self.mesh)
    }

    /// The settled lobe's lowest height (m): its held underside.
    pub fn underside(&self) -> f32 {
        self.settled
            .positions()
            .iter()
            .map(|p| p.z)
            .fold(f32::INFINITY, f32::min)
    }

    /// A state of the mesh at rest, where its probe's coupling was chosen: the scratch that
    /// `Probe::configure` checks the coupling against.
    pub fn at_rest(&self) -> Box<State<M>> {
        let mut s: Box<State<M>> = Box::default();
        s.reset(&self.mesh).expect("the lobe's mesh");
        s
    }

    /// The boundary, lent.
    pub fn boundary(&self) -> Boundary<'_> {
        self.surface.boundary(&self.mesh).unwrap()
    }

    /// A probe configured with the haptic settings.
    pub fn probe(&self) -> Box<Probe<G>> {
        let mut p: Box<Probe<G>> = Box::default();
        let mut scratch = self.at_rest();
        p.configure(self.settings, &self.mesh, &mut scratch)
            .unwrap();
        p.set_proxy(self.proxy).unwrap();
        p
    }

    /// The height (m) of the topmost surface over `(x, y)` with the nodes at `x`, and the
    /// triangle there; `None` off the lobe.
    pub fn height(&self, positions: &[Vec3], at: (f64, f64)) -> Option<(f64, u16)> {
        let mut best: Option<(f64, u16)> = None;
        for (t, tri) in self.boundary().triangles().iter().enumerate() {
            let [a, b, c] = tri.map(|i| positions[i as usize]);
            let p = [a, b, c].map(|v| [v.x as f64, v.y as f64, v.z as f64]);
            let d = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1])
                - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]);
            if d <= 0.0 {
                continue; // faces down or sideways
            }
            let u = ((at.0 - p[0][0]) * (p[2][1] - p[0][1])
                - (p[2][0] - p[0][0]) * (at.1 - p[0][1]))
                / d;
            let v = ((p[1][0] - p[0][0]) * (at.1 - p[0][1])
                - (at.0 - p[0][0]) * (p[1][1] - p[0][1]))
                / d;
            if u < -1e-9 || v < -1e-9 || u + v > 1.0 + 1e-9 {
                continue;
            }
            let z = p[0][2] + u * (p[1][2] - p[0][2]) + v * (p[2][2] - p[0][2]);
            if best.is_none_or(|b| z > b.0) {
                best = Some((z, t as u16));
            }
        }
        best
    }
}

impl Default for Lobe<N> {
    fn default() -> Self {
        Self::new()
    }
}

/// One tick of a press: the tool's bottom (m, the sphere's lowest point) and the device force
/// (N) it got.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// Height of the tool's lowest point (m).
    pub bottom: f64,
    /// The device force (N).
    pub force: Vec3,
    /// On a tick with no force, whether some tetrahedron of the mesh is inverted (no
    /// surface is left to keep there); false on the others.
    pub inverted: bool,
}

/// A straight-down press at `(x, y)` from `start` (m, the tool's bottom) to `end` at `speed`
/// (m/s), surface contact, from the settled lobe; one sample a tick.
pub fn press<const M: usize, const G: usize>(
    lobe: &Lobe<M, G>,
    at: (f64, f64),
    start: f64,
    end: f64,
    speed: f64,
) -> Vec<Sample> {
    press_with(lobe, at, start, end, speed, RADIUS)
}

/// [`press`] with a tool of `radius` (m).
pub fn press_with<const M: usize, const G: usize>(
    lobe: &Lobe<M, G>,
    at: (f64, f64),
    start: f64,
    end: f64,
    speed: f64,
    radius: f32,
) -> Vec<Sample> {
    let mut state = lobe.settled.clone();
    let mut probe = lobe.probe();
    let boundary = lobe.boundary();
    let dt = lobe.dt;
    let ticks = ((start - end) / (speed * dt as f64)).ceil() as usize;
    let mut out = Vec::with_capacity(ticks + 1);
    for k in 0..=ticks {
        let bottom = start - (k as f64) * speed * dt as f64;
        let tool = Tool::new(
            Vec3::new(at.0 as f32, at.1 as f32, (bottom + radius as f64) as f32),
            radius,
        );
        let force = probe
            .surface_tick(&lobe.mesh, &boundary, &state, tool)
            .expect("tick");
        PositionVerlet
            .step(&lobe.mesh, &(&lobe.loads, &*probe), &mut state, dt)
            .expect("step");
        let inverted = force == Vec3::ZERO && inverted(&lobe.mesh, state.positions());
        out.push(Sample {
            bottom,
            force,
            inverted,
        });
    }
    out
}

/// Whether some tetrahedron of `mesh` has turned inside out at positions `x` (m).
pub fn inverted(mesh: &Mesh<'_>, x: &[Vec3]) -> bool {
    mesh.tetrahedra().iter().any(|t| {
        let [a, b, c, d] = t.nodes().map(|i| x[i as usize]);
        (b - a).cross(c - a).dot(d - a) <= 0.0
    })
}

/// The distance (m) from `p` to the nearest point of the surface with the nodes at
/// `positions`, over every boundary triangle, in f64.
pub fn distance<const M: usize, const G: usize>(
    lobe: &Lobe<M, G>,
    positions: &[Vec3],
    p: [f64; 3],
) -> f64 {
    lobe.boundary()
        .triangles()
        .iter()
        .map(|tri| {
            let c = tri.map(|i| {
                let v = positions[i as usize];
                [v.x as f64, v.y as f64, v.z as f64]
            });
            let q = closest64(p, c);
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The closest point of triangle `c` to `p` (Ericson 5.1.5), in f64.
fn closest64(p: [f64; 3], [a, b, c]: [[f64; 3]; 3]) -> [f64; 3] {
    let sub = |u: [f64; 3], v: [f64; 3]| [u[0] - v[0], u[1] - v[1], u[2] - v[2]];
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let along =
        |o: [f64; 3], d: [f64; 3], t: f64| [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]];
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return along(a, ab, d1 / (d1 - d3));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return along(a, ac, d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return along(b, sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    [
        a[0] + ab[0] * v + ac[0] * w,
        a[1] + ab[1] * v + ac[1] * w,
        a[2] + ab[2] * v + ac[2] * w,
    ]
}

/// The linear f64 reference for a press whose tool's lowest point is at `bottom` (m) over
/// `at`: the contact the proxy finds on the settled lobe there (its depth `d0`, normal `n`,
/// contact point's weights `w` and the patch's shares `p`), and the force
/// `F = k d0 / (1 + k c)` of the coupling `k` in series with the mesh's compliance at the
/// contact, `c = n . (sum_k w_k g_k)`, `g = K^-1 (p n)` solved in f64 at rest (pinned nodes
/// held). `None` where the tool does not touch.
pub fn static_press<const M: usize, const G: usize>(
    lobe: &Lobe<M, G>,
    at: (f64, f64),
    bottom: f64,
) -> Option<f64> {
    // Unlimited, so that the mesh forces are the patch's shares; the contact found at the
    // surface (a tool that starts inside touches nothing), then followed to the depth.
    let mut probe: Box<Probe<G>> = Box::default();
    let settings = ProbeSettings {
        max_force: 1e6,
        max_slew: 1e6,
        ..lobe.settings
    };
    let mut scratch = lobe.at_rest();
    probe.configure(settings, &lobe.mesh, &mut scratch).ok()?;
    probe.set_proxy(lobe.proxy).ok()?;
    let settled = &*lobe.settled;
    let (surface, _) = lobe.height(settled.positions(), at)?;
    for b in [surface - 1e-6, bottom] {
        let tool = Tool::new(
            Vec3::new(at.0 as f32, at.1 as f32, (b + RADIUS as f64) as f32),
            RADIUS,
        );
        probe
            .surface_tick(&lobe.mesh, &lobe.boundary(), settled, tool)
            .ok()?;
    }
    let c = probe.contact()?;
    let n = [c.normal.x as f64, c.normal.y as f64, c.normal.z as f64];
    let total: f64 = probe.mesh_forces().map(|(_, f)| f.length() as f64).sum();
    let mut load = vec![[0.0f64; 3]; M];
    for (i, f) in probe.mesh_forces() {
        let share = f.length() as f64 / total;
        for a in 0..3 {
            load[i as usize][a] += share * n[a];
        }
    }
    let free = crate::free_nodes(&lobe.mesh);
    let g = crate::solve(
        &crate::stiffness::Stiffness::of_mesh(&lobe.mesh),
        &free,
        &load,
    );
    let compliance: f64 = c
        .corners
        .iter()
        .zip(c.weights)
        .map(|(&i, w)| w as f64 * (0..3).map(|a| n[a] * g[i as usize][a]).sum::<f64>())
        .sum();
    let k = lobe.settings.stiffness as f64;
    Some(k * c.depth as f64 / (1.0 + k * compliance))
}

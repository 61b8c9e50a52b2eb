//! The nonlinear static equilibrium of a mesh in f64, independent of the kernel's step: its
//! springs, volume terms, gravity and an implicit coupling, the energy minimised by Newton's
//! method (Gauss-Newton Hessian, matrix-free CG, a backtracking line search on the energy),
//! pinned nodes held. The reference for the implicit step's static forces.

// Coordinates of 3-vectors read best by index.
#![allow(clippy::needless_range_loop)]

use springmesh::contact::ImplicitCoupling;
use springmesh::mesh::Mesh;
use springmesh::Vec3;

type V = [f64; 3];
/// A coupling in f64: its shares `(node, share, start)`, point, normal, anchor (m) and
/// stiffness (N/m).
type Coupling = (Vec<(usize, f64, V)>, V, V, V, f64);

fn v64(v: Vec3) -> V {
    [v.x as f64, v.y as f64, v.z as f64]
}
fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// A mesh's static problem: the energy, its gradient and a Gauss-Newton Hessian product.
pub struct Problem<'a> {
    mesh: Mesh<'a>,
    gravity: V,
    coupling: Option<Coupling>,
    free: Vec<bool>,
}

impl<'a> Problem<'a> {
    /// `mesh` under `gravity` (m/s^2) and, where given, a coupling (its damper left out: a
    /// static solve).
    pub fn new<const G: usize>(
        mesh: Mesh<'a>,
        gravity: Vec3,
        coupling: Option<&ImplicitCoupling<G>>,
    ) -> Self {
        let coupling = coupling.filter(|c| !c.shares().is_empty()).map(|c| {
            let k = c.contact();
            (
                c.shares()
                    .iter()
                    .map(|s| (s.node as usize, s.share as f64, v64(s.start)))
                    .collect(),
                v64(k.point),
                v64(k.normal),
                v64(k.anchor),
                k.stiffness as f64,
            )
        });
        let free = crate::free_nodes(&mesh);
        Problem {
            mesh,
            gravity: v64(gravity),
            coupling,
            free,
        }
    }

    /// The same problem with the coupling's stiffness `k` (N/m): far stiffer than the mesh,
    /// the tissue's own force at the anchor, with no coupling in series.
    pub fn with_stiffness(mut self, k: f64) -> Self {
        if let Some(c) = &mut self.coupling {
            c.4 = k;
        }
        self
    }

    /// The coupling's push (N) into the surface at `x`, before its clamp at 0.
    pub fn push(&self, x: &[V]) -> f64 {
        let Some((shares, point, n, anchor, k)) = &self.coupling else {
            return 0.0;
        };
        let mut p = *point;
        for (i, s, start) in shares {
            for a in 0..3 {
                p[a] += s * (x[*i][a] - start[a]);
            }
        }
        k * dot(*n, sub(p, *anchor))
    }

    /// The energy (J) at `x` and its gradient (N).
    pub fn energy(&self, x: &[V]) -> (f64, Vec<V>) {
        let mut e = 0.0;
        let mut g = vec![[0.0; 3]; x.len()];
        for s in self.mesh.springs() {
            let (i, j) = (s.i() as usize, s.j() as usize);
            let d = sub(x[j], x[i]);
            let l = dot(d, d).sqrt();
            let stretch = l - s.rest_length() as f64;
            let k = s.stiffness() as f64;
            e += 0.5 * k * stretch * stretch;
            for a in 0..3 {
                let f = k * stretch * d[a] / l;
                g[j][a] += f;
                g[i][a] -= f;
            }
        }
        for (t, term) in self.mesh.tetrahedra().iter().zip(self.mesh.volume_terms()) {
            let (d, grads, nodes) = tet(t, x);
            let v0 = t.rest_volume() as f64;
            let dv = d / 6.0 - v0;
            let k = term.stiffness as f64;
            e += k * dv * dv / (2.0 * v0);
            for (c, gr) in nodes.iter().zip(grads) {
                for a in 0..3 {
                    g[*c][a] += k * dv / v0 * gr[a] / 6.0;
                }
            }
        }
        for ((xi, m), gi) in x.iter().zip(self.mesh.masses()).zip(&mut g) {
            e -= *m as f64 * dot(self.gravity, *xi);
            for a in 0..3 {
                gi[a] -= *m as f64 * self.gravity[a];
            }
        }
        let push = self.push(x);
        if let (Some((shares, _, n, _, k)), true) = (&self.coupling, push > 0.0) {
            e += push * push / (2.0 * k);
            for (i, s, _) in shares {
                for a in 0..3 {
                    g[*i][a] += push * s * n[a];
                }
            }
        }
        for (gi, f) in g.iter_mut().zip(&self.free) {
            if !f {
                *gi = [0.0; 3];
            }
        }
        (e, g)
    }

    /// The Gauss-Newton Hessian at `x` times `u`: springs' full Hessian with its transverse
    /// part clamped at 0, the volume terms' `(k / V0) dV dV^T`, the coupling's `k s s^T n n^T`
    /// while it pushes.
    fn hessian(&self, x: &[V], u: &[V]) -> Vec<V> {
        let mut q = vec![[0.0; 3]; x.len()];
        for s in self.mesh.springs() {
            let (i, j) = (s.i() as usize, s.j() as usize);
            let d = sub(x[j], x[i]);
            let l = dot(d, d).sqrt();
            let n = [d[0] / l, d[1] / l, d[2] / l];
            let k = s.stiffness() as f64;
            let t = (1.0 - s.rest_length() as f64 / l).max(0.0);
            let du = sub(u[j], u[i]);
            let along = dot(n, du);
            for a in 0..3 {
                let f = k * (along * n[a] + t * (du[a] - along * n[a]));
                q[j][a] += f;
                q[i][a] -= f;
            }
        }
        for (t, term) in self.mesh.tetrahedra().iter().zip(self.mesh.volume_terms()) {
            let (_, grads, nodes) = tet(t, x);
            let c = term.stiffness as f64 / (36.0 * t.rest_volume() as f64);
            let gu: f64 = nodes.iter().zip(&grads).map(|(n, g)| dot(*g, u[*n])).sum();
            for (n, g) in nodes.iter().zip(grads) {
                for a in 0..3 {
                    q[*n][a] += c * g[a] * gu;
                }
            }
        }
        if let (Some((shares, _, n, _, k)), true) = (&self.coupling, self.push(x) > 0.0) {
            let along: f64 = shares.iter().map(|(i, s, _)| s * dot(*n, u[*i])).sum();
            for (i, s, _) in shares {
                for a in 0..3 {
                    q[*i][a] += k * s * along * n[a];
                }
            }
        }
        for (qi, f) in q.iter_mut().zip(&self.free) {
            if !f {
                *qi = [0.0; 3];
            }
        }
        q
    }

    /// The equilibrium (m) from `start`: Newton to a gradient norm of `1e-9` of the weight
    /// (N), each direction by CG to a relative residual of `1e-10`, each step cut in half
    /// until the energy falls (to its round-off). Panics where 200 Newton iterations, or a
    /// direction's CG, do not get there.
    pub fn solve(&self, start: &[Vec3]) -> Vec<V> {
        let mut x: Vec<V> = start.iter().map(|p| v64(*p)).collect();
        let weight: f64 = self.mesh.masses().iter().map(|m| *m as f64).sum::<f64>()
            * dot(self.gravity, self.gravity).sqrt();
        let scale = weight.max(1e-3);
        for _ in 0..200 {
            let (e, g) = self.energy(&x);
            let norm = g.iter().map(|v| dot(*v, *v)).sum::<f64>().sqrt();
            if norm <= 1e-9 * scale {
                return x;
            }
            let step = self.cg(&x, &g);
            let mut t = 1.0;
            loop {
                let trial: Vec<V> = x
                    .iter()
                    .zip(&step)
                    .map(|(xi, d)| [xi[0] - t * d[0], xi[1] - t * d[1], xi[2] - t * d[2]])
                    .collect();
                if self.energy(&trial).0 <= e + 1e-14 * e.abs() || t < 1e-6 {
                    x = trial;
                    break;
                }
                t *= 0.5;
            }
        }
        panic!("the static equilibrium was not found in 200 Newton iterations");
    }

    /// `H d = g` by CG: to its relative residual of `1e-10`, or as far as 30 passes get.
    fn cg(&self, x: &[V], g: &[V]) -> Vec<V> {
        crate::conjugate_gradients(|p| self.hessian(x, p), g, 30)
            .expect("the Newton direction's CG did not converge")
    }
}

/// `D = 6 V`, its gradients and the nodes of tetrahedron `t` at `x`.
fn tet(t: &springmesh::Tetrahedron, x: &[V]) -> (f64, [V; 4], [usize; 4]) {
    let nodes = t.nodes().map(|i| i as usize);
    let [x0, x1, x2, x3] = nodes.map(|i| x[i]);
    let (e1, e2, e3) = (sub(x1, x0), sub(x2, x0), sub(x3, x0));
    let (g1, g2, g3) = (cross(e2, e3), cross(e3, e1), cross(e1, e2));
    let g0 = [
        -(g1[0] + g2[0] + g3[0]),
        -(g1[1] + g2[1] + g3[1]),
        -(g1[2] + g2[2] + g3[2]),
    ];
    (dot(e1, g1), [g0, g1, g2, g3], nodes)
}

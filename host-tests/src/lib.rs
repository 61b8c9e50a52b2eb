//! The std host harness of springmesh: helpers shared by the host tests, and the
//! reproduction of the seed paper (`scenario`, `experiments`, `reference`, `svg`, and the
//! `reproduce` program).

/// The baker's layers, from the `springmesh-bake` crate, where the tests and the reproduction
/// have always found them.
pub use springmesh_bake::{bake, homogenize, import, parse_args, stiffness};
/// The scenarios the firmware runs too, from the `springmesh-scenarios` crate.
pub use springmesh_scenarios::{c_ffi, fixed_golden, golden, haptic, stiff};
pub mod c_step;
pub mod device;
pub mod equilibrium;
pub mod experiments;
pub mod forces;
pub mod lattice;
pub mod multirate;
pub mod reference;
pub mod report;
pub mod scenario;
pub mod stretch;
pub mod surface;
pub mod svg;
pub mod table;
pub mod tissue;

use springmesh::{Model, Vec3};

/// How far a probe's device force `device` (N), less its port's damper, and its mesh forces are
/// from summing to zero:
/// the largest of `|device + sum of mesh forces|` over the axes (N), and the device force's
/// magnitude (N) to measure it against, both in f64.
pub fn imbalance<const G: usize>(probe: &springmesh::Probe<G>, device: Vec3) -> (f64, f64) {
    // The port's damper is between the device and the ground: the mesh feels the rest, the
    // coupling's force (the difference would round).
    let device = if probe.port().brake() == Vec3::ZERO {
        device
    } else {
        probe.coupling_force()
    };
    let mut sum = [device.x as f64, device.y as f64, device.z as f64];
    for (_, f) in probe.mesh_forces() {
        sum[0] += f.x as f64;
        sum[1] += f.y as f64;
        sum[2] += f.z as f64;
    }
    let worst = sum.iter().fold(0.0f64, |a, s| a.max(s.abs()));
    let d = [device.x, device.y, device.z].map(f64::from);
    (worst, (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt())
}

/// Every bit of a model's observable state, for "left the model as it was" checks.
pub fn snapshot<const N: usize, const S: usize, const T: usize>(m: &Model<N, S, T>) -> Vec<u32> {
    let mut out = Vec::new();
    let mut v3 = |vs: &[Vec3]| {
        for v in vs {
            out.extend([v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]);
        }
    };
    v3(m.positions());
    v3(m.velocities());
    v3(m.rest_positions());
    let forces: Vec<Vec3> = (0..m.node_count() as u16)
        .map(|i| m.external_force(i))
        .collect();
    v3(&forces);
    v3(&[m.gravity()]);
    out.extend(m.masses().iter().map(|x| x.to_bits()));
    out.extend(m.inverse_masses().iter().map(|x| x.to_bits()));
    for s in m.springs() {
        out.extend([
            s.i() as u32,
            s.j() as u32,
            s.rest_length().to_bits(),
            s.stiffness().to_bits(),
            s.damping().to_bits(),
        ]);
    }
    for t in m.tetrahedra() {
        out.extend(t.nodes().map(u32::from));
        out.push(t.rest_volume().to_bits());
    }
    out.push(m.node_count() as u32);
    out.push(m.spring_count() as u32);
    out
}

pub use golden::hash as state_hash;

/// Sets flush-to-zero and denormals-are-zero for this thread's floating point (x86-64 MXCSR
/// bits 15 and 6; aarch64 FPCR.FZ), so that a step's time does not depend on whether the state
/// wanders into subnormals (x86 takes about a hundred cycles an operation there). Results then
/// differ from IEEE arithmetic wherever a subnormal would have appeared, so the bit-for-bit
/// tests (golden hashes) do not call it; the timing runs do. A no-op on other targets.
pub fn flush_subnormals_to_zero() {
    #[cfg(target_arch = "x86_64")]
    {
        let mut csr: u32 = 0;
        // SAFETY: stmxcsr/ldmxcsr read and write this thread's SSE control word only.
        unsafe {
            std::arch::asm!("stmxcsr [{}]", in(reg) &mut csr, options(nostack));
            csr |= 0x8040;
            std::arch::asm!("ldmxcsr [{}]", in(reg) &csr, options(nostack));
        }
    }
    #[cfg(target_arch = "aarch64")]
    {
        let mut fpcr: u64;
        // SAFETY: FPCR is this thread's floating-point control register.
        unsafe {
            std::arch::asm!("mrs {}, fpcr", out(reg) fpcr);
            fpcr |= 1 << 24;
            std::arch::asm!("msr fpcr, {}", in(reg) fpcr);
        }
    }
}

/// One mass `m` (kg) on one spring `k` (N/m) along x, the other end pinned at the origin,
/// rest length `l0` (m), started at rest stretched by `amplitude` (m).
pub fn oscillator(m: f32, k: f32, c: f32, l0: f32, amplitude: f32) -> Model<2, 1> {
    let mut model = Model::new();
    let a = model.add_node(Vec3::ZERO, 1.0).unwrap();
    let b = model.add_node(Vec3::new(l0, 0.0, 0.0), m).unwrap();
    model.add_spring(a, b, k, c).unwrap();
    model.pin(a).unwrap();
    model
        .set_position(b, Vec3::new(l0 + amplitude, 0.0, 0.0))
        .unwrap();
    model
}

/// Least-squares slope of `ln y` against `ln x`.
pub fn log_log_slope(xs: &[f64], ys: &[f64]) -> f64 {
    let n = xs.len() as f64;
    let lx: Vec<f64> = xs.iter().map(|x| x.ln()).collect();
    let ly: Vec<f64> = ys.iter().map(|y| y.ln()).collect();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// Steps `model` until no node moves faster than `speed` (m/s) or `max_steps` have run;
/// returns the steps taken. Test-side only: the kernel itself never loops on the state.
pub fn settle<const N: usize, const S: usize, const T: usize>(
    model: &mut Model<N, S, T>,
    integ: &mut dyn springmesh::Integrator<N>,
    dt: f32,
    speed: f32,
    max_steps: usize,
) -> usize {
    for n in 0..max_steps {
        model.step(integ, dt).expect("step failed while settling");
        if n % 50 == 49 && model.velocities().iter().all(|v| v.length() < speed) {
            return n + 1;
        }
    }
    max_steps
}

/// The least-squares slope of `y` on `x` over the samples `(x, y)`.
pub fn slope(samples: &[(f64, f64)]) -> f64 {
    let n = samples.len() as f64;
    let (mx, my) = (
        samples.iter().map(|s| s.0).sum::<f64>() / n,
        samples.iter().map(|s| s.1).sum::<f64>() / n,
    );
    let sxy: f64 = samples.iter().map(|s| (s.0 - mx) * (s.1 - my)).sum();
    let sxx: f64 = samples.iter().map(|s| (s.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// Linear static displacement (m) of `model` about its rest state under its external forces
/// (N): solves `K u = f` by conjugate gradients in f64, `K` the spring stiffness at rest
/// (`k n n^T` blocks) and the tetrahedra's volume terms (`(k_v / V0) dV dV^T`, the gradient
/// of the volume found here in f64 from the rest positions), pinned nodes held. Independent
/// of every integrator: the reference for static checks. Panics if CG does not reach a
/// relative residual of `1e-10`.
pub fn static_solve<const N: usize, const S: usize, const T: usize>(
    model: &Model<N, S, T>,
) -> Vec<[f64; 3]> {
    let free = free_nodes(&model.mesh());
    let f: Vec<[f64; 3]> = (0..model.node_count() as u16)
        .map(|i| {
            let f = model.external_force(i);
            [f.x as f64, f.y as f64, f.z as f64]
        })
        .collect();
    solve(&stiffness::Stiffness::new(model), &free, &f)
}

/// Which nodes of `mesh` are free (not pinned).
pub fn free_nodes(mesh: &springmesh::mesh::Mesh<'_>) -> Vec<bool> {
    mesh.inverse_masses().iter().map(|w| *w != 0.0).collect()
}

/// `u` (m) with `K u = f` (N) on the `free` nodes, the others held, by conjugate gradients in
/// f64 to a relative residual of `1e-10` (panics if it does not get there).
pub fn solve(stiffness: &stiffness::Stiffness, free: &[bool], f: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let apply = |u: &[[f64; 3]]| -> Vec<[f64; 3]> {
        let mut out = stiffness.apply(1.0, u);
        for (o, f) in out.iter_mut().zip(free) {
            if !f {
                *o = [0.0; 3];
            }
        }
        out
    };
    let b: Vec<[f64; 3]> = f
        .iter()
        .zip(free)
        .map(|(f, fr)| if *fr { *f } else { [0.0; 3] })
        .collect();
    conjugate_gradients(apply, &b, 20).expect("static solve did not converge")
}

/// `u` with `A u = b` by conjugate gradients in f64, `A` symmetric positive (semi-)definite
/// given as its product: to a relative residual of `1e-10`, or `None` after `passes` times
/// the unknowns' count of iterations.
pub fn conjugate_gradients(
    apply: impl Fn(&[[f64; 3]]) -> Vec<[f64; 3]>,
    b: &[[f64; 3]],
    passes: usize,
) -> Option<Vec<[f64; 3]>> {
    let n = b.len();
    let dot = |a: &[[f64; 3]], b: &[[f64; 3]]| -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| x[0] * y[0] + x[1] * y[1] + x[2] * y[2])
            .sum()
    };
    let mut r = b.to_vec();
    let mut u = vec![[0.0; 3]; n];
    let mut p = r.clone();
    let mut rr = dot(&r, &r);
    let r0 = rr.sqrt();
    for _ in 0..passes * 3 * n {
        if rr.sqrt() <= 1e-10 * r0 {
            return Some(u);
        }
        let ap = apply(&p);
        let alpha = rr / dot(&p, &ap);
        for i in 0..n {
            for a in 0..3 {
                u[i][a] += alpha * p[i][a];
                r[i][a] -= alpha * ap[i][a];
            }
        }
        let rr_new = dot(&r, &r);
        for i in 0..n {
            for a in 0..3 {
                p[i][a] = r[i][a] + rr_new / rr * p[i][a];
            }
        }
        rr = rr_new;
    }
    (rr.sqrt() <= 1e-10 * r0).then_some(u)
}

/// True when position Verlet at `dt` (s) stays bounded for 3000 steps on a copy of `model`
/// after a small deterministic kick (energy below 10 times its start, no divergence).
pub fn verlet_stable<const N: usize, const S: usize, const T: usize>(
    model: &Model<N, S, T>,
    dt: f32,
) -> bool {
    let mut m = model.clone();
    for i in 0..m.node_count() as u16 {
        let s = i as f32;
        let v = Vec3::new((s * 1.3).sin(), (s * 0.7).cos(), (s * 2.9).sin()) * 1e-3;
        m.set_velocity(i, v).unwrap();
    }
    let e0 = m.energy();
    for _ in 0..3000 {
        if m.step(&mut springmesh::PositionVerlet, dt).is_err() {
            return false;
        }
    }
    m.energy() < 10.0 * e0
}

/// The largest step (s) at which [`verlet_stable`] holds, by 20 bisections between `lo`
/// (stable) and `hi` (unstable).
pub fn verlet_limit<const N: usize, const S: usize, const T: usize>(
    model: &Model<N, S, T>,
    mut lo: f32,
    mut hi: f32,
) -> f32 {
    assert!(verlet_stable(model, lo), "not stable at the low end {lo}");
    assert!(!verlet_stable(model, hi), "stable at the high end {hi}");
    for _ in 0..20 {
        let mid = 0.5 * (lo + hi);
        if verlet_stable(model, mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// A 4 x 4 x 4 cell box of `material` at `spacing` (m), 6-split, its x = 0 face pinned, and
/// the index of the middle node of its x = 4 face.
pub fn pinned_block(
    material: &springmesh::Material,
    spacing: f32,
) -> (Box<Model<125, 700, 384>>, u16) {
    use springmesh::mesh::{Split, TetBox};
    let b = TetBox::new([4, 4, 4], spacing, Split::Six);
    let mut m: Box<Model<125, 700, 384>> = Box::new(Model::new());
    b.build(material, &mut *m.edit()).unwrap();
    for j in 0..5 {
        for k in 0..5 {
            m.pin(b.node_at(0, j, k).unwrap()).unwrap();
        }
    }
    (m, b.node_at(4, 2, 2).unwrap())
}

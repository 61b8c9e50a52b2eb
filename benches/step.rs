//! One step of each integrator on square meshes of about 200 to 4000 nodes.
//!
//! `cargo bench --bench step`; the README's table of ns per spring per step comes from it.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use springmesh::integrate::Refined;
use springmesh::mesh::{SpringParams, SquareMesh};
use springmesh::{
    ExplicitEuler, ImplicitEuler, Integrator, Model, NewtonSettings, NewtonStart, Pbd, PbdSettings,
    PositionVerlet, SemiImplicitEuler, StormerVerlet, Termination, Vec3, Xpbd,
};
use std::hint::black_box;

const P: SpringParams = SpringParams {
    stiffness: 50.0,
    damping: 0.05,
};

fn mesh(columns: u16, rows: u16) -> SquareMesh {
    let n = SquareMesh::nodes_for(columns, rows) as f32;
    SquareMesh::uniform(columns, rows, 0.005, 0.001 * n, P)
}

fn run<const N: usize, const S: usize>(c: &mut Criterion, columns: u16, rows: u16) {
    let mesh = mesh(columns, rows);
    let mut model: Box<Model<N, S>> = Box::new(Model::new());
    mesh.build(&mut *model.edit()).unwrap();
    mesh.pin_left_edge(&mut *model.edit()).unwrap();
    model
        .set_force(mesh.middle().unwrap(), Vec3::new(0.0, -0.1, 0.0))
        .unwrap();
    let springs = model.spring_count() as u64;
    let mut g = c.benchmark_group("step");
    g.throughput(Throughput::Elements(springs));
    let id = |name: &str| BenchmarkId::new(name, model.node_count());
    let dt = 1.0e-4;
    // The split path, as firmware steps: mesh borrowed, loads read, only the state written.
    let mesh = model.mesh();
    let loads = model.loads();
    let fresh = || Box::new(model.state().clone());
    let mut bench = |name: &str, integ: &mut dyn Integrator<N>| {
        let mut state = fresh();
        g.bench_function(id(name), |b| {
            b.iter(|| integ.step(&mesh, loads, black_box(&mut *state), dt))
        });
    };
    bench("explicit_euler", &mut ExplicitEuler);
    bench("semi_implicit_euler", &mut SemiImplicitEuler);
    bench("stormer_verlet", &mut *Box::new(StormerVerlet::<N>::new()));
    bench("position_verlet", &mut PositionVerlet);
    // Written for cores without a fast square root: on x86 the exact step has SSE's.
    bench(
        "position_verlet_refined",
        &mut *Box::new(Refined::<PositionVerlet, S>::new(PositionVerlet)),
    );
    // Implicit Euler with the firmware's golden caps: 2 Newton x 20 CG, fixed work.
    let settings = NewtonSettings {
        newton_iterations: 2,
        cg_iterations: 20,
        tolerance: 1.0e-6,
        termination: Termination::FixedWork,
        start: NewtonStart::Prediction,
    };
    let mut ie: Box<ImplicitEuler<N>> = Box::new(ImplicitEuler::with_settings(settings).unwrap());
    bench("implicit_euler_2x20", &mut *ie);
    let mut pbd: Box<Pbd<N>> = Box::new(Pbd::with_settings(PbdSettings::default()).unwrap());
    bench("pbd_10", &mut *pbd);
    let mut xpbd: Box<Xpbd<N, S>> = Box::new(Xpbd::with_iterations(10).unwrap());
    bench("xpbd_10", &mut *xpbd);
    g.finish();
}

macro_rules! sizes {
    ($c:ident; $(($w:literal, $h:literal)),*) => {$(
        run::<{ SquareMesh::nodes_for($w, $h) }, { SquareMesh::springs_for($w, $h, SquareMesh::uniform($w, $h, 1.0, 1.0, P).kinds()) }>($c, $w, $h);
    )*};
}

/// Flush-to-zero and denormals-are-zero (MXCSR bits 15 and 6) for the timing thread, so that
/// a step's time does not hang on subnormals (`host-tests/src/bin/state_timing.rs` shows the
/// difference); a no-op off x86-64.
fn flush_subnormals_to_zero() {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: reads and writes this thread's SSE control word only.
    unsafe {
        let mut csr: u32 = 0;
        std::arch::asm!("stmxcsr [{}]", in(reg) &mut csr, options(nostack));
        csr |= 0x8040;
        std::arch::asm!("ldmxcsr [{}]", in(reg) &csr, options(nostack));
    }
}

fn steps(c: &mut Criterion) {
    flush_subnormals_to_zero();
    sizes!(c; (20, 10), (25, 20), (40, 25), (50, 40), (80, 50));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(1));
    targets = steps
}
criterion_main!(benches);

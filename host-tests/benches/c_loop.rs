//! The kernel's semi-implicit Euler and position Verlet steps against plain C loops of the same
//! physics (`c/step.c`, compiled by `build.rs` with gcc -O3), in the same run, on the same
//! meshes: a 63 x 63-node cloth (1 cm, k = 5 N/m), tetrahedral liver boxes up to 4,096 nodes
//! and squares from 200 nodes, at dt = 1 ms.
//!
//! `cargo bench -p springmesh-host-tests --bench c_loop` (add
//! `RUSTFLAGS="-C target-cpu=native"` for the native build: the C is then built with
//! `-march=native` too; `SPRINGMESH_C_NATIVE=1` builds the C alone with it). Prints the C's
//! compiler flags first. Prints, for each mesh and step, the nanoseconds a step of each, their
//! ratio and the kernel's nanoseconds a spring, and checks first that both give the same bits
//! (both under the flush-to-zero the timing sets); then the time to build the 4,096-node box.

use springmesh::mesh::{Split, SpringParams, SquareMesh, TetBox};
use springmesh::{Integrator, Material, Model, PositionVerlet, SemiImplicitEuler, Vec3};
use springmesh_host_tests::c_step::{step, CStep, Plain};
use std::hint::black_box;
use std::time::Instant;

const DT: f32 = 1.0e-3;

/// Times `rounds` batches of `steps` steps of the kernel and of C, alternating, each going on
/// from where its last batch ended (both give the same bits, so both always do the same work),
/// and returns the fastest batch of each (ns a step): the minimum filters out the time other
/// work on the machine took.
fn time<const N: usize, const S: usize, const T: usize>(
    m: &Model<N, S, T>,
    kernel: &mut dyn Integrator<N>,
    c: CStep,
    steps: usize,
    rounds: usize,
) -> (f64, f64) {
    let mesh = m.mesh();
    let loads = m.loads();
    let g = m.gravity();
    let mut state = Box::new(m.state().clone());
    let mut plain = Plain::new(m.positions(), m.velocities());
    let (mut best_k, mut best_c) = (f64::MAX, f64::MAX);
    for _ in 0..rounds {
        let t = Instant::now();
        for _ in 0..steps {
            kernel
                .step(&mesh, loads, black_box(&mut state), DT)
                .unwrap();
        }
        best_k = best_k.min(t.elapsed().as_nanos() as f64 / steps as f64);
        let t = Instant::now();
        for _ in 0..steps {
            step(c, &mesh, black_box(&mut plain), g, DT);
        }
        best_c = best_c.min(t.elapsed().as_nanos() as f64 / steps as f64);
    }
    // The same bits: a comparison of different physics would mean nothing.
    assert_eq!(state.positions(), &plain.x[..], "C and the kernel differ");
    assert_eq!(state.velocities(), &plain.v[..], "C and the kernel differ");
    (best_k, best_c)
}

fn report<const N: usize, const S: usize, const T: usize>(name: &str, m: &Model<N, S, T>) {
    // `cargo bench --bench c_loop -- NAME`: only the meshes whose names contain NAME.
    let filter: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    if !filter.is_empty() && !filter.iter().any(|f| name.contains(f.as_str())) {
        return;
    }
    let springs = m.spring_count();
    // About 1 ms a batch.
    let steps = (1.0e5 / springs as f64).max(1.0) as usize;
    for (name_of_step, kernel, c) in [
        (
            "semi_implicit_euler",
            &mut SemiImplicitEuler as &mut dyn Integrator<N>,
            CStep::SemiImplicitEuler,
        ),
        (
            "position_verlet",
            &mut PositionVerlet,
            CStep::PositionVerlet,
        ),
    ] {
        let (k, cc) = time(m, kernel, c, steps, 300);
        println!(
            "{name} {} nodes {springs} springs {name_of_step}: kernel {:.1} us, C {:.1} us, ratio {:.3}, kernel {:.2} ns a spring",
            m.node_count(),
            k / 1e3,
            cc / 1e3,
            k / cc,
            k / springs as f64
        );
    }
}

fn square<const N: usize, const S: usize>(
    columns: u16,
    rows: u16,
    k: f32,
    node_mass: f32,
) -> Box<Model<N, S>> {
    let n = SquareMesh::nodes_for(columns, rows) as f32;
    let mesh = SquareMesh::uniform(
        columns,
        rows,
        0.01,
        node_mass * n,
        SpringParams {
            stiffness: k,
            damping: 0.001,
        },
    );
    let mut m: Box<Model<N, S>> = Box::new(Model::new());
    mesh.build(&mut *m.edit()).unwrap();
    mesh.pin_left_edge(&mut *m.edit()).unwrap();
    m.set_gravity(Vec3::new(0.0, -9.81, 0.0)).unwrap();
    m
}

fn tet_box<const N: usize, const S: usize, const T: usize>(cells: [u16; 3]) -> Box<Model<N, S, T>> {
    let b = TetBox::new(cells, 0.01, Split::Six);
    let mut m: Box<Model<N, S, T>> = Box::new(Model::new());
    b.build(&Material::LIVER, &mut *m.edit()).unwrap();
    for j in 0..=cells[1] {
        for k in 0..=cells[2] {
            m.pin(b.node_at(0, j, k).unwrap()).unwrap();
        }
    }
    m.set_gravity(Vec3::new(0.0, 0.0, -9.81)).unwrap();
    m
}

macro_rules! square_case {
    ($name:literal, $c:literal, $r:literal, $k:expr, $mass:expr) => {{
        const M: SquareMesh = SquareMesh::uniform(
            $c,
            $r,
            0.01,
            1.0,
            SpringParams {
                stiffness: 1.0,
                damping: 0.0,
            },
        );
        let m = square::<{ M.node_count() }, { M.spring_count() }>($c, $r, $k, $mass);
        report($name, &*m);
    }};
}

macro_rules! box_case {
    ($name:literal, $cells:expr) => {{
        const B: TetBox = TetBox::new($cells, 0.01, Split::Six);
        let m =
            tet_box::<{ B.node_count() }, { B.spring_count() }, { B.tetrahedron_count() }>($cells);
        report($name, &*m);
    }};
}

fn main() {
    // `cargo test` runs benches once with --bench absent: only time when asked to.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    // Subnormals cost x86 about a hundred cycles an operation, in C and in Rust alike: off,
    // so the ratio is of the loops, not of where the state wandered.
    springmesh_host_tests::flush_subnormals_to_zero();
    println!(
        "C: {} (cc crate); kernel: rustc {}",
        springmesh_host_tests::c_ffi::C_FLAGS,
        if cfg!(target_feature = "avx") {
            "with AVX (target-cpu=native or similar)"
        } else {
            "for the baseline x86-64 (SSE2)"
        }
    );
    square_case!("square-20x10", 20, 10, 50.0, 1.0e-3);
    square_case!("square-40x25", 40, 25, 50.0, 1.0e-3);
    square_case!("cloth-63x63", 63, 63, 5.0, 1.0e-4);
    box_case!("box-7x5x5", [7, 5, 5]);
    box_case!("box-9x9x9", [9, 9, 9]);
    box_case!("box-15x15x15", [15, 15, 15]);
    build_time();
}

/// The time to build the 4,096-node liver box (the fastest of five).
fn build_time() {
    const B: TetBox = TetBox::new([15, 15, 15], 0.01, Split::Six);
    let mut best = f64::MAX;
    for _ in 0..5 {
        let mut m: Box<Model<{ B.node_count() }, { B.spring_count() }>> = Box::default();
        let t = Instant::now();
        B.build(&Material::LIVER, &mut *m.edit()).unwrap();
        best = best.min(t.elapsed().as_secs_f64() * 1e3);
    }
    println!(
        "build box-15x15x15 {} nodes {} springs: {best:.1} ms",
        B.node_count(),
        B.spring_count()
    );
}

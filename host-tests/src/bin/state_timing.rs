//! Does a step's time depend on the state? Times implicit Euler (fixed work) and position
//! Verlet on a 6 x 6 x 6 liver block at rest, sagging under gravity, and crushed by a force on
//! its free face, with IEEE subnormals and with flush-to-zero, and prints the ratios.
//!
//! `cargo run --release -p springmesh-host-tests --bin state_timing`

use springmesh::mesh::{Split, TetBox};
use springmesh::{
    ImplicitEuler, Integrator, Material, Model, NewtonSettings, PositionVerlet, Vec3,
};
use std::time::Instant;

const BOX: TetBox = TetBox::new([6, 6, 6], 0.005, Split::Six);
type Block = Model<{ BOX.node_count() }, { BOX.spring_count() }>;

/// The block in one of three states: 0 at rest, 1 after 2000 steps under gravity, 2 after 2000
/// steps pressed by 0.5 N spread over its free face.
fn block(state: usize) -> Box<Block> {
    let mut m: Box<Block> = Box::default();
    BOX.build(&Material::LIVER, &mut *m.edit()).unwrap();
    let [cx, cy, cz] = BOX.cells;
    let (mut face, mut free) = (Vec::new(), Vec::new());
    for j in 0..=cy {
        for k in 0..=cz {
            face.push(BOX.node_at(0, j, k).unwrap());
            free.push(BOX.node_at(cx, j, k).unwrap());
        }
    }
    m.pin_all(&face).unwrap();
    // Every state carries the same loads (zero where unused), so that the work is the same
    // and only the numbers differ.
    let push = if state == 2 {
        -0.5 / free.len() as f32
    } else {
        0.0
    };
    m.set_force_all(&free, Vec3::new(push, 0.0, 0.0)).unwrap();
    if state == 1 {
        m.set_gravity(Vec3::new(0.0, -9.81, 0.0)).unwrap();
    }
    if state > 0 {
        let mut ie: Box<ImplicitEuler<{ BOX.node_count() }>> = Box::default();
        for _ in 0..2000 {
            m.step(&mut *ie, 1.0e-3).unwrap();
        }
    }
    m
}

/// Fastest time (us) of one step of `integ` from each state, over 31 rounds of 20 steps that
/// visit the states in turn: the minimum, because on a shared machine interference only ever
/// adds time, and interleaving because it drifts.
fn times(
    states: &[Box<Block>],
    integ: &mut dyn Integrator<{ BOX.node_count() }>,
    dt: f32,
) -> Vec<f64> {
    let mut best = vec![f64::MAX; states.len()];
    for _ in 0..31 {
        for (m, b) in states.iter().zip(&mut best) {
            let mut w = Box::new((**m).clone());
            let start = Instant::now();
            for _ in 0..20 {
                w.step(&mut *integ, dt).unwrap();
            }
            *b = b.min(start.elapsed().as_secs_f64() * 1e6 / 20.0);
        }
    }
    best
}

/// Times implicit Euler and position Verlet on a liver block at rest, sagging and crushed, with IEEE subnormals and with flush-to-zero.
#[derive(clap::Parser)]
struct Args {}

fn main() {
    let Args {} = springmesh_host_tests::parse_args();
    let states = [block(0), block(1), block(2)];
    let settings = NewtonSettings {
        newton_iterations: 2,
        cg_iterations: 20,
        ..NewtonSettings::DEFAULT
    };
    for ftz in [false, true] {
        if ftz {
            springmesh_host_tests::flush_subnormals_to_zero();
        }
        let label = if ftz {
            "flush-to-zero"
        } else {
            "IEEE subnormals"
        };
        let mut ie: Box<ImplicitEuler<{ BOX.node_count() }>> =
            Box::new(ImplicitEuler::with_settings(settings).unwrap());
        let ie_t = times(&states, &mut *ie, 1.0e-3);
        let pv_t = times(&states, &mut PositionVerlet, 1.0e-4);
        for (name, t) in [("implicit_euler 2x20", &ie_t), ("position_verlet", &pv_t)] {
            let (lo, hi) = t
                .iter()
                .fold((f64::MAX, 0.0f64), |(a, b), x| (a.min(*x), b.max(*x)));
            println!(
                "{label:>15}: {name:<19} at rest {:8.1} us, gravity {:8.1} us, crushed {:8.1} us: largest / smallest {:.3}",
                t[0], t[1], t[2], hi / lo
            );
        }
    }
}

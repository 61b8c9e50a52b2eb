//! The liver lattice the refined-length and fixed-point tests press: 6 x 3 x 3 cells of 1 cm
//! liver standing on their pinned z = 0 face under gravity, and the probe settings they press
//! it with.

use springmesh::mesh::{Split, TetBox};
use springmesh::{Material, Model, ProbeSettings, Vec3};

/// The lattice of `split`, built and pinned, and its box (for node indices).
pub fn lattice<const N: usize, const S: usize, const T: usize>(
    split: Split,
) -> (Box<Model<N, S, T>>, TetBox) {
    let b = TetBox::new([6, 3, 3], 0.01, split);
    let mut m: Box<Model<N, S, T>> = Box::new(Model::new());
    b.build(&Material::LIVER, &mut *m.edit()).unwrap();
    for i in 0..=b.cells[0] {
        for j in 0..=b.cells[1] {
            m.pin(b.node_at(i, j, 0).unwrap()).unwrap();
        }
    }
    m.set_gravity(Vec3::new(0.0, 0.0, -9.81)).unwrap();
    (m, b)
}

/// A probe at half the stiffest coupling stable at `dt` (s) on `m`, 0.01 N s/m of damping,
/// 5 N at most and a slew limit (100 N/s) that the tests' presses never reach.
pub fn probe_settings<const N: usize, const S: usize, const T: usize>(
    m: &mut Model<N, S, T>,
    dt: f32,
) -> ProbeSettings {
    ProbeSettings {
        stiffness: 0.5 * m.max_coupling_stiffness(dt, 0.01),
        damping: 0.01,
        max_force: 5.0,
        max_slew: 100.0,
        dt,
        device_dt: dt,
    }
}

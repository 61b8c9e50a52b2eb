//! The static stretch that measures a mesh's apparent Young's modulus and Poisson's ratio: a
//! bar with one end pinned and the other pulled by a uniform traction, solved by the
//! independent f64 linear solve ([`static_solve`](crate::static_solve)); the axial strain
//! fitted over the middle third and the lateral strain at the middle section, away from the
//! clamp's hold on the width ([`fit`]).

use springmesh::mesh::{Split, TetBox};
use springmesh::{Material, Model, Vec3};

/// The bar: 16 x 4 x 4 cells of 1 cm.
pub const BAR: [u16; 3] = [16, 4, 4];
/// Cell side (m).
pub const CELL: f32 = 0.01;
/// Nodes, springs and tetrahedra the bar's model holds.
pub const N: usize = 17 * 5 * 5;
/// Springs the model holds.
pub const S: usize = 4000;
/// Tetrahedra the model holds.
pub const T: usize = 6 * 16 * 4 * 4;
/// The traction on the pulled end, as a fraction of E: small, the linear range.
pub const TRACTION: f32 = 2.0e-3;

/// What a stretch measured.
#[derive(Clone, Copy, Debug)]
pub struct Apparent {
    /// Young's modulus (Pa): traction over the axial strain.
    pub youngs_modulus: f64,
    /// Poisson's ratio (1): minus the mean lateral strain over the axial strain.
    pub poissons_ratio: f64,
    /// The relative change of volume over the axial strain, at the middle section:
    /// `1 - 2 nu` for a homogeneous bar.
    pub volume_ratio: f64,
}

/// The bar of `split` built from `material`, its x = 0 face pinned and its far face pulled
/// along +x by `TRACTION E`, spread over the face's nodes by their share of its area.
pub fn bar(split: Split, material: &Material) -> (Box<Model<N, S, T>>, TetBox) {
    let b = TetBox::new(BAR, CELL, split);
    let mut m: Box<Model<N, S, T>> = Box::new(Model::new());
    b.build(material, &mut *m.edit()).unwrap();
    let [cx, cy, cz] = b.cells;
    for j in 0..=cy {
        for k in 0..=cz {
            m.pin(b.node_at(0, j, k).unwrap()).unwrap();
            let share = |i: u16, last: u16| if i == 0 || i == last { 0.5 } else { 1.0 };
            let f = TRACTION * material.youngs_modulus * CELL * CELL * share(j, cy) * share(k, cz);
            m.set_force(b.node_at(cx, j, k).unwrap(), Vec3::new(f, 0.0, 0.0))
                .unwrap();
        }
    }
    (m, b)
}

/// The apparent E and nu of a bar of `length` (m) along x, its rest positions `rest`, from
/// displacements `u` (m) under a traction of `TRACTION E`: least-squares fits of a linear
/// displacement field, `u_x` over the nodes of the middle third for the axial strain and
/// `u_y`, `u_z` over those within an eighth of the length of the middle section for the
/// lateral ones; only nodes at least `inset` (m) inside the lateral faces count for the
/// latter (the faces' layer of cells is a boundary layer). For any mesh, irregular ones too.
#[allow(clippy::needless_range_loop)] // Dense elimination reads best by index.
pub fn fit(
    rest: &[Vec3],
    u: &[[f64; 3]],
    length: f64,
    width: [f64; 2],
    inset: f64,
    youngs_modulus: f32,
) -> Apparent {
    let slope = |axis: usize, along: usize, keep: &dyn Fn(Vec3) -> bool| -> f64 {
        // Normal equations of u_axis = c0 + c1 x + c2 y + c3 z.
        let mut a = [[0.0f64; 4]; 4];
        let mut b = [0.0f64; 4];
        for (p, ui) in rest.iter().zip(u) {
            if !keep(*p) {
                continue;
            }
            let r = [1.0, p.x as f64, p.y as f64, p.z as f64];
            for i in 0..4 {
                for j in 0..4 {
                    a[i][j] += r[i] * r[j];
                }
                b[i] += r[i] * ui[axis];
            }
        }
        // Gaussian elimination.
        for c in 0..4 {
            for r in c + 1..4 {
                let f = a[r][c] / a[c][c];
                for k in c..4 {
                    a[r][k] -= f * a[c][k];
                }
                b[r] -= f * b[c];
            }
        }
        let mut x = [0.0f64; 4];
        for c in (0..4).rev() {
            let mut v = b[c];
            for k in c + 1..4 {
                v -= a[c][k] * x[k];
            }
            x[c] = v / a[c][c];
        }
        x[along + 1]
    };
    let axial = slope(0, 0, &|p| {
        let x = p.x as f64;
        x >= length / 3.0 - 1e-6 && x <= 2.0 * length / 3.0 + 1e-6
    });
    let section = |p: Vec3| {
        let (x, y, z) = (p.x as f64, p.y as f64, p.z as f64);
        (x - length / 2.0).abs() <= length / 8.0 + 1e-6
            && y >= inset - 1e-6
            && y <= width[0] - inset + 1e-6
            && z >= inset - 1e-6
            && z <= width[1] - inset + 1e-6
    };
    let (ey, ez) = (slope(1, 1, &section), slope(2, 2, &section));
    Apparent {
        youngs_modulus: TRACTION as f64 * youngs_modulus as f64 / axial,
        poissons_ratio: -(ey + ez) / (2.0 * axial),
        volume_ratio: (axial + ey + ez) / axial,
    }
}

/// The apparent E and nu of a bar of `length` (m) along x from the displacements `u` (m) of its
/// nodes under a traction of `TRACTION E`, read from its tetrahedra: each one's strain (its
/// displacements are linear inside it), averaged by volume over those whose centroids lie in
/// the middle third for the axial strain and within an eighth of the length of the middle
/// section for the lateral ones. The mean strain over a region, where [`fit`] weighs every node
/// alike: on an irregular mesh most nodes lie on the surface (three in four on TetGen's bar)
/// and the two differ.
pub fn mean_strain(
    rest: &[Vec3],
    tetrahedra: &[[u16; 4]],
    u: &[[f64; 3]],
    length: f64,
    youngs_modulus: f32,
) -> Apparent {
    let mut axial = (0.0f64, 0.0f64);
    let mut lateral = (0.0f64, 0.0f64, 0.0f64);
    for t in tetrahedra {
        let x = t.map(|i| {
            let p = rest[i as usize];
            [p.x as f64, p.y as f64, p.z as f64]
        });
        let (g, volume) = gradient(x, t.map(|i| u[i as usize]));
        let cx = (x[0][0] + x[1][0] + x[2][0] + x[3][0]) / 4.0;
        if (length / 3.0..=2.0 * length / 3.0).contains(&cx) {
            axial.0 += volume * g[0][0];
            axial.1 += volume;
        }
        if (cx - length / 2.0).abs() <= length / 8.0 {
            lateral.0 += volume * g[1][1];
            lateral.1 += volume * g[2][2];
            lateral.2 += volume;
        }
    }
    let axial = axial.0 / axial.1;
    let (ey, ez) = (lateral.0 / lateral.2, lateral.1 / lateral.2);
    Apparent {
        youngs_modulus: TRACTION as f64 * youngs_modulus as f64 / axial,
        poissons_ratio: -(ey + ez) / (2.0 * axial),
        volume_ratio: (axial + ey + ez) / axial,
    }
}

/// The displacement gradient `G[c][a] = du_c / dx_a` inside a tetrahedron with corners `x` (m)
/// and corner displacements `u` (m), where the displacement is linear, and its volume (m^3).
pub fn gradient(x: [[f64; 3]; 4], u: [[f64; 3]; 4]) -> ([[f64; 3]; 3], f64) {
    let d = [1, 2, 3].map(|a| [0, 1, 2].map(|c| x[a][c] - x[0][c]));
    let du = [1, 2, 3].map(|a| [0, 1, 2].map(|c| u[a][c] - u[0][c]));
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    // The rows of D are the edges d_a, and D G^T = [du]: each column of G^T by Cramer's rule.
    let v6 = det(d);
    let g = [0, 1, 2].map(|c| {
        [0, 1, 2].map(|along| {
            let mut m = d;
            for a in 0..3 {
                m[a][along] = du[a][c];
            }
            det(m) / v6
        })
    });
    (g, v6.abs() / 6.0)
}

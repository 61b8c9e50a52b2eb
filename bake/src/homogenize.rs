//! Calibration of an irregular mesh's springs and volume terms, at bake time, in two stages.
//!
//! 1. **Each tetrahedron** is fitted on its own: the six springs on its edges and its volume
//!    term are chosen, by linear least squares, so that the energy they store under a uniform
//!    strain is the isotropic material's ([`fit_tetrahedron`]). A spring's stiffness is then the
//!    sum of its tetrahedra's shares. Lloyd's rule, which the builders use, gives each spring a
//!    stiffness from the tetrahedra around it whatever its direction, and on a TetGen mesh that
//!    makes the springs' elastic tensor anisotropic (the sample lobe reads 0.90 E along x and
//!    1.13 E along z with them); the fit makes every tetrahedron isotropic in the mean.
//! 2. **The whole mesh** is then measured relaxed: in an irregular mesh the nodes are not
//!    centres of symmetry, so a uniform strain is not an equilibrium of the springs, the nodes
//!    relax, and the affine energy of stage 1 overestimates the stiffness.
//!    The mesh's compliance is measured as a free body: its surface loaded by each of the six
//!    unit stresses, solved by conjugate gradients in f64, and the mean strain read from the
//!    surface displacements, `eps = sum sym(u n^T) A / V` (homogenization under tractions).
//!    Two factors follow, as in the core's affine calibration: one on every volume term, found
//!    for nu by a root find, then one on everything for E.
//!
//! `cargo test --release -p springmesh-host-tests --test volume tetgen -- --nocapture` checks
//! the result by a static stretch of a TetGen bar.

// Dense 3 x 3 and 6 x 6 algebra reads best by index.
#![allow(clippy::needless_range_loop)]

use crate::stiffness::Stiffness;
use springmesh::{Damping, Material, Model};

/// The mesh's surface triangles: their nodes and area vectors (outward normal times area).
fn faces<const N: usize, const S: usize, const T: usize>(
    m: &Model<N, S, T>,
) -> Vec<([usize; 3], [f64; 3])> {
    let rest = m.rest_positions();
    let p = |i: u16| {
        let v = rest[i as usize];
        [v.x as f64, v.y as f64, v.z as f64]
    };
    let mut count = std::collections::HashMap::<[u16; 3], (u32, [u16; 3], u16)>::new();
    for t in m.tetrahedra() {
        let n = t.nodes();
        for skip in 0..4 {
            let f: Vec<u16> = (0..4).filter(|&k| k != skip).map(|k| n[k]).collect();
            let mut key = [f[0], f[1], f[2]];
            key.sort_unstable();
            let e = count.entry(key).or_insert((0, [f[0], f[1], f[2]], n[skip]));
            e.0 += 1;
        }
    }
    // In the key's order: a bake gives the same tables every run.
    let mut once: Vec<_> = count.into_iter().filter(|(_, (c, _, _))| *c == 1).collect();
    once.sort_unstable_by_key(|(key, _)| *key);
    once.into_iter()
        .map(|(_, face)| face)
        .map(|(_, f, opposite)| {
            let (a, b, c, o) = (p(f[0]), p(f[1]), p(f[2]), p(opposite));
            let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
            let mut n = [
                0.5 * (u[1] * v[2] - u[2] * v[1]),
                0.5 * (u[2] * v[0] - u[0] * v[2]),
                0.5 * (u[0] * v[1] - u[1] * v[0]),
            ];
            // Outward: away from the tetrahedron's fourth corner.
            let w = [o[0] - a[0], o[1] - a[1], o[2] - a[2]];
            if n[0] * w[0] + n[1] * w[1] + n[2] * w[2] > 0.0 {
                n = n.map(|x| -x);
            }
            (f.map(|i| i as usize), n)
        })
        .collect()
}

/// The displacements (m) of the free mesh, its volume terms times `factor`, under the uniform
/// stress `sigma` (Pa) on its surface (`sigma n` over each triangle, in thirds to its
/// corners): the load is balanced, so conjugate gradients find a solution up to a rigid motion.
fn loaded(
    k: &Stiffness,
    factor: f64,
    faces: &[([usize; 3], [f64; 3])],
    sigma: [[f64; 3]; 3],
) -> Vec<[f64; 3]> {
    let mut r = vec![[0.0f64; 3]; k.n];
    for (f, n) in faces {
        let t = [0, 1, 2].map(|a| (0..3).map(|b| sigma[a][b] * n[b]).sum::<f64>() / 3.0);
        for &v in f {
            for a in 0..3 {
                r[v][a] += t[a];
            }
        }
    }
    let dot = |a: &[[f64; 3]], b: &[[f64; 3]]| -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| x[0] * y[0] + x[1] * y[1] + x[2] * y[2])
            .sum()
    };
    let mut u = vec![[0.0f64; 3]; k.n];
    let mut p = r.clone();
    let mut rr = dot(&r, &r);
    let r0 = rr.sqrt().max(1e-300);
    for _ in 0..20 * 3 * k.n {
        if rr.sqrt() <= 1e-9 * r0 {
            break;
        }
        let ap = k.apply(factor, &p);
        let alpha = rr / dot(&p, &ap);
        for i in 0..k.n {
            for a in 0..3 {
                u[i][a] += alpha * p[i][a];
                r[i][a] -= alpha * ap[i][a];
            }
        }
        let rr_new = dot(&r, &r);
        for i in 0..k.n {
            for a in 0..3 {
                p[i][a] = r[i][a] + rr_new / rr * p[i][a];
            }
        }
        rr = rr_new;
    }
    u
}

/// The compliance (Voigt, 1/Pa) of the free mesh with its volume terms times `factor`: the
/// mesh [`loaded`] by each unit stress, and the mean strain read from the surface,
/// `eps = sum sym(u n^T) A / V`.
fn compliance(
    k: &Stiffness,
    factor: f64,
    faces: &[([usize; 3], [f64; 3])],
    volume: f64,
) -> [[f64; 6]; 6] {
    let mut out = [[0.0; 6]; 6];
    for col in 0..6 {
        let mut sigma = [[0.0f64; 3]; 3];
        match col {
            0..=2 => sigma[col][col] = 1.0,
            3 => (sigma[1][2], sigma[2][1]) = (1.0, 1.0),
            4 => (sigma[0][2], sigma[2][0]) = (1.0, 1.0),
            _ => (sigma[0][1], sigma[1][0]) = (1.0, 1.0),
        }
        let u = loaded(k, factor, faces, sigma);
        let mut eps = [[0.0f64; 3]; 3];
        for (f, n) in faces {
            let ubar = [0, 1, 2].map(|a| f.iter().map(|&v| u[v][a]).sum::<f64>() / 3.0);
            for a in 0..3 {
                for b in 0..3 {
                    eps[a][b] += 0.5 * (ubar[a] * n[b] + ubar[b] * n[a]) / volume;
                }
            }
        }
        let voigt = [
            eps[0][0],
            eps[1][1],
            eps[2][2],
            2.0 * eps[1][2],
            2.0 * eps[0][2],
            2.0 * eps[0][1],
        ];
        for (row, v) in voigt.iter().enumerate() {
            out[row][col] = *v;
        }
    }
    out
}

/// Young's modulus and Poisson's ratio from the compliance `s`, pulled along each axis and
/// averaged.
fn from_compliance(s: &[[f64; 6]; 6]) -> (f64, f64) {
    let (mut e, mut nu) = (0.0, 0.0);
    for axis in 0..3 {
        let saa = s[axis][axis];
        e += 1.0 / saa / 3.0;
        let others: f64 = (0..3).filter(|&b| b != axis).map(|b| s[b][axis]).sum();
        nu += -others / (2.0 * saa) / 3.0;
    }
    (e, nu)
}

/// The stiffness shares of a tetrahedron with corners `x` (m): its six edges' springs (N/m,
/// in the order 01, 02, 03, 12, 13, 23) and its volume term (Pa), for Lame's `lambda` and
/// `mu` (Pa).
///
/// Under a uniform strain `eps` a spring along unit `n` of length `l` stores
/// `k l^2 (m . eps)^2 / 2` and a volume term `k_v V (tr eps)^2 / 2`, with `m` the Mandel vector
/// of `n n^T` (`|m| = 1`); the material stores `V eps . C eps / 2`, `C = lambda u u^T + 2 mu I`
/// (`u` the Mandel identity). The seven stiffnesses minimize the Frobenius distance between
/// `sum k l^2 m m^T + k_v V u u^T` and `V C`, whose normal equations need only dot products:
/// `<a a^T, b b^T> = (a . b)^2` and `m_e . m_f = (n_e . n_f)^2`. `lambda u u^T` is a volume
/// term exactly, so the springs depend on `mu` alone. A negative volume stiffness is refitted
/// without the term.
pub fn fit_tetrahedron(x: [[f64; 3]; 4], lambda: f64, mu: f64) -> ([f64; 6], f64) {
    const EDGES: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
    let sub = |a: [f64; 3], b: [f64; 3]| [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let (e1, e2, e3) = (sub(x[0], x[1]), sub(x[0], x[2]), sub(x[0], x[3]));
    let cross = [
        e2[1] * e3[2] - e2[2] * e3[1],
        e2[2] * e3[0] - e2[0] * e3[2],
        e2[0] * e3[1] - e2[1] * e3[0],
    ];
    let v = dot(e1, cross).abs() / 6.0;
    let d = EDGES.map(|(a, b)| sub(x[a], x[b]));
    let l2 = d.map(|d| dot(d, d));
    let mut g = [[0.0f64; 7]; 7];
    let mut h = [0.0f64; 7];
    for a in 0..6 {
        for b in 0..6 {
            let c = dot(d[a], d[b]) / (l2[a] * l2[b]).sqrt();
            g[a][b] = l2[a] * l2[b] * c.powi(4);
        }
        // m . u = |n|^2 = 1, m . m = 1.
        g[a][6] = l2[a] * v;
        g[6][a] = l2[a] * v;
        h[a] = l2[a] * v * (lambda + 2.0 * mu);
    }
    // u . u = 3; <u u^T, C> = 9 lambda + 6 mu.
    g[6][6] = 9.0 * v * v;
    h[6] = v * v * (9.0 * lambda + 6.0 * mu);
    let with_volume = solve(g, h, 7);
    if with_volume[6] >= 0.0 {
        let mut k = [0.0; 6];
        k.copy_from_slice(&with_volume[..6]);
        return (k, with_volume[6]);
    }
    let without = solve(g, h, 6);
    let mut k = [0.0; 6];
    k.copy_from_slice(&without[..6]);
    (k, 0.0)
}

/// The first `n` unknowns of `g x = h` (Gaussian elimination; `g` symmetric positive
/// definite for a non-degenerate tetrahedron).
fn solve(mut g: [[f64; 7]; 7], mut h: [f64; 7], n: usize) -> [f64; 7] {
    for c in 0..n {
        for r in c + 1..n {
            let f = g[r][c] / g[c][c];
            for k in c..n {
                g[r][k] -= f * g[c][k];
            }
            h[r] -= f * h[c];
        }
    }
    let mut x = [0.0f64; 7];
    for c in (0..n).rev() {
        let mut v = h[c];
        for k in c + 1..n {
            v -= g[c][k] * x[k];
        }
        x[c] = v / g[c][c];
    }
    x
}

/// Sets `m`'s springs and volume terms so that its relaxed elastic tensor has `material`'s E
/// and nu; `m` built from `material` with springs alone. Returns the two factors of stage 2:
/// the volume terms' (on stage 1's stiffnesses) and the overall scale.
///
/// A spring whose tetrahedra's shares sum to less than a thousandth of the mean (a sliver's
/// fit can be negative) keeps that floor: a spring's stiffness must be positive.
/// `OutOfRange(PoissonsRatio)` when the relaxed mesh without volume terms already has a
/// higher nu than the material's.
pub fn calibrate<const N: usize, const S: usize, const T: usize>(
    m: &mut Model<N, S, T>,
    material: &Material,
) -> Result<(f64, f64), springmesh::Error> {
    let (e, nu) = (
        material.youngs_modulus as f64,
        material.poissons_ratio as f64,
    );
    let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let mu = e / (2.0 * (1.0 + nu));
    let rest = m.rest_positions().to_vec();
    let p = |i: u16| {
        let v = rest[i as usize];
        [v.x as f64, v.y as f64, v.z as f64]
    };
    let index: std::collections::HashMap<(u16, u16), usize> = m
        .springs()
        .iter()
        .enumerate()
        .map(|(s, sp)| ((sp.i().min(sp.j()), sp.i().max(sp.j())), s))
        .collect();
    let mut springs = vec![0.0f64; m.springs().len()];
    let mut volume_terms = Vec::with_capacity(m.tetrahedra().len());
    for t in m.tetrahedra() {
        let n = t.nodes();
        let (k, k_v) = fit_tetrahedron(n.map(p), lambda, mu);
        for (q, (a, b)) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]
            .into_iter()
            .enumerate()
        {
            let (i, j) = (n[a].min(n[b]), n[a].max(n[b]));
            springs[index[&(i, j)]] += k[q];
        }
        volume_terms.push(k_v);
    }
    let floor = 1.0e-3 * springs.iter().sum::<f64>() / springs.len() as f64;
    let fitted: Vec<f64> = springs.iter().map(|k| k.max(floor)).collect();
    let lloyd: Vec<f64> = m.springs().iter().map(|s| s.stiffness() as f64).collect();
    let blend = |w: f64| -> Vec<f64> {
        lloyd
            .iter()
            .zip(&fitted)
            .map(|(l, f)| l + w * (f - l))
            .collect()
    };
    let set = |m: &mut Model<N, S, T>,
               springs: &[f64],
               scale: f64,
               volume: f64|
     -> Result<(), springmesh::Error> {
        let masses = m.masses().to_vec();
        for (s, k) in springs.iter().enumerate() {
            let sp = m.springs()[s];
            let k = (scale * k) as f32;
            let c = material.damping_for(k, masses[sp.i() as usize], masses[sp.j() as usize]);
            m.set_spring(s, k, c)?;
        }
        let tau = match material.damping {
            Damping::StiffnessProportional { time } => time,
            Damping::Ratio { .. } => 0.0,
        };
        for (t, k_v) in volume_terms.iter().enumerate() {
            let k_v = (scale * volume * k_v) as f32;
            m.edit().set_volume_term(t, k_v, tau * k_v)?;
        }
        Ok(())
    };
    let surface = faces(m);
    let springs_alone = |m: &mut Model<N, S, T>, w: f64| -> Result<f64, springmesh::Error> {
        set(m, &blend(w), 1.0, 0.0)?;
        let k = Stiffness::new(m);
        Ok(from_compliance(&compliance(&k, 0.0, &surface, k.volume())).1)
    };
    // The fitted springs alone may already contract more than nu asks (a relaxed isotropic
    // network sits near 1/4): then they move back toward Lloyd's, whose anisotropy gives a
    // lower nu, only as far as nu needs (a fixed bisection on the blend).
    // `w` the blend, `nu0` its springs' nu alone.
    let (mut w, mut nu0) = (1.0, springs_alone(m, 1.0)?);
    if nu0 > nu {
        (w, nu0) = (0.0, springs_alone(m, 0.0)?);
        if nu0 > nu {
            return Err(springmesh::Error::OutOfRange(
                springmesh::Param::PoissonsRatio,
            ));
        }
        let mut hi = 1.0;
        for _ in 0..10 {
            let mid = 0.5 * (w + hi);
            let at = springs_alone(m, mid)?;
            if at > nu {
                hi = mid;
            } else {
                (w, nu0) = (mid, at);
            }
        }
    }
    let springs = blend(w);
    set(m, &springs, 1.0, 1.0)?;
    let k = Stiffness::new(m);
    let volume = k.volume();
    let measure = |factor: f64| from_compliance(&compliance(&k, factor, &surface, volume));
    // nu rises with the factor: a bracket by doubling, then the Illinois method on
    // nu(factor) - nu.
    let (mut lo, mut flo) = (0.0, nu0 - nu);
    let mut hi = 1.0;
    let mut fhi = measure(hi).1 - nu;
    while fhi < 0.0 {
        (lo, flo) = (hi, fhi);
        hi *= 2.0;
        fhi = measure(hi).1 - nu;
    }
    let mut side = 0;
    for _ in 0..12 {
        let mid = (lo * fhi - hi * flo) / (fhi - flo);
        let fm = measure(mid).1 - nu;
        if fm * fhi > 0.0 {
            (hi, fhi) = (mid, fm);
            if side == -1 {
                flo /= 2.0;
            }
            side = -1;
        } else {
            (lo, flo) = (mid, fm);
            if side == 1 {
                fhi /= 2.0;
            }
            side = 1;
        }
    }
    let factor = (lo * fhi - hi * flo) / (fhi - flo);
    let (e1, _) = measure(factor);
    let scale = e / e1;

    set(m, &springs, scale, factor)?;
    Ok((factor, scale))
}

/// How `m` answers a uniform uniaxial stress along each axis, free, read from its whole
/// body's mean strain: for each axis its Young's modulus (Pa) and the Poisson's ratios of the
/// next two axes. The calibration sets only their means over the axes; a homogeneous isotropic
/// body shows the same on each.
pub fn axes<const N: usize, const S: usize, const T: usize>(
    m: &Model<N, S, T>,
) -> [(f64, [f64; 2]); 3] {
    let k = Stiffness::new(m);
    let s = compliance(&k, 1.0, &faces(m), k.volume());
    [0, 1, 2].map(|axis| {
        let others = [(axis + 1) % 3, (axis + 2) % 3];
        (
            1.0 / s[axis][axis],
            others.map(|b| -s[b][axis] / s[axis][axis]),
        )
    })
}

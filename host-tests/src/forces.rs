//! Net forces in f64, the reference the refined and fixed-point tests hold the kernels to.

use springmesh::{Load, Mesh, Vec3};

/// The net forces (N) in f64 from the f32 positions `x` (m) and velocities `v` (m/s): the
/// springs in f64, the loads as the step reads them.
pub fn forces_f64(mesh: &Mesh<'_>, x: &[Vec3], v: &[Vec3], loads: &dyn Load) -> Vec<[f64; 3]> {
    let g = loads.gravity();
    let mut f: Vec<[f64; 3]> = mesh
        .masses()
        .iter()
        .map(|m| {
            [
                g.x as f64 * *m as f64,
                g.y as f64 * *m as f64,
                g.z as f64 * *m as f64,
            ]
        })
        .collect();
    loads.point_forces(&mut |i, p| {
        let t = &mut f[i as usize];
        t[0] += p.x as f64;
        t[1] += p.y as f64;
        t[2] += p.z as f64;
    });
    let c = |p: Vec3| [p.x as f64, p.y as f64, p.z as f64];
    for s in mesh.springs() {
        let (i, j) = (s.i() as usize, s.j() as usize);
        let (xi, xj, vi, vj) = (c(x[i]), c(x[j]), c(v[i]), c(v[j]));
        let d: Vec<f64> = (0..3).map(|k| xj[k] - xi[k]).collect();
        let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let n: Vec<f64> = d.iter().map(|e| e / l).collect();
        let wn: f64 = (0..3).map(|k| (vj[k] - vi[k]) * n[k]).sum();
        let mag = s.stiffness() as f64 * (l - s.rest_length() as f64) + s.damping() as f64 * wn;
        for k in 0..3 {
            f[i][k] += mag * n[k];
            f[j][k] -= mag * n[k];
        }
    }
    f
}

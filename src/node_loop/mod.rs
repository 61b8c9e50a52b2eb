//! The node loops of the explicit integrators: forces set to the nodes' weights, and the
//! kick and drift updates, each one pass over the nodes.
//!
//! Like the [spring loop](crate::spring_loop), two implementations of the same arithmetic, bit
//! for bit: `portable` Rust, and on hard-float ARM `arm`, Thumb-2 assembly whose loads and
//! stores move a `Vec3` in one `VLDM`/`VSTM` (LLVM issues three `VLDR`s): 7 instructions a
//! node for the weights, 27 for a kick and drift with the divergence sum, instead of about 42
//! together.

#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
mod arm;
#[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
mod portable;

#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
use arm as imp;
#[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
use portable as imp;

use crate::math::Vec3;

/// `f = g m` for every node: weights (N) from gravity `g` (m/s^2) and masses `m` (kg), over
/// the shortest of the slices.
#[inline]
pub(crate) fn weights(f: &mut [Vec3], m: &[f32], g: Vec3) {
    let n = f.len().min(m.len());
    imp::weights(&mut f[..n], &m[..n], g)
}

/// For every node, the kick `v += f (w a)` and then the drift `x += v b` (with
/// `KICK_FIRST`), or the drift with the old velocity and then the kick: positions `x` (m),
/// velocities `v` (m/s), forces `f` (N), inverse masses `w` (1/kg), `a` and `b` (s). Returns
/// the sum of `|x|^2 + |v|^2` (m^2 + m^2/s^2) of the new values, for the divergence check.
/// `FEWEST_CYCLES` (the refined steps) takes, on the chip, the loop that squares with `VMUL`
/// and `VADD` (6 instructions more a node, 6 cycles fewer) instead of `VMLA`.
#[inline]
pub(crate) fn update<const KICK_FIRST: bool, const FEWEST_CYCLES: bool>(
    x: &mut [Vec3],
    v: &mut [Vec3],
    f: &[Vec3],
    w: &[f32],
    a: f32,
    b: f32,
) -> f32 {
    let n = x.len().min(v.len()).min(f.len()).min(w.len());
    imp::update::<KICK_FIRST, FEWEST_CYCLES>(&mut x[..n], &mut v[..n], &f[..n], &w[..n], a, b)
}

/// The drift `x += v h` (m, m/s, s) and the weights `f = g m`, in one pass.
#[inline]
pub(crate) fn drift_weights(
    x: &mut [Vec3],
    v: &[Vec3],
    f: &mut [Vec3],
    m: &[f32],
    h: f32,
    g: Vec3,
) {
    let n = x.len().min(v.len()).min(f.len()).min(m.len());
    imp::drift_weights(&mut x[..n], &v[..n], &mut f[..n], &m[..n], h, g)
}

/// `out = d s` for every node: Stormer Verlet's velocities `d / dt` from its displacements.
#[inline]
pub(crate) fn scale(out: &mut [Vec3], d: &[Vec3], s: f32) {
    let n = out.len().min(d.len());
    imp::scale(&mut out[..n], &d[..n], s)
}

/// Stormer Verlet's update from the last displacements `d` (m) at step `dt` (s): the
/// acceleration `a = f w`, `d += a dt^2`, `x += d`, `v = d / dt + a dt / 2`. Returns the
/// divergence sum.
#[inline]
pub(crate) fn stormer(
    x: &mut [Vec3],
    v: &mut [Vec3],
    f: &[Vec3],
    w: &[f32],
    d: &mut [Vec3],
    dt: f32,
) -> f32 {
    let n = x.len().min(v.len()).min(f.len()).min(w.len()).min(d.len());
    imp::stormer(&mut x[..n], &mut v[..n], &f[..n], &w[..n], &mut d[..n], dt)
}

/// Stormer Verlet's first displacement, a step back from rest history: `d = v dt - a dt^2 / 2`
/// with `a = f w`, as `(v dt) + a (-dt^2 / 2)`.
#[inline]
pub(crate) fn step_back(d: &mut [Vec3], v: &[Vec3], f: &[Vec3], w: &[f32], dt: f32) {
    let n = d.len().min(v.len()).min(f.len()).min(w.len());
    imp::step_back(&mut d[..n], &v[..n], &f[..n], &w[..n], dt)
}

//! The spring-damper: Hooke's law along the spring plus an axial damper (the paper's §III), and
//! its Jacobian blocks for the implicit integrator (§III.1.3).

use crate::math::{sqrt, Vec3};

/// Below this length (m) a spring has no direction: the position-based constraints, the
/// probe and the stability bounds take its unit vector as zero instead of dividing by zero.
pub const MIN_LENGTH: f32 = 1.0e-12;

/// Added to a spring's length (m) before the force divides by it: `n = d / (l + LENGTH_FLOOR)`.
///
/// Below half an ulp of every length from `2^-40` m (9.1e-13 m) up, so there the sum rounds
/// back to `l` and `n` is `d / l` bit for bit; below, `|n| <= l / (l + 1e-20) < 1` fades to 0
/// with the length, so a collapsed spring exerts no force (and no NaN) without a compare and a
/// branch in the spring loop.
pub const LENGTH_FLOOR: f32 = 1.0e-20;

/// One spring-damper between nodes `i` and `j`. `repr(C)`: the Cortex-M spring loop reads
/// it as two `u16` and three `f32`, 16 bytes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Spring {
    pub(crate) i: u16,
    pub(crate) j: u16,
    /// Rest length (m).
    pub(crate) rest: f32,
    /// Stiffness (N/m).
    pub(crate) k: f32,
    /// Axial damping (N s/m).
    pub(crate) c: f32,
}

impl Spring {
    /// A spring from its fields, for tables baked ahead of time: `rest` (m), `stiffness`
    /// (N/m), `damping` (N s/m). Not checked here; [`BakedMesh::mesh`](crate::mesh::BakedMesh::mesh)
    /// checks every field before it lends the tables.
    pub const fn new(i: u16, j: u16, rest: f32, stiffness: f32, damping: f32) -> Self {
        Spring {
            i,
            j,
            rest,
            k: stiffness,
            c: damping,
        }
    }

    /// First node index.
    pub fn i(&self) -> u16 {
        self.i
    }
    /// Second node index.
    pub fn j(&self) -> u16 {
        self.j
    }
    /// Rest length (m).
    pub fn rest_length(&self) -> f32 {
        self.rest
    }
    /// Stiffness (N/m).
    pub fn stiffness(&self) -> f32 {
        self.k
    }
    /// Axial damping coefficient (N s/m).
    pub fn damping(&self) -> f32 {
        self.c
    }

    /// Force (N) on node `i` from this spring, given the separation `d = x_j - x_i` (m) and the
    /// relative velocity `w = v_j - v_i` (m/s); node `j` gets the negative.
    ///
    /// `F = [k (l - l0) + c (w . n)] n` with `l = |d|`, `n = d / (l + LENGTH_FLOOR)`: `d / l`
    /// for any length above 1e-12 m (see [`LENGTH_FLOOR`]). With `REPULSIVE` the spring is a
    /// penalty spring: it acts only while `l < l0`, damper included.
    #[inline(always)]
    pub fn force<const REPULSIVE: bool>(&self, d: Vec3, w: Vec3) -> Vec3 {
        let l = sqrt(d.length_squared());
        let inv_l = 1.0 / (l + LENGTH_FLOOR);
        let n = d * inv_l;
        let f = self.k * (l - self.rest) + self.c * w.dot(n);
        let active = !REPULSIVE || l < self.rest;
        n * if active { f } else { 0.0 }
    }

    /// [`force`](Self::force) with the length from the kept inverse length `r` (1/m), which
    /// it refines by fixed Newton steps and keeps ([`lengths`](crate::lengths)): `l = l^2 r`,
    /// `n = d r`. What the spring loop of [`Refined`](crate::integrate::Refined) computes.
    ///
    /// ```
    /// use springmesh::{Spring, Vec3};
    /// let s = Spring::new(0, 1, 0.01, 40.0, 0.0);
    /// let d = Vec3::new(0.011, 0.0, 0.0);
    /// // From 2% off, two Newton steps leave 3.4 (0.02)^4 = 5e-7 of the inverse length: the
    /// // force of this 10% stretch is then off by about ten times that.
    /// let mut r = 1.02 / 0.011;
    /// let f = s.force_refined::<false>(d, Vec3::ZERO, &mut r);
    /// let exact = s.force::<false>(d, Vec3::ZERO);
    /// assert!((f.x - exact.x).abs() <= 1e-5 * exact.x.abs());
    /// assert!((r * 0.011 - 1.0).abs() < 1e-6);
    /// ```
    #[inline(always)]
    pub fn force_refined<const REPULSIVE: bool>(&self, d: Vec3, w: Vec3, r: &mut f32) -> Vec3 {
        let l2 = d.length_squared();
        let inv_l = crate::lengths::refine(l2, *r);
        *r = inv_l;
        let l = l2 * inv_l;
        let n = d * inv_l;
        let f = self.k * (l - self.rest) + self.c * w.dot(n);
        let active = !REPULSIVE || l < self.rest;
        n * if active { f } else { 0.0 }
    }

    /// Potential energy (J) stored at separation `d` (m): `k (l - l0)^2 / 2`.
    pub fn energy(&self, d: Vec3) -> f32 {
        let s = d.length() - self.rest;
        0.5 * self.k * s * s
    }

    /// The product of the stiffness block `K = -dF_i/dx_j` with a vector `u` (m), and of the
    /// damping block `D = c n n^T` with `u`.
    ///
    /// `K = k [(1 - l0/l) I + (l0/l) n n^T]` with `(1 - l0/l)` clamped at 0: a compressed spring
    /// would make `K` indefinite, and conjugate gradients needs a positive definite system
    /// (§III.1.3). Returns `(K u, D u)`, each in N (for `u` in m).
    #[inline(always)]
    pub fn jacobian_products(&self, d: Vec3, u: Vec3) -> (Vec3, Vec3) {
        let l = sqrt(d.length_squared());
        let inv_l = if l > MIN_LENGTH { 1.0 / l } else { 0.0 };
        let n = d * inv_l;
        let ratio = self.rest * inv_l;
        let lateral = if ratio < 1.0 { 1.0 - ratio } else { 0.0 };
        let nu = n.dot(u);
        let ku = (u * lateral + n * (ratio * nu)) * self.k;
        // With l below MIN_LENGTH, n = 0 and ratio = 0: K = k I, still positive definite.
        (ku, n * (self.c * nu))
    }
}

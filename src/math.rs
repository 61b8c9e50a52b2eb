//! `Vec3` and the elementary-function backend.
//!
//! Everything is `f32`: Cortex-M4F and M33 have a single-precision FPU and no double one.
//!
//! The square root is the one elementary function in the step loop. Its backend is chosen at
//! build time, in this order:
//! 1. On hard-float ARM targets (`target_abi = "eabihf"`: an FPU is there), `VSQRT.F32` in a
//!    two-instruction naked function. IEEE 754 requires sqrt to be correctly rounded, so it
//!    returns the same bits as `libm::sqrtf` on the host (the golden-hash test shows it); it
//!    takes 14 cycles on an M4F against roughly 65 instructions of software square root.
//! 2. On x86 with SSE (every x86-64) and on AArch64, the instruction (`SQRTSS`, `FSQRT`) through
//!    `core::arch`, correctly rounded too. `libm::sqrtf` would give the same bits, but on x86-64
//!    it is inline assembly in the legacy SSE encoding, which costs 20x and more a step when
//!    the code around it is built with AVX (`-C target-cpu=native`); the intrinsic takes the
//!    encoding of the build.
//! 3. Otherwise, with the `libm` feature, `libm::sqrtf` (correctly rounded).
//! 4. Otherwise, with the `micromath` feature, micromath's bit-trick estimate (about 5% off)
//!    refined by three Newton steps `y = (y + x / y) / 2`. Each step squares the relative error
//!    (e' = e^2 / 2(1+e)), so 6e-2 becomes 1.7e-3, 1.5e-6 and then f32 round-off: the bound
//!    [`SQRT_REL_ERROR`] is checked over eight decades by `host-tests/tests/math.rs`.
//! 5. With neither feature, the same three Newton steps from the crate's own bit-trick estimate
//!    (`(bits >> 1) + 0x1fbd_1df5`, within 3.5%), to the same bound.
//!
//! The features are additive, as Cargo needs them to be: two dependents choosing differently
//! get one build with both, and the earlier backend in this list wins (`libm` over
//! `micromath`). The cube root, used once per tetrahedron at set-up, follows the same order.

use core::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// Bound on the relative error of [`sqrt`] for positive normal inputs, for every backend.
///
/// For `libm` and `VSQRT.F32` the result is correctly rounded (error <= 2^-24); the micromath
/// path reaches a few ulp.
pub const SQRT_REL_ERROR: f32 = 4.0e-7;

/// Square root of `x`; `NaN` for negative `x`. See the module doc for the backend.
#[inline(always)]
pub fn sqrt(x: f32) -> f32 {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    {
        vsqrt(x)
    }
    #[cfg(any(
        all(
            any(target_arch = "x86_64", target_arch = "x86"),
            target_feature = "sse"
        ),
        all(target_arch = "aarch64", target_feature = "neon")
    ))]
    {
        instruction_sqrt(x)
    }
    #[cfg(not(any(
        all(target_arch = "arm", target_abi = "eabihf"),
        all(
            any(target_arch = "x86_64", target_arch = "x86"),
            target_feature = "sse"
        ),
        all(target_arch = "aarch64", target_feature = "neon")
    )))]
    {
        software_sqrt(x)
    }
}

/// The square root where no instruction is reached: `libm`, else micromath's estimate or the
/// bit trick refined by Newton, within [`SQRT_REL_ERROR`]. Public so that its bound is
/// checked on any host, where [`sqrt`] is the instruction.
#[inline(always)]
pub fn software_sqrt(x: f32) -> f32 {
    #[cfg(feature = "libm")]
    {
        libm::sqrtf(x)
    }
    #[cfg(all(not(feature = "libm"), feature = "micromath"))]
    {
        newton_sqrt(x, micromath::F32(x).sqrt().0)
    }
    #[cfg(not(any(feature = "libm", feature = "micromath")))]
    {
        newton_sqrt(
            x,
            f32::from_bits((x.to_bits() >> 1).wrapping_add(0x1fbd_1df5)),
        )
    }
}

/// `SQRTSS` (x86 with SSE) or `FSQRT` (AArch64 with NEON), correctly rounded.
#[cfg(any(
    all(
        any(target_arch = "x86_64", target_arch = "x86"),
        target_feature = "sse"
    ),
    all(target_arch = "aarch64", target_feature = "neon")
))]
#[inline(always)]
#[allow(unsafe_code)]
fn instruction_sqrt(x: f32) -> f32 {
    #[cfg(target_arch = "x86")]
    use core::arch::x86::{_mm_cvtss_f32, _mm_set_ss, _mm_sqrt_ss};
    #[cfg(target_arch = "x86_64")]
    use core::arch::x86_64::{_mm_cvtss_f32, _mm_set_ss, _mm_sqrt_ss};
    #[cfg(any(target_arch = "x86_64", target_arch = "x86"))]
    // SAFETY: the intrinsics need SSE, which this build has (this function is compiled
    // only with `target_feature = "sse"`); they touch no memory.
    unsafe {
        _mm_cvtss_f32(_mm_sqrt_ss(_mm_set_ss(x)))
    }
    #[cfg(target_arch = "aarch64")]
    // SAFETY: the intrinsics need NEON, which this build has (this function is compiled
    // only with `target_feature = "neon"`); they touch no memory.
    unsafe {
        use core::arch::aarch64::{vdup_n_f32, vget_lane_f32, vsqrt_f32};
        vget_lane_f32::<0>(vsqrt_f32(vdup_n_f32(x)))
    }
}

/// Three Newton steps for `sqrt(x)` from the estimate `y`: a fixed amount of work. Zero and
/// infinity are returned as they are (Newton would turn them into NaN), negative `x` and NaN
/// give NaN.
#[cfg(not(feature = "libm"))]
#[inline(always)]
fn newton_sqrt(x: f32, y: f32) -> f32 {
    if x == 0.0 || x == f32::INFINITY {
        return x;
    }
    if x.is_nan() || x < 0.0 {
        return f32::NAN;
    }
    let y = 0.5 * (y + x / y);
    let y = 0.5 * (y + x / y);
    0.5 * (y + x / y)
}

/// `VSQRT.F32` on hard-float ARM. A naked function because stable Rust exposes no ARM FPU
/// target feature, so `asm!` may not name an `sreg` operand; the hard-float ABI passes `x` and
/// the result in `s0`, which is all the two instructions need (`.fpu` tells the assembler,
/// which is not told of the FPU either, that VSQRT exists). Costs a call and a return
/// beside the 14-cycle VSQRT, against about 65 instructions of software root.
#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
// The crate's one exception to `deny(unsafe_code)`: the attribute is `unsafe` because the
// body is the whole function. Justified beside the asm.
#[allow(unsafe_code)]
#[unsafe(naked)]
extern "C" fn vsqrt(x: f32) -> f32 {
    // SAFETY: AAPCS-VFP passes `x` in s0 and returns s0; VSQRT.F32 touches nothing else, and
    // every hard-float ARM target (Cortex-M4F, M7, M33, Cortex-R and -A) has it.
    core::arch::naked_asm!(".fpu fpv4-sp-d16", "vsqrt.f32 s0, s0", "bx lr")
}

/// Bound (rad) on the error of [`atan2`] for finite inputs, checked against the host's `f64`
/// one over every direction by `host-tests/tests/math.rs` (its worst there is 2e-6): the
/// polynomial's own error and f32 round-off.
pub const ATAN2_ERROR: f32 = 4.0e-6;

/// The angle (rad, -pi to pi) of the point `(x, y)`, to within [`ATAN2_ERROR`], by the same
/// arithmetic on every backend: an odd polynomial of degree 11 on `[0, 1]`, reflected into the
/// octant. 0 at the origin; NaN for a NaN input. For the proxy's winding number, which sums
/// one a boundary triangle and needs a tenth of a turn in all.
///
/// ```
/// use springmesh::math::{atan2, ATAN2_ERROR};
/// let a = atan2(1.0, -1.0);
/// assert!((a - 3.0 * core::f32::consts::FRAC_PI_4).abs() <= ATAN2_ERROR);
/// assert_eq!(atan2(0.0, 0.0), 0.0);
/// ```
pub fn atan2(y: f32, x: f32) -> f32 {
    use core::f32::consts::{FRAC_PI_2, PI};
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ax > ay { (ay, ax) } else { (ax, ay) };
    if hi == 0.0 {
        return 0.0;
    }
    let z = lo / hi;
    let z2 = z * z;
    let poly = -0.011_721_2f32;
    let poly = poly * z2 + 0.052_653_32;
    let poly = poly * z2 - 0.116_432_87;
    let poly = poly * z2 + 0.193_543_46;
    let poly = poly * z2 - 0.332_623_47;
    let poly = poly * z2 + 0.999_977_26;
    let mut a = z * poly;
    if ay > ax {
        a = FRAC_PI_2 - a;
    }
    if x < 0.0 {
        a = PI - a;
    }
    if y.is_sign_negative() {
        -a
    } else {
        a
    }
}

/// Cube root of `x`, used once per tetrahedron when a material sets a mesh up, never per step.
pub fn cbrt(x: f32) -> f32 {
    #[cfg(feature = "libm")]
    {
        libm::cbrtf(x)
    }
    #[cfg(all(not(feature = "libm"), feature = "micromath"))]
    {
        newton_cbrt(x, micromath::F32(x).powf(micromath::F32(1.0 / 3.0)).0)
    }
    #[cfg(not(any(feature = "libm", feature = "micromath")))]
    {
        // Kahan's bit trick for a positive x, within about 3%.
        let estimate = f32::from_bits((x.abs().to_bits() / 3).wrapping_add(709_921_077));
        newton_cbrt(x.abs(), estimate).copysign(x)
    }
}

/// Newton on `y^3 = x` from the estimate `y`, four fixed steps; converges quadratically like
/// the square root. Zero, infinity and NaN come back as they are.
#[cfg(not(feature = "libm"))]
fn newton_cbrt(x: f32, mut y: f32) -> f32 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    for _ in 0..4 {
        y -= (y * y * y - x) / (3.0 * y * y);
    }
    y
}

/// A 3-vector of `f32`. Its unit is the unit of what it holds (m, m/s, N).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[repr(C)]
pub struct Vec3 {
    /// First component.
    pub x: f32,
    /// Second component.
    pub y: f32,
    /// Third component.
    pub z: f32,
}

impl Vec3 {
    /// The zero vector.
    pub const ZERO: Vec3 = Vec3::new(0.0, 0.0, 0.0);

    /// A vector from its components.
    ///
    /// ```
    /// use springmesh::Vec3;
    /// let v = Vec3::new(3.0, 4.0, 0.0);
    /// assert_eq!(v.length(), 5.0);
    /// ```
    pub const fn new(x: f32, y: f32, z: f32) -> Self {
        Vec3 { x, y, z }
    }

    /// Dot product.
    #[inline(always)]
    pub fn dot(self, o: Vec3) -> f32 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Cross product.
    #[inline(always)]
    pub fn cross(self, o: Vec3) -> Vec3 {
        Vec3::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }

    /// Squared length.
    #[inline(always)]
    pub fn length_squared(self) -> f32 {
        self.dot(self)
    }

    /// Euclidean length.
    #[inline(always)]
    pub fn length(self) -> f32 {
        sqrt(self.length_squared())
    }

    /// True when every component is finite and so is the squared length, which also catches
    /// magnitudes beyond about 1.8e19 that would overflow the next force evaluation.
    #[inline(always)]
    pub fn is_finite(self) -> bool {
        self.length_squared().is_finite()
    }

    /// Component-wise multiply-add `self + a * s`.
    #[inline(always)]
    pub fn mul_add(self, a: Vec3, s: f32) -> Vec3 {
        Vec3::new(self.x + a.x * s, self.y + a.y * s, self.z + a.z * s)
    }
}

impl From<[f32; 3]> for Vec3 {
    fn from(a: [f32; 3]) -> Self {
        Vec3::new(a[0], a[1], a[2])
    }
}

impl From<Vec3> for [f32; 3] {
    fn from(v: Vec3) -> Self {
        [v.x, v.y, v.z]
    }
}

impl Add for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn add(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl Sub for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn sub(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl Mul<f32> for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn mul(self, s: f32) -> Vec3 {
        Vec3::new(self.x * s, self.y * s, self.z * s)
    }
}

impl Neg for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn neg(self) -> Vec3 {
        Vec3::new(-self.x, -self.y, -self.z)
    }
}

impl AddAssign for Vec3 {
    #[inline(always)]
    fn add_assign(&mut self, o: Vec3) {
        *self = *self + o;
    }
}

impl SubAssign for Vec3 {
    #[inline(always)]
    fn sub_assign(&mut self, o: Vec3) {
        *self = *self - o;
    }
}

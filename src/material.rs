//! Tissue materials: masses, stiffnesses and damping from density and Young's modulus
//! (the paper's §III.1.1).

use crate::error::{non_negative, positive, Error, Param};

/// Lloyd, Szekely and Harders (2007): a regular tetrahedron of unit edges made of springs
/// matches a linear elastic solid (Poisson's ratio 1/4) when `k = (2 sqrt 2 / 25) E l`. Each
/// edge sums this over the tetrahedra that share it, `l` being each tetrahedron's equivalent
/// edge (`tetrahedron::equivalent_edge`).
pub const LLOYD_FACTOR: f32 = 2.0 * core::f32::consts::SQRT_2 / 25.0;

/// Young's moduli (Pa) a material may have: from a thousandth of the softest tissue's to five
/// times steel's.
pub const YOUNGS_MODULUS_RANGE: (f32, f32) = (1.0, 1.0e12);
/// Densities (kg/m^3) a material may have: from an aerogel's to past osmium's.
pub const DENSITY_RANGE: (f32, f32) = (1.0e-1, 1.0e5);
/// Longest damping time (s) of [`Damping::StiffnessProportional`].
pub const DAMPING_TIME_MAX: f32 = 10.0;
/// Largest damping ratio (1) of [`Damping::Ratio`].
pub const DAMPING_RATIO_MAX: f32 = 1.0e3;

/// How a spring's damping coefficient follows from its stiffness and masses.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Damping {
    /// Kelvin-Voigt: `c = tau k` with `time` = tau (s). The default, because with Lloyd's
    /// stiffness (`k` proportional to `E l`) it is a material viscosity `eta = tau E`: a
    /// deformation of a given physical size damps at the same rate at any resolution and
    /// where meshes of different resolution meet. Its cost: the stiffest modes are damped
    /// most, which tightens the explicit step (see `stability`).
    StiffnessProportional {
        /// Retardation time tau (s).
        time: f32,
    },
    /// A fixed damping ratio per spring: `c = 2 zeta sqrt(k mu)`, `mu = m_i m_j / (m_i + m_j)`.
    /// Every spring's own oscillation is damped alike, so the step limit stays close to the
    /// undamped one, but the damping of a given physical deformation changes with spacing.
    Ratio {
        /// Damping ratio zeta (1).
        zeta: f32,
    },
}

/// Poisson's ratios (1) a material may have for [`Elasticity::SpringsAndVolume`]: from the
/// springs' own 1/4 (Lloyd's regular tetrahedron) to just short of incompressible, where the
/// volume term's stiffness grows without bound.
pub const POISSONS_RATIO_RANGE: (f32, f32) = (0.0, 0.49);

/// How a tetrahedral build turns a material into springs and volume terms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Elasticity {
    /// The paper's: Lloyd's springs alone (§III.1.1), no volume term. The mesh has the
    /// Poisson's ratio of its geometry (1/4 for regular tetrahedra, 0.07 and 0.19 to 0.24 for
    /// the 6- and 5-split box lattices), and the material's is not used. The default, so that
    /// the paper's reproduction is the paper's.
    Springs,
    /// Lloyd's springs scaled and a volume term in every tetrahedron
    /// ([`volume`](crate::volume)), both set so that the mesh's elastic constants along its
    /// axes, in the affine model of its own springs, are the material's E and nu. The volume
    /// terms' dampers follow the damping rule: `tau k_v` for
    /// [`Damping::StiffnessProportional`], none for [`Damping::Ratio`] (explicit Euler then
    /// has no safe step). Needs a tetrahedron capacity to keep the terms in.
    SpringsAndVolume,
}

/// A soft tissue: what a firmware engineer knows about it.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Material {
    /// Young's modulus E (Pa).
    pub youngs_modulus: f32,
    /// Poisson's ratio nu (1), used by [`Elasticity::SpringsAndVolume`].
    pub poissons_ratio: f32,
    /// Density rho (kg/m^3).
    pub density: f32,
    /// The damping rule.
    pub damping: Damping,
    /// Springs alone (the paper's) or springs and volume terms.
    pub elasticity: Elasticity,
}

/// Retardation time (s) of the presets: a viscosity `tau E` of 0.7 Pa s for liver. Chosen so
/// that a 5 mm lattice of liver runs under Verlet at 1 kHz: its safe step is 1.39 ms (6-split)
/// and 1.63 ms (5-split), against 0.87 and 1.08 ms with tau = 1 ms
/// (`cargo run --release --example safe_step`). Stiffness-proportional damping costs step
/// size as the mesh refines: at 2.5 mm the safe step is 0.61 ms.
pub const PRESET_DAMPING_TIME: f32 = 2.0e-4;

/// Poisson's ratio (1) of the presets: see [`Material::LIVER`].
pub const PRESET_POISSONS_RATIO: f32 = 0.45;

impl Material {
    /// Liver: E = 3.5 kPa (the paper, §III.1.1); rho = 1060 kg/m^3 (Duck, "Physical Properties of
    /// Tissue", 1990, as tabulated in Phys. Med. Biol. 64 (2019) 225001, table 1); nu = 0.45,
    /// the low end of the nearly incompressible range soft organs are modelled in (Hu and
    /// Desai, "Characterization of soft-tissue material properties: large deformation
    /// analysis", ISMS 2004, LNCS 3078, take porcine liver as incompressible, nu = 0.5).
    /// Springs alone, as the paper has it: [`with_volume_term`](Self::with_volume_term) uses
    /// nu.
    pub const LIVER: Material = Material {
        youngs_modulus: 3500.0,
        poissons_ratio: PRESET_POISSONS_RATIO,
        density: 1060.0,
        damping: Damping::StiffnessProportional {
            time: PRESET_DAMPING_TIME,
        },
        elasticity: Elasticity::Springs,
    };

    /// Gallbladder: E = 1.5 kPa (the paper, §III.1.1); rho = 1060 kg/m^3 (same source as the
    /// liver); nu = 0.45 (as the liver: a fluid-filled soft organ, nearly incompressible).
    pub const GALLBLADDER: Material = Material {
        youngs_modulus: 1500.0,
        poissons_ratio: PRESET_POISSONS_RATIO,
        density: 1060.0,
        damping: Damping::StiffnessProportional {
            time: PRESET_DAMPING_TIME,
        },
        elasticity: Elasticity::Springs,
    };

    /// This material with springs and volume terms ([`Elasticity::SpringsAndVolume`]).
    pub const fn with_volume_term(self) -> Self {
        Material {
            elasticity: Elasticity::SpringsAndVolume,
            ..self
        }
    }

    /// This material with another Poisson's ratio (1).
    pub const fn with_poissons_ratio(self, nu: f32) -> Self {
        Material {
            poissons_ratio: nu,
            ..self
        }
    }

    /// This material with another Young's modulus (Pa).
    pub const fn with_youngs_modulus(self, e: f32) -> Self {
        Material {
            youngs_modulus: e,
            ..self
        }
    }

    /// This material with another damping rule.
    pub const fn with_damping(self, damping: Damping) -> Self {
        Material { damping, ..self }
    }

    /// Checks every field against [`YOUNGS_MODULUS_RANGE`], [`DENSITY_RANGE`],
    /// [`POISSONS_RATIO_RANGE`] and
    /// [`DAMPING_TIME_MAX`] or [`DAMPING_RATIO_MAX`]: `NonFinite`, `NonPositive` or `Negative`
    /// for a value of the wrong kind, `OutOfRange` outside the range. Within them, springs,
    /// masses and dampers come out finite and normal for any mesh spacing from 10 um to 10 m,
    /// so a build refuses only for its mesh's own reasons. One of those is Poisson's ratio: a
    /// volume term only raises the nu of a mesh's springs, and that floor is set by the mesh's
    /// geometry, so a build refuses a nu below it
    /// with `OutOfRange(PoissonsRatio)`; [`TetSource::check_material`] says so before a build.
    ///
    /// [`TetSource::check_material`]: crate::mesh::TetSource::check_material
    pub fn validate(&self) -> Result<(), Error> {
        let within = |v: f32, (lo, hi): (f32, f32), p: Param| {
            positive(v, p)?;
            if v < lo || v > hi {
                Err(Error::OutOfRange(p))
            } else {
                Ok(())
            }
        };
        within(
            self.youngs_modulus,
            YOUNGS_MODULUS_RANGE,
            Param::YoungsModulus,
        )?;
        within(self.density, DENSITY_RANGE, Param::Density)?;
        let nu = self.poissons_ratio;
        if !nu.is_finite() {
            return Err(Error::NonFinite(Param::PoissonsRatio));
        }
        if !(POISSONS_RATIO_RANGE.0..=POISSONS_RATIO_RANGE.1).contains(&nu) {
            return Err(Error::OutOfRange(Param::PoissonsRatio));
        }
        let (v, max) = match self.damping {
            Damping::StiffnessProportional { time } => (time, DAMPING_TIME_MAX),
            Damping::Ratio { zeta } => (zeta, DAMPING_RATIO_MAX),
        };
        non_negative(v, Param::Damping)?;
        if v > max {
            return Err(Error::OutOfRange(Param::Damping));
        }
        Ok(())
    }

    /// Damping coefficient (N s/m) for a spring of stiffness `k` (N/m) between masses `mi`
    /// and `mj` (kg).
    pub fn damping_for(&self, k: f32, mi: f32, mj: f32) -> f32 {
        match self.damping {
            Damping::StiffnessProportional { time } => time * k,
            Damping::Ratio { zeta } => {
                let mu = mi * mj / (mi + mj);
                2.0 * zeta * crate::math::sqrt(k * mu)
            }
        }
    }

    /// Plane-stress springs for a square sheet of `thickness` (m): structural `3 E t / 4`
    /// and shear `3 E t / 8` (N/m).
    ///
    /// Derivation: under a uniform strain, a square cell's structural and diagonal springs
    /// store `C11 = (k_s + k_d) / t`, `C12 = C66 = k_d / t`. Isotropy (`C11 - C12 = 2 C66`)
    /// needs `k_s = 2 k_d`; then the plane-stress modulus is `C11 - C12^2 / C11 = 8 k_d / 3t`,
    /// with Poisson's ratio 1/3, the only one a square spring lattice can have.
    pub fn sheet_stiffness(&self, thickness: f32) -> (f32, f32) {
        let kd = 3.0 * self.youngs_modulus * thickness / 8.0;
        (2.0 * kd, kd)
    }
}

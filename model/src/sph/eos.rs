//! Equations of state p(ρ, u), c_s(ρ, u), in SI (ρ in kg m⁻³, u in J kg⁻¹,
//! p in Pa, c in m s⁻¹); the ideal gas is unit-free and also serves tests in
//! code units.
//!
//! The [`Eos`] trait is the one interface the hydro sees. A tabulated
//! (ANEOS/SESAME-style) EOS only has to implement it on its (ρ, u) grid;
//! `temperature` and `reference_density` are part of the trait because the
//! remnant analysis (density limit) and strength (melt) need them.

use super::SphError;
use serde::{Deserialize, Serialize};

/// Thermodynamic state returned by an EOS.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EosState {
    /// Pressure (Pa, or code units for the ideal gas).
    pub p: f64,
    /// Adiabatic sound speed (m s⁻¹, or code units).
    pub c: f64,
}

/// An equation of state in the (ρ, u) variables used by the SPH step.
pub trait Eos: Send + Sync + std::fmt::Debug {
    /// Pressure and sound speed at density ρ and specific internal energy u.
    fn state(&self, rho: f64, u: f64) -> EosState;
    /// Zero-pressure reference density ρ₀ (same units as ρ); used by the
    /// remnant analysis' density limit and by body setup.
    fn reference_density(&self) -> f64;
    /// Temperature (K) or a proxy; Tillotson uses T = u/c_p [E17 (6.75)].
    fn temperature(&self, rho: f64, u: f64) -> f64;
    /// SWIFT planetary material id written to `MaterialIDs`.
    fn swift_id(&self) -> u32;
}

/// γ-law ideal gas p = (γ − 1)ρu, unit-free. SWIFT id 0 (`idg_def`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GammaLawGas {
    /// Adiabatic index γ (dimensionless, > 1).
    pub gamma: f64,
}

impl GammaLawGas {
    /// Checked constructor: γ must lie in (1, 10].
    pub fn new(gamma: f64) -> Result<Self, SphError> {
        if !(gamma > 1.0 && gamma <= 10.0) {
            return Err(SphError::invalid("gamma", gamma, "1 < gamma <= 10"));
        }
        Ok(Self { gamma })
    }
}

impl Eos for GammaLawGas {
    #[inline]
    fn state(&self, rho: f64, u: f64) -> EosState {
        let u = u.max(0.0);
        let p = (self.gamma - 1.0) * rho * u;
        EosState {
            p,
            c: libm::sqrt(self.gamma * (self.gamma - 1.0) * u),
        }
    }
    fn reference_density(&self) -> f64 {
        0.0
    }
    fn temperature(&self, _rho: f64, u: f64) -> f64 {
        u
    }
    fn swift_id(&self) -> u32 {
        0
    }
}

/// Tillotson (1962) parameters, SI. Names follow [E17 §6.3].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TillotsonParams {
    /// Reference density ρ₀ (kg m⁻³).
    pub rho0: f64,
    /// a (dimensionless).
    pub a: f64,
    /// b (dimensionless).
    pub b: f64,
    /// A, bulk modulus (Pa).
    pub big_a: f64,
    /// B (Pa).
    pub big_b: f64,
    /// E₀ (J kg⁻¹).
    pub e0: f64,
    /// Incipient vaporisation energy E_iv (J kg⁻¹).
    pub e_iv: f64,
    /// Complete vaporisation energy E_cv (J kg⁻¹).
    pub e_cv: f64,
    /// α, exponent of k₂² in e₂ (dimensionless).
    pub alpha: f64,
    /// β, exponent of k₂ in e₁ (dimensionless).
    pub beta: f64,
}

/// Tillotson materials with SWIFT ids. Parameter sets: decision S9.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TillotsonMaterial {
    /// Iron, Tillotson (1962) / Melosh (1989); SWIFT `set_Til_iron`. id 100.
    Iron,
    /// Granite, Benz et al. (1986). id 101.
    Granite,
    /// Liquid water, SWIFT `set_Til_water` / sphlatch. id 102.
    Water,
    /// Basalt, Benz & Asphaug (1999). id 103.
    Basalt,
    /// Water ice, Benz & Asphaug (1999) ("pure ice" in sphlatch). id 104.
    Ice,
    /// Dunite (olivine proxy), Bern SPH / sphlatch set. SWIFT custom id 190.
    Dunite,
}

const MJ: f64 = 1e6;
const GPA: f64 = 1e9;

impl TillotsonMaterial {
    /// SWIFT planetary material id.
    pub fn swift_id(self) -> u32 {
        match self {
            Self::Iron => 100,
            Self::Granite => 101,
            Self::Water => 102,
            Self::Basalt => 103,
            Self::Ice => 104,
            Self::Dunite => 190,
        }
    }

    /// Material for a SWIFT id, if it is one of ours.
    pub fn from_swift_id(id: u32) -> Option<Self> {
        [
            Self::Iron,
            Self::Granite,
            Self::Water,
            Self::Basalt,
            Self::Ice,
            Self::Dunite,
        ]
        .into_iter()
        .find(|m| m.swift_id() == id)
    }

    /// Parameter set (SI), from the sources listed in decision S9.
    pub fn params(self) -> TillotsonParams {
        let p = |rho0, a, b, ga, gb, e0, eiv, ecv, alpha, beta| TillotsonParams {
            rho0,
            a,
            b,
            big_a: ga * GPA,
            big_b: gb * GPA,
            e0: e0 * MJ,
            e_iv: eiv * MJ,
            e_cv: ecv * MJ,
            alpha,
            beta,
        };
        match self {
            Self::Iron => p(7800.0, 0.5, 1.5, 128.0, 105.0, 9.5, 2.4, 8.67, 5.0, 5.0),
            Self::Granite => p(2680.0, 0.5, 1.3, 18.0, 18.0, 16.0, 3.5, 18.0, 5.0, 5.0),
            Self::Water => p(998.0, 0.7, 0.15, 2.18, 13.25, 7.0, 0.419, 2.69, 10.0, 5.0),
            Self::Basalt => p(2700.0, 0.5, 1.5, 26.7, 26.7, 487.0, 4.72, 18.2, 5.0, 5.0),
            Self::Ice => p(917.0, 0.3, 0.1, 9.47, 9.47, 10.0, 0.773, 3.04, 10.0, 5.0),
            Self::Dunite => p(3320.0, 0.5, 1.5, 129.0, 129.0, 487.0, 4.72, 18.2, 5.0, 5.0),
        }
    }
}

/// Tillotson EOS ([E17 §6.3], with the [E17 (6.73)] erratum fixed), temperature proxy
/// T = u/c_p with c_p = 1000 J kg⁻¹ K⁻¹ [E17 (6.75)].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tillotson {
    /// Material (fixes the parameters and the SWIFT id).
    pub material: TillotsonMaterial,
    /// Parameters (SI).
    pub par: TillotsonParams,
}

/// Heat capacity of the Tillotson temperature proxy (J kg⁻¹ K⁻¹), [E17 §6.3.1].
pub const TILLOTSON_CP: f64 = 1000.0;

impl Tillotson {
    /// Tillotson EOS for a tabulated material.
    pub fn new(material: TillotsonMaterial) -> Self {
        Self {
            material,
            par: material.params(),
        }
    }

    fn compressed(&self, rho: f64, u: f64) -> (f64, f64) {
        let t = &self.par;
        let eta = rho / t.rho0;
        let mu = eta - 1.0;
        let k3 = u / (t.e0 * eta * eta);
        let k1 = 1.0 / (k3 + 1.0);
        let p = (t.a + t.b * k1) * rho * u + t.big_a * mu + t.big_b * mu * mu;
        // 6.70: c² = ∂ρp|u + (p/ρ²)∂up|ρ.
        let c2 = t.a * u
            + t.b * u * (3.0 * k3 + 1.0) * k1 * k1
            + p * (t.a + t.b * k1 * k1) / rho
            + (t.big_a + 2.0 * t.big_b * mu) / t.rho0;
        (p, c2)
    }

    fn expanded(&self, rho: f64, u: f64) -> (f64, f64) {
        let t = &self.par;
        let eta = rho / t.rho0;
        let mu = eta - 1.0;
        let k3 = u / (t.e0 * eta * eta);
        let k1 = 1.0 / (k3 + 1.0);
        let k2 = 1.0 / eta - 1.0;
        let e1 = libm::exp(-(t.beta * k2).min(700.0));
        let e2 = libm::exp(-(t.alpha * k2 * k2).min(700.0));
        let q = t.b * rho * u * k1 + t.big_a * mu * e1;
        let p = t.a * rho * u + q * e2;
        let r2 = t.rho0 / (rho * rho);
        let dpdrho = t.a * u
            + e2 * (t.b * u * k1 * (1.0 + 2.0 * k1 * k3)
                + t.big_a * e1 / t.rho0
                + t.big_a * mu * e1 * t.beta * r2)
            + 2.0 * t.alpha * k2 * r2 * q * e2;
        let dpdu = rho * (t.a + t.b * k1 * k1 * e2);
        (p, dpdrho + p / (rho * rho) * dpdu)
    }
}

impl Eos for Tillotson {
    fn state(&self, rho: f64, u: f64) -> EosState {
        let t = &self.par;
        let u = u.max(0.0);
        let rho = rho.max(1e-12 * t.rho0);
        let (p, c2) = if rho >= t.rho0 || u < t.e_iv {
            self.compressed(rho, u)
        } else if u > t.e_cv {
            self.expanded(rho, u)
        } else {
            let (pc, cc) = self.compressed(rho, u);
            let (pe, ce) = self.expanded(rho, u);
            let w = (u - t.e_iv) / (t.e_cv - t.e_iv);
            (w * pe + (1.0 - w) * pc, w * ce + (1.0 - w) * cc)
        };
        // Decision S9: no tension in fluid runs.
        let p = p.max(0.0);
        let c2min = t.big_a / (4.0 * t.rho0);
        EosState {
            p,
            c: libm::sqrt(c2.max(c2min)),
        }
    }
    fn reference_density(&self) -> f64 {
        self.par.rho0
    }
    fn temperature(&self, _rho: f64, u: f64) -> f64 {
        u / TILLOTSON_CP
    }
    fn swift_id(&self) -> u32 {
        self.material.swift_id()
    }
}

/// Serialisable material description (what scene files and snapshots name).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "eos", rename_all = "snake_case")]
pub enum MaterialSpec {
    /// Ideal gas with adiabatic index `gamma`.
    IdealGas {
        /// γ (dimensionless).
        gamma: f64,
    },
    /// Tabulated Tillotson material.
    Tillotson {
        /// Which material.
        material: TillotsonMaterial,
    },
}

impl MaterialSpec {
    /// Build the EOS object.
    pub fn build(&self) -> Result<Box<dyn Eos>, SphError> {
        Ok(match *self {
            MaterialSpec::IdealGas { gamma } => Box::new(GammaLawGas::new(gamma)?),
            MaterialSpec::Tillotson { material } => Box::new(Tillotson::new(material)),
        })
    }
}

/// Lookup from SWIFT material id to EOS, for a run's materials.
#[derive(Debug)]
pub struct EosTable {
    eos: Vec<Box<dyn Eos>>,
    specs: Vec<MaterialSpec>,
    slot: Vec<u16>,
}

impl EosTable {
    /// Table from material specs; ids must be distinct and < 1000.
    pub fn new(specs: &[MaterialSpec]) -> Result<Self, SphError> {
        let mut slot = vec![u16::MAX; 1000];
        let mut eos = Vec::new();
        for (k, s) in specs.iter().enumerate() {
            let e = s.build()?;
            let id = e.swift_id() as usize;
            if id >= slot.len() || slot[id] != u16::MAX {
                return Err(SphError::invalid(
                    "materials",
                    id as f64,
                    "distinct SWIFT ids < 1000",
                ));
            }
            slot[id] = k as u16;
            eos.push(e);
        }
        Ok(Self {
            eos,
            specs: specs.to_vec(),
            slot,
        })
    }

    /// EOS for a SWIFT material id. Panics if the id is not in the table
    /// (states are validated against the table before a run starts).
    #[inline]
    pub fn get(&self, id: u32) -> &dyn Eos {
        self.eos[self.slot[id as usize] as usize].as_ref()
    }

    /// Whether `id` is present.
    pub fn contains(&self, id: u32) -> bool {
        (id as usize) < self.slot.len() && self.slot[id as usize] != u16::MAX
    }

    /// The specs this table was built from.
    pub fn specs(&self) -> &[MaterialSpec] {
        &self.specs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd_c2(e: &dyn Eos, rho: f64, u: f64) -> f64 {
        // c² = ∂p/∂ρ|u + p/ρ² ∂p/∂u|ρ without the p ≥ 0 clamp effects.
        let dr = rho * 1e-6;
        let du = u.max(1.0) * 1e-6;
        let dpdr = (e.state(rho + dr, u).p - e.state(rho - dr, u).p) / (2.0 * dr);
        let dpdu = (e.state(rho, u + du).p - e.state(rho, u - du).p) / (2.0 * du);
        dpdr + e.state(rho, u).p / (rho * rho) * dpdu
    }

    #[test]
    fn tillotson_sound_speed_matches_finite_differences() {
        for m in [
            TillotsonMaterial::Iron,
            TillotsonMaterial::Granite,
            TillotsonMaterial::Dunite,
        ] {
            let e = Tillotson::new(m);
            let r0 = e.par.rho0;
            // compressed, hot expanded (above E_cv)
            for (rho, u) in [
                (1.3 * r0, 1e6),
                (1.05 * r0, 5e5),
                (0.5 * r0, 3.0 * e.par.e_cv),
                (0.9 * r0, 2.0 * e.par.e_cv),
            ] {
                let s = e.state(rho, u);
                if s.p <= 0.0 {
                    continue;
                }
                let c2 = fd_c2(&e, rho, u);
                let floor = e.par.big_a / (4.0 * r0);
                let expect = c2.max(floor);
                assert!(
                    (s.c * s.c - expect).abs() < 1e-5 * expect,
                    "{m:?} ρ={rho} u={u}: {} vs {expect}",
                    s.c * s.c
                );
            }
        }
    }

    #[test]
    fn tillotson_reference_state_and_continuity() {
        let e = Tillotson::new(TillotsonMaterial::Iron);
        let s = e.state(7800.0, 0.0);
        assert_eq!(s.p, 0.0);
        // sound speed at ρ₀, u = 0 is √(A/ρ₀) ≈ 4.05 km/s for iron.
        assert!((s.c - (128e9f64 / 7800.0).sqrt()).abs() < 1.0);
        // Pressure is continuous across E_iv and E_cv at ρ < ρ₀ (interpolation).
        let rho = 0.8 * 7800.0;
        for edge in [e.par.e_iv, e.par.e_cv] {
            let a = e.state(rho, edge * (1.0 - 1e-9)).p;
            let b = e.state(rho, edge * (1.0 + 1e-9)).p;
            assert!(
                (a - b).abs() <= 1e-6 * a.abs().max(1e3),
                "jump at {edge}: {a} {b}"
            );
        }
    }

    #[test]
    fn ideal_gas_and_validation() {
        let g = GammaLawGas::new(1.4).unwrap();
        let s = g.state(2.0, 3.0);
        assert!((s.p - 0.4 * 6.0).abs() < 1e-15);
        assert!((s.c - (1.4 * 0.4 * 3.0f64).sqrt()).abs() < 1e-15);
        let err = GammaLawGas::new(0.9).unwrap_err().to_string();
        assert!(err.contains("gamma") && err.contains("0.9"), "{err}");
        let t = EosTable::new(&[
            MaterialSpec::Tillotson {
                material: TillotsonMaterial::Iron,
            },
            MaterialSpec::Tillotson {
                material: TillotsonMaterial::Iron,
            },
        ]);
        assert!(t.is_err());
    }
}

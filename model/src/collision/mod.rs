//! Collision outcome models for the N-body: perfect merging, Leinhardt & Stewart (2012) as
//! adapted in [E17 §5.5] (`ls2012`), and `ls2012` plus graze-and-merge (`sl2012`, Stewart &
//! Leinhardt 2012 with the Genda et al. 2012 criterion). Envelope-rich pairs (more than 1 % of
//! either body's mass in its envelope) use the corrected old model of [E17 §4.1.1, §5.5].
//!
//! Decisions D1–D16 (the printed errors corrected throughout). Every quantity is
//! in the caller's unit system ([`Units`]): SI (kg, m, m s⁻¹, J) or AU, M_sun, Gaussian year
//! (M_sun AU² yr⁻² for energies). Outcomes come back in the same units and frame.
//!
//! Conservation: remnants plus debris conserve mass (debris is `total − Σ remnants`), the
//! centre-of-mass position and the momentum. Debris is placed at the pair's centre of mass and
//! moves with it; the momentum it carries is reported in [`Outcome::debris_momentum`].

mod envelope;
mod geometry;
mod placement;
mod scaling;

#[cfg(test)]
mod proptests;

pub use geometry::{impact_quantities, setup_pair, setup_relative, ImpactQuantities};
pub use placement::outgoing_state;
pub use scaling::{graze_merge_critical_velocity, ScalingResult};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::units;

/// Unit system of a collision call. `G` and the LS12 reference density ρ₁ follow from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Units {
    /// kg, m, s (m s⁻¹, J).
    #[default]
    #[serde(rename = "si")]
    Si,
    /// M_sun, AU, Gaussian year, G = 4π² (the N-body system).
    #[serde(rename = "au-yr-msun")]
    AuYrMsun,
}

impl Units {
    /// Gravitational constant in this system (m³ kg⁻¹ s⁻² or AU³ M_sun⁻¹ yr⁻²).
    pub fn g(self) -> f64 {
        match self {
            Units::Si => units::G_SI,
            Units::AuYrMsun => units::G_AU_MSUN_YR,
        }
    }

    /// Converts a density in kg m⁻³ into this system (kg m⁻³ or M_sun AU⁻³).
    pub fn density_from_si(self, rho_kg_m3: f64) -> f64 {
        match self {
            Units::Si => rho_kg_m3,
            Units::AuYrMsun => {
                rho_kg_m3 * units::AU_M * units::AU_M * units::AU_M / units::M_SUN_KG
            }
        }
    }

    /// One Earth mass in this system (kg or M_sun).
    pub fn earth_mass(self) -> f64 {
        match self {
            Units::Si => units::M_EARTH_KG,
            Units::AuYrMsun => units::M_EARTH_MSUN,
        }
    }
}

/// Which outcome model resolves a collision (`collision_model` in a scene).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum CollisionModel {
    /// Perfect merging of every contact (mass, momentum and centre of mass kept).
    Merge,
    /// Leinhardt & Stewart 2012 as adapted in [E17 §5.5]: the default of formation scenes and
    /// population specs alike (decision N15).
    #[default]
    Ls2012,
    /// `ls2012` plus the graze-and-merge regime (Stewart & Leinhardt 2012, Genda et al. 2012).
    Sl2012,
}

impl CollisionModel {
    /// The model as written in scenes, results and tables.
    pub fn name(self) -> &'static str {
        match self {
            CollisionModel::Merge => "merge",
            CollisionModel::Ls2012 => "ls2012",
            CollisionModel::Sl2012 => "sl2012",
        }
    }
}

/// A body entering a collision, in the caller's units and frame (usually heliocentric).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Total mass (kg or M_sun).
    pub mass: f64,
    /// Radius used for contact: the detection radius (m or AU).
    pub radius: f64,
    /// Position (m or AU).
    pub x: [f64; 3],
    /// Velocity (m s⁻¹ or AU yr⁻¹).
    pub v: [f64; 3],
    /// Envelope mass (kg or M_sun), part of `mass`; absent means none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope_mass: Option<f64>,
    /// Envelope binding energy, [E17 (4.5)] (J or M_sun AU² yr⁻²); its magnitude is used. When
    /// absent, the envelope model estimates it (see [`EnvelopeOutcome::binding_energy_estimated`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope_binding_energy: Option<f64>,
}

impl Body {
    /// A solid body (no envelope).
    pub fn new(mass: f64, radius: f64, x: [f64; 3], v: [f64; 3]) -> Self {
        Body {
            mass,
            radius,
            x,
            v,
            envelope_mass: None,
            envelope_binding_energy: None,
        }
    }
}

/// Tunable constants of the scaling-law models. Defaults are LS12's / the thesis' values with
/// the decisions of issue 4 (D1: π in [E17 (5.18)] is built in; D2: μ̄ = 0.36).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    /// c*, dimensionless material constant of [E17 (5.18)] (LS12: 1.9 for planets).
    pub c_star: f64,
    /// μ̄, velocity exponent of the coupling parameter (LS12 fit 0.36; thesis 1/3).
    pub mu_bar: f64,
    /// Slope s of the universal law, [E17 (5.21)] (0.5).
    pub s: f64,
    /// β, slope of the cumulative fragment size distribution, [E17 (5.23)] (2.85).
    pub beta: f64,
    /// N_lr of [E17 (5.23)] (1).
    pub n_lr: f64,
    /// N_slr of [E17 (5.23)] (2).
    pub n_slr: f64,
    /// Largest-remnant fraction M_lr/M_tot at the super-catastrophic onset (0.1).
    pub supercat_lr_fraction: f64,
    /// Exponent η of the super-catastrophic power law, LS12 eq. 44 (−1.5).
    pub eta: f64,
    /// Remnants are placed at this factor times the contact distance (1.01, [E17 §5.5]).
    pub separation_factor: f64,
    /// Envelope fraction above which the envelope-rich model applies (0.01, D8: exactly 1 %
    /// goes to LS12).
    pub envelope_fraction_max: f64,
    /// Minimum remnant mass in Earth masses; lighter remnants become debris (one Moon mass).
    pub min_remnant_mass_earth: f64,
    /// ρ₁ of [E17 (5.18)] in kg m⁻³ (1000).
    pub rho1_kg_m3: f64,
    /// Density of the sphere R′ in v′_esc (D3): the target's bulk density (default) or ρ₁.
    pub v_esc_prime_density: VEscPrimeDensity,
}

/// Which density sets R′, the radius of the interacting mass M′ in v′_esc = √(2GM′/R′).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum VEscPrimeDensity {
    /// The target's bulk density (D3, collresolve's reading of LS12 eq. 55).
    #[default]
    Target,
    /// LS12's reference density ρ₁ (`rho1_kg_m3`); makes v′_esc < v_esc when α < 1 for rocky
    /// bodies, as [E17 §5.5] describes.
    Rho1,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            c_star: 1.9,
            mu_bar: 0.36,
            s: 0.5,
            beta: 2.85,
            n_lr: 1.0,
            n_slr: 2.0,
            supercat_lr_fraction: 0.1,
            eta: -1.5,
            separation_factor: 1.01,
            envelope_fraction_max: 0.01,
            min_remnant_mass_earth: units::M_MOON_MSUN / units::M_EARTH_MSUN,
            rho1_kg_m3: 1000.0,
            v_esc_prime_density: VEscPrimeDensity::Target,
        }
    }
}

impl Params {
    /// The thesis' parameter set (μ̄ = 1/3, so the exponent of [E17 (5.19)] is exactly 1).
    pub fn thesis() -> Self {
        Params {
            mu_bar: 1.0 / 3.0,
            ..Params::default()
        }
    }

    /// Checks every constant against its allowed range.
    pub fn validate(&self) -> Result<(), CollisionError> {
        // Fast path for the hot loop: one pass of comparisons, details only on failure.
        if self.all_in_range() {
            return Ok(());
        }
        let checks: [(&'static str, f64, bool, &'static str); 12] = [
            ("params.c_star", self.c_star, self.c_star > 0.0, "> 0"),
            (
                "params.mu_bar",
                self.mu_bar,
                self.mu_bar >= 1.0 / 3.0 && self.mu_bar <= 2.0 / 3.0,
                "[1/3, 2/3]",
            ),
            ("params.s", self.s, self.s > 0.0, "> 0"),
            (
                "params.beta",
                self.beta,
                self.beta > 0.0 && self.beta < 3.0,
                "(0, 3)",
            ),
            ("params.n_lr", self.n_lr, self.n_lr >= 0.0, ">= 0"),
            ("params.n_slr", self.n_slr, self.n_slr > 0.0, "> 0"),
            (
                "params.supercat_lr_fraction",
                self.supercat_lr_fraction,
                self.supercat_lr_fraction > 0.0 && self.supercat_lr_fraction < 0.5,
                "(0, 0.5)",
            ),
            ("params.eta", self.eta, self.eta < 0.0, "< 0"),
            (
                "params.separation_factor",
                self.separation_factor,
                self.separation_factor > 1.0 && self.separation_factor <= 100.0,
                "(1, 100]",
            ),
            (
                "params.envelope_fraction_max",
                self.envelope_fraction_max,
                (0.0..=1.0).contains(&self.envelope_fraction_max),
                "[0, 1]",
            ),
            (
                "params.min_remnant_mass_earth",
                self.min_remnant_mass_earth,
                self.min_remnant_mass_earth >= 0.0,
                ">= 0",
            ),
            (
                "params.rho1_kg_m3",
                self.rho1_kg_m3,
                self.rho1_kg_m3 > 0.0,
                "> 0",
            ),
        ];
        for (field, value, ok, allowed) in checks {
            if !value.is_finite() || !ok {
                return Err(CollisionError::InvalidInput {
                    field: field.to_string(),
                    value,
                    allowed,
                });
            }
        }
        Ok(())
    }

    fn all_in_range(&self) -> bool {
        // NaN fails every comparison; infinities fail an upper bound or `is_finite`.
        self.c_star > 0.0
            && self.c_star.is_finite()
            && self.mu_bar >= 1.0 / 3.0
            && self.mu_bar <= 2.0 / 3.0
            && self.s > 0.0
            && self.s.is_finite()
            && self.beta > 0.0
            && self.beta < 3.0
            && self.n_lr >= 0.0
            && self.n_lr.is_finite()
            && self.n_slr > 0.0
            && self.n_slr.is_finite()
            && self.supercat_lr_fraction > 0.0
            && self.supercat_lr_fraction < 0.5
            && self.eta < 0.0
            && self.eta.is_finite()
            && self.separation_factor > 1.0
            && self.separation_factor <= 100.0
            && (0.0..=1.0).contains(&self.envelope_fraction_max)
            && self.min_remnant_mass_earth >= 0.0
            && self.min_remnant_mass_earth.is_finite()
            && self.rho1_kg_m3 > 0.0
            && self.rho1_kg_m3.is_finite()
    }
}

/// Collision regime (serde names are the JSON/event names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Regime {
    /// One body with all the mass (model `merge`, or v_coll < v′_esc, or a bound pair).
    PerfectMerge,
    /// Grazing, sub-erosive impact below the Genda et al. 2012 critical velocity (`sl2012`).
    GrazeAndMerge,
    /// Grazing impact below the erosion threshold: target kept, impactor survives (reduced).
    HitAndRun,
    /// Partial accretion (m_lr > m_tar) or erosion (m_lr < m_tar), [E17 (5.21)] and [E17 (5.23)].
    Disruption,
    /// Q_R above Q_RS: one small remnant from the power law, LS12 eq. 44.
    SuperCatastrophic,
    /// Envelope-rich pair: corrected old model [E17 §5.5], cores merge.
    EnvelopeMerge,
}

/// Impact diagnostics of one collision (in the call's units; Q in J kg⁻¹ or AU² yr⁻²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// γ = m_imp/m_tar [E17 (5.1)].
    pub gamma: f64,
    /// Impact speed at contact after the two-body correction (m s⁻¹ or AU yr⁻¹).
    pub v_imp: f64,
    /// Mutual escape speed at contact, [E17 (5.3)].
    pub v_esc: f64,
    /// v_imp / v_esc.
    pub v_imp_over_v_esc: f64,
    /// Relative speed at infinity, [E17 (5.6)]; 0 for a bound pair.
    pub v_inf: f64,
    /// Whether the pair is gravitationally bound (negative two-body energy).
    pub bound: bool,
    /// Impact parameter b = sin θ at contact [E17 (5.5)], in [0, 1].
    pub b: f64,
    /// Impact angle θ in rad (0 head-on).
    pub theta: f64,
    /// Separation at the call (m or AU); the contact distance is `r_coll`.
    pub separation: f64,
    /// Contact distance r_tar + r_imp [E17 (5.2)].
    pub r_coll: f64,
    /// Whether the relative orbit reaches r_coll. False only for an overlapping bound pair
    /// whose orbit stays inside contact; such a pair always merges.
    pub reaches_contact: bool,
    /// Scaling-law quantities; absent for the `merge` model and the envelope model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scaling: Option<ScalingResult>,
}

/// A body leaving a collision, in the input frame and units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Remnant {
    /// Mass (kg or M_sun).
    pub mass: f64,
    /// Radius (m or AU), D5: at the bulk density of the material it comes from.
    pub radius: f64,
    /// Position (m or AU).
    pub x: [f64; 3],
    /// Velocity (m s⁻¹ or AU yr⁻¹).
    pub v: [f64; 3],
    /// Envelope mass kept (kg or M_sun); non-zero only in the envelope model.
    pub envelope_mass: f64,
}

/// Result of the envelope-rich model ([E17 §5.5] with D4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnvelopeOutcome {
    /// E_coll = ½ m_small v_imp² (D4), J or M_sun AU² yr⁻².
    pub impact_energy: f64,
    /// |E_bind| of the more massive body's envelope [E17 (4.5)].
    pub binding_energy: f64,
    /// True when `binding_energy` is the one-shell estimate, not an input.
    pub binding_energy_estimated: bool,
    /// Whether the more massive body keeps its envelope (|E_coll| ≤ |E_bind|).
    pub envelope_retained: bool,
}

/// Outcome of one collision.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Regime.
    pub regime: Regime,
    /// Index (0 or 1, in call order) of the body taken as the target (the more massive; the
    /// first on a tie). The largest remnant takes its place, the second remnant the other's.
    pub target_index: usize,
    /// Impact diagnostics.
    pub diagnostics: Diagnostics,
    /// Zero, one or two remnants, largest first.
    pub remnants: Vec<Remnant>,
    /// Mass in no remnant: total − Σ remnants (kg or M_sun).
    pub debris_mass: f64,
    /// Momentum the debris carries, which no remnant has (kg m s⁻¹ or M_sun AU yr⁻¹).
    pub debris_momentum: [f64; 3],
    /// Position of the debris' centre of mass: the pair's centre of mass (m or AU).
    pub debris_x: [f64; 3],
    /// True when a two-remnant outcome could not separate to the placement distance on the
    /// pre-impact two-body orbit (bound, apocentre inside it), so the pair was merged (D7).
    pub merged_bound_pair: bool,
    /// Envelope-model details, for `envelope_merge`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub envelope: Option<EnvelopeOutcome>,
}

/// Errors of a collision call. Nothing is changed when one is returned.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CollisionError {
    /// An input value is out of its allowed range.
    #[error("invalid {field} = {value}: allowed {allowed}")]
    InvalidInput {
        /// Field path, e.g. `impactor.mass`.
        field: String,
        /// Offending value.
        value: f64,
        /// Allowed range.
        allowed: &'static str,
    },
    /// The two-body orbit never reaches contact (b > 1 at r_coll while apart).
    #[error(
        "no contact: separation {separation} > r_coll {r_coll} and the two-body orbit never reaches it (b = {b} > 1)"
    )]
    NoContact {
        /// Separation at the call.
        separation: f64,
        /// Contact distance.
        r_coll: f64,
        /// Impact parameter the orbit would need (> 1).
        b: f64,
    },
}

/// A configured collision resolver: model, unit system and constants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Resolver {
    /// Outcome model.
    pub model: CollisionModel,
    /// Unit system of every body handed in.
    pub units: Units,
    /// Scaling-law constants.
    pub params: Params,
}

impl Resolver {
    /// A resolver with default constants.
    pub fn new(model: CollisionModel, units: Units) -> Self {
        Resolver {
            model,
            units,
            params: Params::default(),
        }
    }

    /// Resolves the contact of `a` and `b` (order matters only for the equal-mass tie-break).
    pub fn resolve(&self, a: &Body, b: &Body) -> Result<Outcome, CollisionError> {
        self.params.validate()?;
        validate_body("target", a)?;
        validate_body("impactor", b)?;
        // The target is the more massive body; on a tie the first one (D8).
        let (target, impactor, target_index) = if b.mass > a.mass {
            (b, a, 1)
        } else {
            (a, b, 0)
        };
        let g = self.units.g();
        let iq = impact_quantities(target, impactor, g)?;

        let mut diagnostics = Diagnostics {
            gamma: impactor.mass / target.mass,
            v_imp: iq.v_coll,
            v_esc: iq.v_esc,
            v_imp_over_v_esc: iq.v_coll / iq.v_esc,
            v_inf: iq.v_inf_sq.max(0.0).sqrt(),
            bound: iq.v_inf_sq < 0.0,
            b: iq.b,
            theta: iq.theta,
            separation: iq.separation,
            r_coll: iq.r_coll,
            reaches_contact: iq.reaches_contact,
            scaling: None,
        };

        let p = &self.params;
        if self.model != CollisionModel::Merge {
            let f_t = target.envelope_mass.unwrap_or(0.0) / target.mass;
            let f_i = impactor.envelope_mass.unwrap_or(0.0) / impactor.mass;
            if f_t > p.envelope_fraction_max || f_i > p.envelope_fraction_max {
                let mut out = envelope::resolve(target, impactor, &iq, g, diagnostics);
                out.target_index = target_index;
                return Ok(out);
            }
        }

        let plan = if self.model == CollisionModel::Merge || !iq.reaches_contact {
            scaling::Plan::merge()
        } else {
            let rho1 = self.units.density_from_si(p.rho1_kg_m3);
            let sr = scaling::evaluate(
                target,
                impactor,
                &iq,
                g,
                rho1,
                p,
                self.model == CollisionModel::Sl2012,
            );
            diagnostics.scaling = Some(sr.result);
            sr.plan
        };
        let min_mass = if self.model == CollisionModel::Merge {
            0.0
        } else {
            p.min_remnant_mass_earth * self.units.earth_mass()
        };
        let mut out = placement::build(
            target,
            impactor,
            &iq,
            &plan,
            min_mass,
            p.separation_factor,
            diagnostics,
        );
        out.target_index = target_index;
        Ok(out)
    }
}

fn validate_body(name: &str, b: &Body) -> Result<(), CollisionError> {
    let finite3 = |a: &[f64; 3]| a[0].is_finite() && a[1].is_finite() && a[2].is_finite();
    let fast_ok = b.mass > 0.0
        && b.mass.is_finite()
        && b.radius > 0.0
        && b.radius.is_finite()
        && finite3(&b.x)
        && finite3(&b.v)
        && b.envelope_mass.is_none()
        && b.envelope_binding_energy.is_none();
    if fast_ok {
        return Ok(());
    }
    let bad = |field: &str, value: f64, allowed: &'static str| CollisionError::InvalidInput {
        field: format!("{name}.{field}"),
        value,
        allowed,
    };
    if !(b.mass.is_finite() && b.mass > 0.0) {
        return Err(bad("mass", b.mass, "finite and > 0"));
    }
    if !(b.radius.is_finite() && b.radius > 0.0) {
        return Err(bad("radius", b.radius, "finite and > 0"));
    }
    for k in 0..3 {
        if !b.x[k].is_finite() {
            return Err(bad(&format!("x[{k}]"), b.x[k], "finite"));
        }
        if !b.v[k].is_finite() {
            return Err(bad(&format!("v[{k}]"), b.v[k], "finite"));
        }
    }
    if let Some(m) = b.envelope_mass {
        if !(m.is_finite() && m >= 0.0 && m <= b.mass) {
            return Err(bad("envelope_mass", m, "finite, in [0, mass]"));
        }
    }
    if let Some(e) = b.envelope_binding_energy {
        if !e.is_finite() {
            return Err(bad("envelope_binding_energy", e, "finite"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;

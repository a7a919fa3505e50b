//! Monte Carlo initial conditions for a population ([E17 §3.4], Mordasini et al. 2009;
//! choices: decisions P1–P11).
//!
//! A [`PopulationSpec`] (TOML) names the population and overrides the distributions.
//! [`sample_system`] draws system `i` from its own ChaCha8 stream (seed, stream `i`), so a
//! system depends only on (seed, i): growing `n_systems` leaves earlier systems unchanged.
//! Per system, in this order: [Fe/H] → dust-to-gas; one Andrews et al. disc (Σ₀ from its
//! mass by (3.2)); a disc lifetime → external wind rate through the project's own
//! calibration ([`calibration`]); then the embryos (log-uniform in a, ≥ `hill_spacing`
//! mutual Hill radii apart, only where the local isolation mass exceeds the embryo mass).

pub mod andrews;
pub mod calibration;
pub mod scene;
pub mod stats;

use crate::collision::CollisionModel;
use crate::disc::{Disc, DiscParams};
use crate::system::Physics;
use crate::units::{AU_CM, M_EARTH_MSUN, M_SUN_G};
use crate::validation::Invalid;
use andrews::AndrewsDisc;
use calibration::{Clamp, Curve};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::OnceLock;
use thiserror::Error;

/// A population spec or a draw that failed: what is wrong, where.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SpecError {
    /// Not valid TOML, an unknown or missing field, or a value of the wrong type.
    #[error("population: {0}")]
    Parse(String),
    /// A value outside its allowed range.
    #[error("population: {0}")]
    Invalid(#[from] Invalid),
    /// The rejection sampler gave up (see decision P8).
    #[error(
        "population: system {system}: placed {placed} of {wanted} embryos in {attempts} draws"
    )]
    Placement {
        system: u64,
        placed: usize,
        wanted: usize,
        attempts: u64,
    },
}

fn invalid(field: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> SpecError {
    SpecError::Invalid(Invalid::new(field, value, allowed))
}

fn check(field: &str, value: f64, ok: bool, allowed: &str) -> Result<(), SpecError> {
    Ok(crate::validation::check(field, value, ok, allowed)?)
}

/// The star, fixed per population.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StarSpec {
    /// Stellar mass, M_sun (thesis: 1).
    pub mass: f64,
}

impl Default for StarSpec {
    fn default() -> Self {
        StarSpec { mass: 1.0 }
    }
}

/// Disc parameters fixed per population; the profile comes from the Andrews table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DiscSpec {
    /// α_vis (thesis: 2e-3).
    pub alpha: f64,
    /// Inner edge of the gas disc, AU (thesis: 0.1).
    pub r_in: f64,
    /// Also draw the three transition discs of the table (SR 21, WSB 60, DoAr 44).
    pub transition_discs: bool,
    /// Radius beyond which the external wind acts, AU (1, decision P13).
    pub wind_radius: f64,
    /// Ionising photon rate for internal EUV photo-evaporation, s⁻¹ (1e41, decision P12).
    pub euv_photon_rate: f64,
}

impl Default for DiscSpec {
    fn default() -> Self {
        DiscSpec {
            alpha: 2e-3,
            r_in: 0.1,
            transition_discs: true,
            wind_radius: 1.0,
            euv_photon_rate: 1e41,
        }
    }
}

/// Which consistent pair of solar dust-to-gas ratio and ice-line factors f_R/I of
/// [E17 (3.3)–(3.4)] a population uses (decision DI30).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SolidsPair {
    /// The thesis: f_D/G,⊙ = 0.01, ×1 inside and ×4 outside the ice line.
    Thesis,
    /// Lodders (2003): the total metal fraction 0.0149, ×¼ inside and ×1 outside.
    Lodders,
}

impl SolidsPair {
    /// f_D/G at [Fe/H] = 0.
    pub fn solar_dust_to_gas(self) -> f64 {
        match self {
            SolidsPair::Thesis => 0.01,
            SolidsPair::Lodders => 0.0149,
        }
    }

    /// f_R/I inside and outside the ice line.
    pub fn ice_factors(self) -> (f64, f64) {
        match self {
            SolidsPair::Thesis => (1.0, 4.0),
            SolidsPair::Lodders => (0.25, 1.0),
        }
    }
}

/// [Fe/H] ~ N(mean, sigma) truncated to [min, max]; f_D/G = f_D/G,⊙ · 10^[Fe/H] with the
/// solar value of the `solids` pair.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MetallicitySpec {
    /// Mean [Fe/H], dex (Bern generator method 2: −0.02).
    pub mean: f64,
    /// Standard deviation, dex (0.22).
    pub sigma: f64,
    /// Lower truncation, dex (−0.8, the range of the generator's CORALIE histogram).
    pub min: f64,
    /// Upper truncation, dex (0.7).
    pub max: f64,
    /// Solar dust-to-gas ratio and ice-line factors ("thesis" or "lodders").
    pub solids: SolidsPair,
}

impl Default for MetallicitySpec {
    fn default() -> Self {
        MetallicitySpec {
            mean: -0.02,
            sigma: 0.22,
            min: -0.8,
            max: 0.7,
            solids: SolidsPair::Thesis,
        }
    }
}

/// Disc lifetime ~ exponential(mean), redrawn above `max` (the Bern generator).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LifetimeSpec {
    /// Mean of the exponential, yr (2.5 Myr).
    pub mean: f64,
    /// Largest lifetime, yr (15 Myr, [E17 §3.4]).
    pub max: f64,
}

impl Default for LifetimeSpec {
    fn default() -> Self {
        LifetimeSpec {
            mean: 2.5e6,
            max: 1.5e7,
        }
    }
}

/// Embryo placement.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EmbryoSpec {
    /// Inner end of the log-uniform range, AU (thesis: 0.2).
    pub a_min: f64,
    /// Outer end, AU (thesis: 20).
    pub a_max: f64,
    /// Embryo mass, M_earth (thesis: 0.0123).
    pub mass: f64,
    /// Smallest separation in mutual Hill radii (thesis: 10).
    pub hill_spacing: f64,
    /// Eccentricities are uniform in [0, e_max].
    pub e_max: f64,
    /// Inclinations are uniform in [0, inc_max], degrees.
    pub inc_max: f64,
    /// Draws allowed per embryo before the system fails.
    pub max_attempts: u64,
}

impl Default for EmbryoSpec {
    fn default() -> Self {
        EmbryoSpec {
            a_min: 0.2,
            a_max: 20.0,
            mass: 0.0123,
            hill_spacing: 10.0,
            e_max: 0.01,
            inc_max: 0.5,
            max_attempts: 10_000,
        }
    }
}

/// A population: what to sample and how to run it. Units per field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PopulationSpec {
    /// Population name (letters, digits, `-`, `_`, `.`).
    pub name: String,
    /// Number of systems.
    pub n_systems: u64,
    /// Random seed; system i uses ChaCha8 stream i of it.
    pub seed: u64,
    /// Embryos per system (thesis: 10).
    #[serde(default = "default_n_embryos")]
    pub n_embryos: usize,
    /// End time, yr; absent: the driver's default (disc dispersal plus its continuation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_end: Option<f64>,
    /// Collision outcome model (default `ls2012`, the formation scene's default too: N15).
    #[serde(default)]
    pub collision_model: CollisionModel,
    /// Physics toggles.
    #[serde(default)]
    pub physics: Physics,
    /// The star.
    #[serde(default)]
    pub star: StarSpec,
    /// Fixed disc parameters.
    #[serde(default)]
    pub disc: DiscSpec,
    /// [Fe/H] distribution.
    #[serde(default)]
    pub metallicity: MetallicitySpec,
    /// Lifetime distribution.
    #[serde(default)]
    pub lifetime: LifetimeSpec,
    /// Embryo placement.
    #[serde(default)]
    pub embryos: EmbryoSpec,
    /// Formation-scene `[solids]` keys for every system (e.g. `planetesimal_radius`, km).
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub solids: toml::Table,
    /// Formation-scene `[nbody]` keys for every system (integrator, dt, epsilon, ...).
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub nbody: toml::Table,
    /// Formation-scene `[steps]` keys for every system (formation-step control).
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub steps: toml::Table,
    /// Formation-scene `[sph]` policy for every system (giant impacts handed to SPH).
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub sph: toml::Table,
}

fn default_n_embryos() -> usize {
    10
}

impl PopulationSpec {
    /// A spec with the thesis defaults.
    pub fn new(name: &str, n_systems: u64, seed: u64) -> PopulationSpec {
        PopulationSpec {
            name: name.to_string(),
            n_systems,
            seed,
            n_embryos: default_n_embryos(),
            t_end: None,
            collision_model: CollisionModel::default(),
            physics: Physics::default(),
            star: StarSpec::default(),
            disc: DiscSpec::default(),
            metallicity: MetallicitySpec::default(),
            lifetime: LifetimeSpec::default(),
            embryos: EmbryoSpec::default(),
            solids: toml::Table::new(),
            nbody: toml::Table::new(),
            steps: toml::Table::new(),
            sph: toml::Table::new(),
        }
    }

    /// Parses and validates a spec from TOML text.
    pub fn from_toml_str(text: &str) -> Result<PopulationSpec, SpecError> {
        let spec: PopulationSpec =
            toml::from_str(text).map_err(|e| SpecError::Parse(e.message().to_string()))?;
        spec.validate()?;
        Ok(spec)
    }

    /// The spec as TOML; [`PopulationSpec::from_toml_str`] of it gives back an equal spec.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a population spec always serialises")
    }

    /// Checks every field against its allowed range, and the disc parameters against those
    /// of the shipped lifetime–wind calibration.
    pub fn validate(&self) -> Result<(), SpecError> {
        let ok_name = !self.name.is_empty()
            && self.name.len() <= 64
            && self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
        if !ok_name {
            return Err(invalid(
                "name",
                format!("{:?}", self.name),
                "1–64 characters from [A-Za-z0-9-_.]",
            ));
        }
        if !(1..=10_000_000).contains(&self.n_systems) {
            return Err(invalid("n_systems", self.n_systems, "[1, 10000000]"));
        }
        if !(1..=1000).contains(&self.n_embryos) {
            return Err(invalid("n_embryos", self.n_embryos, "[1, 1000]"));
        }
        if let Some(t) = self.t_end {
            check("t_end", t, t > 0.0 && t <= 1e10, "(0, 1e10] yr")?;
        }
        let cal = calibration::shipped();
        let cal_at = |f: fn(&calibration::GridPoint) -> f64| cal.first().map(f).unwrap_or(f64::NAN);
        let (cal_alpha, cal_mstar, cal_rin) = (
            cal_at(|g| g.alpha),
            cal_at(|g| g.m_star),
            cal_at(|g| g.r_in),
        );
        let pinned = |field: &str, v: f64, cal: f64, unit: &str| {
            if v == cal {
                Ok(())
            } else {
                Err(invalid(
                    field,
                    v,
                    format!(
                        "{cal}{unit}, the value of the lifetime–wind calibration \
                         (model/data/lifetime_wind.csv; re-run `popsynth bench population \
                         --calibrate` for another)"
                    ),
                ))
            }
        };
        pinned("star.mass", self.star.mass, cal_mstar, " M_sun")?;
        pinned("disc.alpha", self.disc.alpha, cal_alpha, "")?;
        pinned("disc.r_in", self.disc.r_in, cal_rin, " AU")?;
        pinned(
            "disc.wind_radius",
            self.disc.wind_radius,
            cal_at(|g| g.wind_radius),
            " AU",
        )?;
        pinned(
            "disc.euv_photon_rate",
            self.disc.euv_photon_rate,
            cal_at(|g| g.euv_photon_rate),
            " s^-1",
        )?;

        let m = &self.metallicity;
        check(
            "metallicity.sigma",
            m.sigma,
            m.sigma > 0.0 && m.sigma <= 2.0,
            "(0, 2] dex",
        )?;
        check(
            "metallicity.min",
            m.min,
            m.min >= -3.0 && m.min < m.max,
            "[-3, metallicity.max) dex",
        )?;
        check(
            "metallicity.max",
            m.max,
            m.max <= 1.0,
            "(metallicity.min, 1] dex",
        )?;
        // Keeps the truncated normal's acceptance above Φ(1) − Φ(−1)/2 ≈ 16 %.
        check(
            "metallicity.mean",
            m.mean,
            m.mean >= m.min && m.mean <= m.max,
            "[metallicity.min, metallicity.max] dex",
        )?;
        let top = m.solids.solar_dust_to_gas() * libm::pow(10.0, m.max);
        check(
            "metallicity.max",
            m.max,
            top <= 0.2,
            "dust_to_gas at metallicity.max ≤ 0.2 (the disc's limit)",
        )?;
        let l = &self.lifetime;
        check(
            "lifetime.mean",
            l.mean,
            l.mean >= 1e4 && l.mean <= 1e8,
            "[1e4, 1e8] yr",
        )?;
        check(
            "lifetime.max",
            l.max,
            l.max >= 0.5 * l.mean && l.max <= 1e9,
            "[lifetime.mean / 2, 1e9] yr",
        )?;
        let e = &self.embryos;
        check(
            "embryos.a_min",
            e.a_min,
            e.a_min > self.disc.r_in && e.a_min < e.a_max,
            "(disc.r_in, embryos.a_max) AU",
        )?;
        check(
            "embryos.a_max",
            e.a_max,
            e.a_max <= 1000.0,
            "(embryos.a_min, 1000] AU",
        )?;
        check(
            "embryos.mass",
            e.mass,
            e.mass > 0.0 && e.mass <= 10.0,
            "(0, 10] M_earth",
        )?;
        check(
            "embryos.hill_spacing",
            e.hill_spacing,
            (0.0..=100.0).contains(&e.hill_spacing),
            "[0, 100] mutual Hill radii",
        )?;
        check(
            "embryos.e_max",
            e.e_max,
            (0.0..0.5).contains(&e.e_max),
            "[0, 0.5)",
        )?;
        check(
            "embryos.inc_max",
            e.inc_max,
            (0.0..=30.0).contains(&e.inc_max),
            "[0, 30] degrees",
        )?;
        if !(1..=10_000_000).contains(&e.max_attempts) {
            return Err(invalid(
                "embryos.max_attempts",
                e.max_attempts,
                "[1, 10000000]",
            ));
        }
        // Random sequential placement jams near 75 % of the closest packing (Rényi's
        // constant); asking for at most half of it keeps the rejection loop short.
        let cap = packing_capacity(e, self.star.mass);
        if self.n_embryos as f64 > 0.5 * cap {
            return Err(invalid(
                "n_embryos",
                self.n_embryos,
                format!(
                    "≤ {} (half the closest packing of [a_min, a_max] at embryos.hill_spacing)",
                    (0.5 * cap).floor()
                ),
            ));
        }
        Ok(())
    }
}

/// How many embryos fit into [a_min, a_max] at exactly `hill_spacing` mutual Hill radii.
fn packing_capacity(e: &EmbryoSpec, m_star: f64) -> f64 {
    let k = e.hill_spacing * hill_factor(e.mass * M_EARTH_MSUN, m_star);
    if k <= 0.0 {
        return f64::INFINITY;
    }
    // a_{n+1} = a_n (1 + k/2)/(1 − k/2) for neighbours exactly k (a_n + a_{n+1})/2 apart.
    if k >= 2.0 {
        return 1.0;
    }
    1.0 + libm::log(e.a_max / e.a_min) / libm::log((1.0 + k / 2.0) / (1.0 - k / 2.0))
}

/// Mutual Hill factor ((m₁ + m₂)/(3 M★))^⅓ for two embryos of mass `m` (M_sun).
fn hill_factor(m: f64, m_star: f64) -> f64 {
    libm::cbrt(2.0 * m / (3.0 * m_star))
}

/// Isolation mass in g, for solids surface density `sigma_s` (g cm⁻²) at `a` (cm) around
/// `m_star` (g): m_iso = (8/√3) π^{3/2} C^{3/2} M★^{−1/2} Σ_s^{3/2} a³ with C = 2√3, the
/// mass of an annulus 2C r_H(m_iso) wide (Lissauer 1993; [E17 (2.14)] prints 3/√3, an
/// erratum, decision P6).
pub fn isolation_mass(sigma_s: f64, a: f64, m_star: f64) -> f64 {
    let c = 2.0 * libm::sqrt(3.0);
    8.0 / libm::sqrt(3.0) * libm::pow(PI * c, 1.5) / libm::sqrt(m_star)
        * libm::pow(sigma_s, 1.5)
        * a
        * a
        * a
}

/// One sampled embryo's initial state. Mass in M_sun (the formation scene's
/// [`crate::system::Embryo`] takes M⊕); angles in radians; elements heliocentric.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampledEmbryo {
    /// Semi-major axis, AU.
    pub a: f64,
    /// Eccentricity.
    pub e: f64,
    /// Inclination, rad.
    pub inc: f64,
    /// Longitude of the ascending node Ω, rad.
    pub node: f64,
    /// Argument of pericentre ω, rad.
    pub peri: f64,
    /// Mean anomaly M, rad.
    pub mean_anomaly: f64,
    /// Mass (solid core, no envelope), M_sun.
    pub mass: f64,
    /// Local isolation mass at t = 0, M_earth (> the embryo mass by construction).
    pub m_iso: f64,
}

/// Everything one system's run needs, and the sampled quantities as plain fields.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SystemDraw {
    /// System index within the population.
    pub index: u64,
    /// Population seed.
    pub seed: u64,
    /// [Fe/H], dex.
    pub feh: f64,
    /// Dust-to-gas ratio f_D/G.
    pub dust_to_gas: f64,
    /// Row of the Andrews table (0-based, in `model/data/andrews2010.csv`).
    pub disc_row: usize,
    /// Name of that disc.
    pub disc_name: String,
    /// Initial gas mass, M_sun.
    pub disc_mass: f64,
    /// Σ₀ at 5.2 AU from (3.2), g cm⁻².
    pub sigma0: f64,
    /// Cut-off radius, AU.
    pub r_cutoff: f64,
    /// Power-law index β.
    pub beta: f64,
    /// Sampled (target) disc lifetime, yr.
    pub lifetime: f64,
    /// External wind Σ̇_wind beyond the wind radius from the calibration, g cm⁻² yr⁻¹.
    pub wind_sigma_dot: f64,
    /// Lifetime the calibration predicts at `wind_sigma_dot`, yr (differs from `lifetime` when
    /// clamped).
    pub lifetime_expected: f64,
    /// Whether the target lifetime lay outside the calibration grid.
    pub wind_clamp: Clamp,
    /// Disc parameters, ready for [`Disc::new`].
    pub disc: DiscParams,
    /// Embryos, in increasing a.
    pub embryos: Vec<SampledEmbryo>,
    /// Position draws made, accepted or not.
    pub placement_draws: u64,
}

/// Reference dust-to-gas ratio of the per-disc solids profile; Σ_s scales linearly with it.
const DTG_REF: f64 = 0.01;

/// Disc parameters of one table row with the population's fixed values; the rest are the
/// disc defaults (decisions DI1–DI39). The calibration runs use the same.
pub fn disc_params(
    row: &AndrewsDisc,
    spec: &PopulationSpec,
    dust_to_gas: f64,
    wind_sigma_dot: f64,
) -> DiscParams {
    let (inside, outside) = spec.metallicity.solids.ice_factors();
    DiscParams {
        m_star: spec.star.mass,
        mass: row.mass,
        r_cutoff: row.r_c,
        beta: row.gamma,
        r_in: spec.disc.r_in,
        alpha: spec.disc.alpha,
        dust_to_gas,
        ice_factor_inside: inside,
        ice_factor_outside: outside,
        wind_sigma_dot,
        wind_radius: spec.disc.wind_radius,
        euv_photon_rate: spec.disc.euv_photon_rate,
        ..DiscParams::default()
    }
}

/// A validated spec with its per-disc calibration curves and (lazily) the t = 0 disc of
/// each row for the isolation-mass check.
pub struct Population {
    spec: PopulationSpec,
    rows: Vec<usize>,
    curves: Vec<Curve>,
    discs: Vec<OnceLock<Disc>>,
}

impl Population {
    /// Validates `spec` and prepares the sampler.
    pub fn new(spec: &PopulationSpec) -> Result<Population, SpecError> {
        spec.validate()?;
        let table = andrews::table();
        let rows: Vec<usize> = (0..table.len())
            .filter(|&k| spec.disc.transition_discs || !table[k].transition)
            .collect();
        let cal = calibration::shipped();
        let mut curves = Vec::new();
        for &k in &rows {
            let c = Curve::from_points(cal.iter().filter(|g| g.row == k)).ok_or_else(|| {
                invalid(
                    "disc",
                    &table[k].name,
                    "a disc with ≥ 2 dispersed runs in model/data/lifetime_wind.csv",
                )
            })?;
            curves.push(c);
        }
        Ok(Population {
            spec: spec.clone(),
            discs: rows.iter().map(|_| OnceLock::new()).collect(),
            rows,
            curves,
        })
    }

    /// The spec.
    pub fn spec(&self) -> &PopulationSpec {
        &self.spec
    }

    /// Table rows drawn from (uniformly).
    pub fn rows(&self) -> &[usize] {
        &self.rows
    }

    /// Calibration curve of the k-th drawable row.
    pub fn curve(&self, k: usize) -> &Curve {
        &self.curves[k]
    }

    fn solids_disc(&self, k: usize) -> &Disc {
        self.discs[k].get_or_init(|| {
            let p = disc_params(&andrews::table()[self.rows[k]], &self.spec, DTG_REF, 0.0);
            Disc::new(p).expect("table discs with validated spec values are valid")
        })
    }

    /// Draws system `i` (< n_systems); depends only on (seed, i) and the distributions.
    pub fn sample(&self, i: u64) -> Result<SystemDraw, SpecError> {
        let s = &self.spec;
        if i >= s.n_systems {
            return Err(invalid(
                "system index",
                i,
                format!("[0, n_systems = {})", s.n_systems),
            ));
        }
        let mut rng = Stream::new(s.seed, i);
        let m = &s.metallicity;
        let feh = loop {
            let z = m.mean + m.sigma * rng.normal();
            if z >= m.min && z <= m.max {
                break z;
            }
        };
        let dust_to_gas = m.solids.solar_dust_to_gas() * libm::pow(10.0, feh);
        let k = ((rng.uniform() * self.rows.len() as f64) as usize).min(self.rows.len() - 1);
        let row = &andrews::table()[self.rows[k]];
        let lifetime = loop {
            let t = -s.lifetime.mean * libm::log(rng.uniform_open0());
            if t <= s.lifetime.max {
                break t;
            }
        };
        let (wind_sigma_dot, wind_clamp) = self.curves[k].wind_for(lifetime);
        let disc = disc_params(row, s, dust_to_gas, wind_sigma_dot);

        let e = &s.embryos;
        let m_emb = e.mass * M_EARTH_MSUN;
        let spacing = e.hill_spacing * hill_factor(m_emb, s.star.mass);
        let solids = self.solids_disc(k);
        let ln_range = libm::log(e.a_max / e.a_min);
        let max_draws = e.max_attempts * s.n_embryos as u64;
        let mut embryos: Vec<SampledEmbryo> = Vec::with_capacity(s.n_embryos);
        let mut draws = 0u64;
        while embryos.len() < s.n_embryos {
            if draws == max_draws {
                return Err(SpecError::Placement {
                    system: i,
                    placed: embryos.len(),
                    wanted: s.n_embryos,
                    attempts: draws,
                });
            }
            draws += 1;
            let a = e.a_min * libm::exp(ln_range * rng.uniform());
            if embryos
                .iter()
                .any(|b| (a - b.a).abs() < spacing * 0.5 * (a + b.a))
            {
                continue;
            }
            let sigma_s = solids.local(a).map_or(0.0, |l| l.sigma_s) * (dust_to_gas / DTG_REF);
            let m_iso =
                isolation_mass(sigma_s, a * AU_CM, s.star.mass * M_SUN_G) / M_SUN_G / M_EARTH_MSUN;
            if m_iso <= e.mass {
                continue;
            }
            embryos.push(SampledEmbryo {
                a,
                e: e.e_max * rng.uniform(),
                inc: e.inc_max.to_radians() * rng.uniform(),
                node: 2.0 * PI * rng.uniform(),
                peri: 2.0 * PI * rng.uniform(),
                mean_anomaly: 2.0 * PI * rng.uniform(),
                mass: m_emb,
                m_iso,
            });
        }
        embryos.sort_by(|x, y| x.a.total_cmp(&y.a));
        Ok(SystemDraw {
            index: i,
            seed: s.seed,
            feh,
            dust_to_gas,
            disc_row: self.rows[k],
            disc_name: row.name.clone(),
            disc_mass: row.mass,
            sigma0: disc.sigma0(),
            r_cutoff: row.r_c,
            beta: row.gamma,
            lifetime,
            wind_sigma_dot,
            lifetime_expected: self.curves[k].lifetime_at(wind_sigma_dot),
            wind_clamp,
            disc,
            embryos,
            placement_draws: draws,
        })
    }
}

/// Draws system `i` of `spec` (validates the spec and builds the sampler each call; use
/// [`Population`] for many draws).
pub fn sample_system(spec: &PopulationSpec, i: u64) -> Result<SystemDraw, SpecError> {
    Population::new(spec)?.sample(i)
}

/// The random stream of one system: ChaCha8 seeded from the population seed
/// (`seed_from_u64`), stream number = system index. Uniforms are built from raw 64-bit
/// words here so the sequence does not depend on `rand`'s distribution code.
struct Stream(ChaCha8Rng);

impl Stream {
    fn new(seed: u64, i: u64) -> Stream {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        r.set_stream(i);
        Stream(r)
    }

    /// Uniform in [0, 1) on the 2⁻⁵³ grid.
    fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in (0, 1].
    fn uniform_open0(&mut self) -> f64 {
        1.0 - self.uniform()
    }

    /// Standard normal by Box–Muller (two uniforms per draw, cosine branch only).
    fn normal(&mut self) -> f64 {
        let u1 = self.uniform_open0();
        let u2 = self.uniform();
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * PI * u2)
    }
}

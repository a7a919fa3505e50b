//! Body setup [E17 §6.6.1–6.6.2], SI units: a 1-D hydrostatic profile of a
//! differentiated body (iron core + silicate mantle, each layer at constant
//! specific energy u = c_p T), equal-mass particles on a radially mapped
//! lattice, and damped relaxation. A body with a gas envelope gets a third, outer layer of
//! ideal H/He gas on an adiabat (μ = [`ENVELOPE_MU`], γ = [`ENVELOPE_GAMMA`]).
//!
//! The profile is found by shooting on the hydrostatic ODE in the mass
//! coordinate s = (m/M)^{1/3} (dr/dm = 1/(4πr²ρ), dp/dm = −Gm/(4πr⁴)) with
//! ρ = ρ(p, u) from the EOS, bisecting the central pressure until p = 0 at
//! m = M. This is the same equilibrium the thesis' damped Lagrangian 1-D code
//! converges to; the mass coordinate puts the core–mantle boundary on a grid
//! point, so the surface pressure is a continuous function of p_c.

use super::eos::{Eos, GammaLawGas, MaterialSpec, Tillotson, TillotsonMaterial, TILLOTSON_CP};
use super::hydro::{Gravity, HydroConfig, StepLimits};
use super::integrate::{Integrator, Sim, SimConfig};
use super::{Particles, SphError};
use crate::units::{G_SI, K_B_CGS, M_EARTH_KG, M_H_CGS};
use crate::vec3::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A differentiated body to build.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodySpec {
    /// Total mass (kg).
    pub mass: f64,
    /// Core mass fraction (0 ≤ f < 1; 0 = undifferentiated mantle only).
    pub core_fraction: f64,
    /// Core material.
    pub core: TillotsonMaterial,
    /// Mantle material.
    pub mantle: TillotsonMaterial,
    /// Core temperature (K); u = c_p T with c_p = 1000 J kg⁻¹ K⁻¹ [E17 (6.75)].
    pub t_core: f64,
    /// Mantle temperature (K).
    pub t_mantle: f64,
    /// Particle count requested.
    pub n_particles: usize,
    /// How the layers' specific internal energy follows from T.
    #[serde(default)]
    pub thermal: ThermalModel,
    /// Gas envelope on top of the mantle; None: a bare rocky body.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope: Option<GasEnvelope>,
}

/// Mean molecular weight of the envelope gas: the planet model's envelope gas
/// ([`crate::planet::envelope::eos::IdealGas`], solar H₂/He, X = 0.70, Y = 0.28), so a body
/// carries the same gas into SPH that its envelope structure was solved with.
pub const ENVELOPE_MU: f64 = 2.34;
/// Adiabatic index of the envelope gas: 7/5, molecular H₂ with rotation excited, as in the
/// planet model (decision H3).
pub const ENVELOPE_GAMMA: f64 = 1.4;

/// An ideal-gas envelope layer (mass fraction and temperature at its base).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GasEnvelope {
    /// Envelope mass over the body's total mass (0 < f < 0.5).
    pub fraction: f64,
    /// Temperature at the envelope's base (K); the layer above follows the adiabat.
    pub t_base: f64,
}

/// The envelope gas's equation of state (SWIFT id 0).
pub fn envelope_gas() -> MaterialSpec {
    MaterialSpec::IdealGas {
        gamma: ENVELOPE_GAMMA,
    }
}

/// Specific internal energy of the profile's layers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ThermalModel {
    /// u = c_p T, constant in each layer ([E17 (6.75)], [E17 ch. 8]).
    #[default]
    ConstantU,
    /// u = u_cold(ρ) + c_p T, with u_cold the Tillotson cold curve (the isentrope
    /// du/dρ = p/ρ² through ρ₀, u = 0), as WoMa builds Tillotson planets. Compressed
    /// interiors then hold their compression energy, so a release does not drive u to 0.
    ColdCurve,
}

impl BodySpec {
    /// An Earth-like differentiated body of `mass_earth` M⊕ with `n_particles` particles: a
    /// Tillotson iron core of 30 % of the mass under a dunite mantle, at 1800 K and 1500 K,
    /// u = c_p T in each layer, no envelope.
    pub fn earth_like(mass_earth: f64, n_particles: usize) -> BodySpec {
        BodySpec {
            mass: mass_earth * M_EARTH_KG,
            core_fraction: 0.3,
            core: TillotsonMaterial::Iron,
            mantle: TillotsonMaterial::Dunite,
            t_core: 1800.0,
            t_mantle: 1500.0,
            n_particles,
            thermal: ThermalModel::ConstantU,
            envelope: None,
        }
    }

    /// Check ranges; errors name the field.
    pub fn validate(&self) -> Result<(), SphError> {
        if !(self.mass > 1e15 && self.mass < 1e28) {
            return Err(SphError::invalid(
                "mass",
                self.mass,
                "1e15 < mass < 1e28 kg",
            ));
        }
        if !(0.0..0.95).contains(&self.core_fraction) {
            return Err(SphError::invalid(
                "core_fraction",
                self.core_fraction,
                "0 <= core_fraction < 0.95",
            ));
        }
        for (f, t) in [("t_core", self.t_core), ("t_mantle", self.t_mantle)] {
            if !(0.0..1e5).contains(&t) {
                return Err(SphError::invalid(f, t, "0 <= T < 1e5 K"));
            }
        }
        if let Some(env) = &self.envelope {
            if !(env.fraction > 0.0 && env.fraction < 0.5) {
                return Err(SphError::invalid(
                    "envelope.fraction",
                    env.fraction,
                    "0 < fraction < 0.5",
                ));
            }
            if !(env.t_base > 0.0 && env.t_base < 1e5) {
                return Err(SphError::invalid(
                    "envelope.t_base",
                    env.t_base,
                    "0 < T < 1e5 K",
                ));
            }
            if self.core_fraction + env.fraction >= 0.95 {
                return Err(SphError::invalid(
                    "envelope.fraction",
                    env.fraction,
                    "core_fraction + fraction < 0.95 (a mantle must remain)",
                ));
            }
        }
        if !(50..=10_000_000).contains(&self.n_particles) {
            return Err(SphError::invalid(
                "n_particles",
                self.n_particles as f64,
                "50 ..= 1e7",
            ));
        }
        Ok(())
    }

    /// Deterministic cache key of the relaxed body: FNV-1a of the canonical
    /// JSON of the spec (same parameters → same key on every node).
    pub fn cache_key(&self) -> String {
        let s = serde_json::to_string(self).expect("BodySpec serialises");
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in s.bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        format!("body-{h:016x}")
    }
}

/// Radial profile: shells from centre to surface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// Radius (m).
    pub r: Vec<f64>,
    /// Enclosed mass (kg).
    pub m: Vec<f64>,
    /// Density (kg m⁻³).
    pub rho: Vec<f64>,
    /// Pressure (Pa).
    pub p: Vec<f64>,
    /// Specific internal energy (J kg⁻¹).
    pub u: Vec<f64>,
    /// Material SWIFT id.
    pub mat: Vec<u32>,
    /// Outer radius (m).
    pub radius: f64,
    /// Core–mantle boundary radius (m).
    pub r_core: f64,
}

/// Tillotson cold curve u_cold(ρ) for ρ ≥ ρ₀ (0 below), tabulated by RK4 on
/// du/dρ = p(ρ, u)/ρ² from (ρ₀, 0) up to 20 ρ₀ (J kg⁻¹).
struct ColdCurve {
    rho0: f64,
    drho: f64,
    u: Vec<f64>,
}

impl ColdCurve {
    const STEPS: usize = 8000;

    fn new(e: &Tillotson) -> ColdCurve {
        let rho0 = e.par.rho0;
        let drho = 19.0 * rho0 / Self::STEPS as f64;
        let f = |rho: f64, u: f64| e.state(rho, u).p / (rho * rho);
        let mut u = vec![0.0];
        let mut uk = 0.0;
        for k in 0..Self::STEPS {
            let rho = rho0 + k as f64 * drho;
            let k1 = f(rho, uk);
            let k2 = f(rho + 0.5 * drho, uk + 0.5 * drho * k1);
            let k3 = f(rho + 0.5 * drho, uk + 0.5 * drho * k2);
            let k4 = f(rho + drho, uk + drho * k3);
            uk += drho / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            u.push(uk);
        }
        ColdCurve { rho0, drho, u }
    }

    fn eval(&self, rho: f64) -> f64 {
        if rho <= self.rho0 {
            return 0.0;
        }
        let x = (rho - self.rho0) / self.drho;
        let k = (x.floor() as usize).min(Self::STEPS - 1);
        let t = x - k as f64;
        self.u[k] + t * (self.u[k + 1] - self.u[k])
    }
}

/// One layer of the profile: its EOS and u(ρ).
enum Layer {
    /// Tillotson solid: u = c_p T (+ the cold curve).
    Solid {
        e: Tillotson,
        u_thermal: f64,
        cold: Option<ColdCurve>,
    },
    /// Ideal gas on the adiabat p ∝ ρ^γ through T = `t_base` at the layer's base pressure.
    Gas { gamma: f64, t_base: f64 },
}

impl Layer {
    fn new(m: TillotsonMaterial, t: f64, thermal: ThermalModel) -> Layer {
        let e = Tillotson::new(m);
        let cold = (thermal == ThermalModel::ColdCurve).then(|| ColdCurve::new(&e));
        Layer::Solid {
            e,
            u_thermal: TILLOTSON_CP * t,
            cold,
        }
    }

    fn swift_id(&self) -> u32 {
        match self {
            Layer::Solid { e, .. } => e.swift_id(),
            Layer::Gas { .. } => envelope_gas_id(),
        }
    }

    /// Specific internal energy at density ρ and pressure p (J kg⁻¹).
    fn u(&self, rho: f64, p: f64) -> f64 {
        match self {
            Layer::Solid {
                u_thermal, cold, ..
            } => u_thermal + cold.as_ref().map_or(0.0, |c| c.eval(rho)),
            Layer::Gas { gamma, .. } => p.max(0.0) / ((gamma - 1.0) * rho),
        }
    }

    /// ρ with p(ρ, u(ρ)) = p; `p_base` is the pressure at the layer's base (gas only).
    /// Solids: p is increasing in ρ on the compressed branch; `<=` keeps ρ(p) continuous at
    /// p = 0, where clamped pressures are flat. Gas: ρ = ρ_b (p/p_b)^{1/γ} with
    /// ρ_b = p_b μ m_u/(k_B T_b), floored at 1e-12 of p_b so the surface is a smooth function of
    /// the central pressure.
    fn rho(&self, p: f64, p_base: f64) -> f64 {
        match self {
            Layer::Solid { e, .. } => {
                let pr = |rho: f64| e.state(rho, self.u(rho, p)).p;
                let mut lo = 0.5 * e.par.rho0;
                let mut hi = 4.0 * e.par.rho0;
                while pr(hi) < p {
                    hi *= 2.0;
                }
                for _ in 0..80 {
                    let mid = 0.5 * (lo + hi);
                    if pr(mid) <= p {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                0.5 * (lo + hi)
            }
            Layer::Gas { gamma, t_base } => {
                // SI: p_b μ m_u/(k_B T) with m_u in kg and k_B in J K⁻¹.
                let rho_b = p_base * ENVELOPE_MU * (M_H_CGS * 1e-3) / (K_B_CGS * 1e-7 * t_base);
                rho_b * libm::pow((p / p_base).max(1e-12), 1.0 / gamma)
            }
        }
    }
}

/// SWIFT id of the envelope gas.
pub fn envelope_gas_id() -> u32 {
    GammaLawGas {
        gamma: ENVELOPE_GAMMA,
    }
    .swift_id()
}

/// Shells per body in the mass coordinate s = (m/M)^{1/3}.
const PROFILE_SHELLS: usize = 2000;

/// Integrate outward in s = (m/M)^{1/3} from central pressure `pc`: RK4 on
/// dr/ds = 3Ms²/(4πr²ρ), dp/ds = −3GM²s⁵/(4πr⁴), with the core–mantle (and
/// mantle–envelope) boundary on a grid point (s_c = f_core^{1/3}) so no step
/// straddles a density jump. Returns the pressure at s = 1 (the surface when it
/// is 0; negative when `pc` is too low) and the profile if `keep`.
fn shoot(spec: &BodySpec, layers: &[Layer], pc: f64, keep: bool) -> (f64, Option<Profile>) {
    let mm = spec.mass;
    let s_core = libm::cbrt(spec.core_fraction);
    let f_env = spec.envelope.map_or(0.0, |e| e.fraction);
    let s_env = libm::cbrt(1.0 - f_env);
    // Each layer gets at least 200 shells, however thin it is in s.
    let k_env = if f_env > 0.0 {
        ((PROFILE_SHELLS as f64 * (1.0 - s_env)).round() as usize).max(200)
    } else {
        0
    };
    let k_core = if spec.core_fraction > 0.0 {
        ((PROFILE_SHELLS as f64 * s_core).round() as usize).clamp(200, PROFILE_SHELLS - 200)
    } else {
        0
    };
    let mut segments = vec![
        (&layers[0], 0.0, s_core, k_core),
        (&layers[1], s_core, s_env, PROFILE_SHELLS - k_core),
    ];
    if let Some(gas) = layers.get(2) {
        segments.push((gas, s_env, 1.0, k_env));
    }
    let rhs = |l: &Layer, pb: f64, s: f64, r: f64, p: f64| -> (f64, f64) {
        let rho = l.rho(p.max(0.0), pb);
        let dr = 3.0 * mm * s * s / (4.0 * PI * r * r * rho);
        let dp = -3.0 * G_SI * mm * mm * s.powi(5) / (4.0 * PI * r.powi(4));
        (dr, dp)
    };
    let mut prof = Profile {
        r: vec![],
        m: vec![],
        rho: vec![],
        p: vec![],
        u: vec![],
        mat: vec![],
        radius: 0.0,
        r_core: 0.0,
    };
    let push = |prof: &mut Profile, l: &Layer, pb: f64, s: f64, r: f64, p: f64| {
        if keep {
            let rho = l.rho(p.max(0.0), pb);
            prof.r.push(r);
            prof.m.push(mm * s * s * s);
            prof.rho.push(rho);
            prof.p.push(p);
            prof.u.push(l.u(rho, p));
            prof.mat.push(l.swift_id());
        }
    };
    let (mut r, mut p) = (0.0f64, pc);
    let mut first = true;
    for (n_seg, (l, s0, s1, k)) in segments.into_iter().enumerate() {
        if k == 0 {
            continue;
        }
        // The gas adiabat is anchored at the pressure where its layer begins.
        let pb = p.max(f64::MIN_POSITIVE);
        let ds = (s1 - s0) / k as f64;
        for j in 0..k {
            let s = s0 + j as f64 * ds;
            if first {
                // Centre: ρ ≈ ρ_c on the first shell, r = s (3M/4πρ_c)^{1/3},
                // p = p_c − (2π/3) G ρ_c² r² (the regular series at r = 0).
                push(&mut prof, l, pb, 0.0, 0.0, pc);
                let rho_c = l.rho(pc, pb);
                r = ds * libm::cbrt(3.0 * mm / (4.0 * PI * rho_c));
                p = pc - 2.0 * PI / 3.0 * G_SI * rho_c * rho_c * r * r;
                first = false;
                push(&mut prof, l, pb, ds, r, p);
                continue;
            }
            let (k1r, k1p) = rhs(l, pb, s, r, p);
            let (k2r, k2p) = rhs(l, pb, s + 0.5 * ds, r + 0.5 * ds * k1r, p + 0.5 * ds * k1p);
            let (k3r, k3p) = rhs(l, pb, s + 0.5 * ds, r + 0.5 * ds * k2r, p + 0.5 * ds * k2p);
            let (k4r, k4p) = rhs(l, pb, s + ds, r + ds * k3r, p + ds * k3p);
            r += ds / 6.0 * (k1r + 2.0 * k2r + 2.0 * k3r + k4r);
            p += ds / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
            if !(r.is_finite() && p.is_finite()) {
                return (f64::NEG_INFINITY, None);
            }
            push(&mut prof, l, pb, s + ds, r, p);
        }
        if n_seg == 0 && s1 < 1.0 {
            prof.r_core = r;
        }
    }
    prof.radius = r;
    (p, keep.then_some(prof))
}

/// Hydrostatic profile for `spec`: the central pressure is bisected until
/// the pressure at the enclosed mass M is 0 to 1e-9 of the central pressure
/// (the mass is exact by construction of the mass coordinate).
pub fn hydrostatic_profile(spec: &BodySpec) -> Result<Profile, SphError> {
    spec.validate()?;
    let mut layers = vec![
        Layer::new(spec.core, spec.t_core, spec.thermal),
        Layer::new(spec.mantle, spec.t_mantle, spec.thermal),
    ];
    if let Some(env) = spec.envelope {
        layers.push(Layer::Gas {
            gamma: ENVELOPE_GAMMA,
            t_base: env.t_base,
        });
    }
    // Bracket the central pressure in log space.
    let (mut lo, mut hi) = (1e3f64, 1e14f64);
    if shoot(spec, &layers, hi, false).0 < 0.0 {
        return Err(SphError::NoConvergence(
            "hydrostatic profile (mass too large for EOS range)".into(),
        ));
    }
    for _ in 0..200 {
        let mid = libm::sqrt(lo * hi);
        if shoot(spec, &layers, mid, false).0 < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi / lo - 1.0 < 1e-14 {
            break;
        }
    }
    let (ps, prof) = shoot(spec, &layers, hi, true);
    let mut prof = prof.ok_or_else(|| SphError::NoConvergence("hydrostatic profile".into()))?;
    if ps.is_nan() || ps.abs() > 1e-9 * hi {
        return Err(SphError::NoConvergence(format!(
            "hydrostatic profile (surface pressure {ps} Pa, central {hi} Pa)"
        )));
    }
    // The last shell is the surface, p = 0 (its residual is below the tolerance above).
    if let Some(last) = prof.p.last_mut() {
        *last = 0.0;
    }
    Ok(prof)
}

fn interp(x: &[f64], y: &[f64], v: f64) -> f64 {
    let k = x.partition_point(|&a| a < v).clamp(1, x.len() - 1);
    let t = ((v - x[k - 1]) / (x[k] - x[k - 1])).clamp(0.0, 1.0);
    y[k - 1] + t * (y[k] - y[k - 1])
}

/// Equal-mass particles: an HCP lattice cut at r < 1 (spacing giving ≈ N
/// sites, decision S11), each site's radius mapped so that
/// the enclosed-mass fraction equals the lattice volume fraction (r_u³).
/// Ids start at `id0`. Positions in m, centred on the origin, at rest.
pub fn place_particles(spec: &BodySpec, prof: &Profile, eta: f64, id0: u64) -> Particles {
    let n = spec.n_particles as f64;
    let k = PI / (3.0 * 2f64.sqrt());
    let d = 2.0 * libm::cbrt(k / n);
    let mut sites = Vec::new();
    let nmax = (1.0 / d).ceil() as i64 + 2;
    let (dy, dz) = (d * 3f64.sqrt() / 2.0, d * (2.0f64 / 3.0).sqrt());
    for kz in -nmax * 2..=nmax * 2 {
        for jy in -nmax * 2..=nmax * 2 {
            for ix in -nmax..=nmax {
                let x = ix as f64 * d
                    + 0.5 * d * (jy.rem_euclid(2) as f64)
                    + 0.5 * d * (kz.rem_euclid(2) as f64);
                let y = jy as f64 * dy + dy / 3.0 * (kz.rem_euclid(2) as f64);
                let z = kz as f64 * dz;
                let p = [x, y, z];
                if dot(p, p) < 1.0 {
                    sites.push(p);
                }
            }
        }
    }
    // Mass coordinate of each site: equal masses, ordered by lattice radius.
    let mut order: Vec<usize> = (0..sites.len()).collect();
    order.sort_by(|&a, &b| {
        dot(sites[a], sites[a])
            .total_cmp(&dot(sites[b], sites[b]))
            .then(a.cmp(&b))
    });
    let na = sites.len();
    let mass = spec.mass / na as f64;
    let mut p = Particles::default();
    for (rank, &s) in order.iter().enumerate() {
        let x = sites[s];
        let ru = norm(x);
        // Enclosed mass at the particle centre: (rank + ½)/N of the total.
        let mfrac = (rank as f64 + 0.5) / na as f64;
        let r = interp(&prof.m, &prof.r, mfrac * spec.mass);
        let pos = if ru > 0.0 { scale(x, r / ru) } else { x };
        let rho = interp(&prof.r, &prof.rho, r);
        let u = interp(&prof.r, &prof.u, r);
        let f_env = spec.envelope.map_or(0.0, |e| e.fraction);
        let mat = if mfrac < spec.core_fraction {
            spec.core.swift_id()
        } else if mfrac < 1.0 - f_env {
            spec.mantle.swift_id()
        } else {
            envelope_gas_id()
        };
        p.push(
            pos,
            [0.0; 3],
            mass,
            eta * libm::cbrt(mass / rho),
            rho,
            u,
            mat,
            id0 + rank as u64,
        );
    }
    p
}

/// Simulation config for SI planetary runs with the body's materials.
pub fn planet_config(materials: &[TillotsonMaterial], softening: f64) -> SimConfig {
    let mut mats: Vec<MaterialSpec> = Vec::new();
    for &m in materials {
        let s = MaterialSpec::Tillotson { material: m };
        if !mats.contains(&s) {
            mats.push(s);
        }
    }
    SimConfig {
        hydro: HydroConfig {
            gravity: Gravity::Tree { theta: 0.7 },
            g: G_SI,
            softening: Some(softening),
            u_min: 1e3,
            ..HydroConfig::default()
        },
        limits: StepLimits::default(),
        integrator: Integrator::Leapfrog,
        materials: mats,
        dt_max: 1e4,
    }
}

/// Result of relaxation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Relaxed {
    /// Relaxed particles (at rest, centred).
    pub particles: Particles,
    /// Outer radius of the 1-D profile (m).
    pub radius: f64,
    /// Escape velocity √(2GM/R) (m s⁻¹).
    pub v_esc: f64,
    /// Damped time spent (s).
    pub t_relax: f64,
    /// 99th-percentile speed at the end, over v_esc.
    pub v99_over_vesc: f64,
    /// Gravitational softening used (m).
    pub softening: f64,
}

/// Mean smoothing length (same units as h).
pub fn mean_h(p: &Particles) -> f64 {
    p.h.iter().sum::<f64>() / p.len() as f64
}

/// 99th percentile of |v| over the condensed (non-gas) particles (m s⁻¹): a tenuous
/// envelope's outer edge keeps sloshing at a few per cent of v_esc long after the planet
/// beneath it has settled, and it is not what the relaxation has to bring to rest.
pub fn v_p99(p: &Particles) -> f64 {
    let gas = envelope_gas_id();
    let mut v: Vec<f64> = (0..p.len())
        .filter(|&i| p.mat[i] != gas)
        .map(|i| norm(p.vel[i]))
        .collect();
    v.sort_by(f64::total_cmp);
    v[(v.len() * 99 / 100).min(v.len() - 1)]
}

/// Build, place and relax a body: damped SPH with the energy equation off
/// ([E17 (6.78)]) with t_fric = the free-fall time 1/√(Gρ̄), until the
/// 99th-percentile speed falls below 1 % of v_esc after at least 3 t_fric,
/// then damping off for one more t_fric to confirm (envelope gas excluded from the
/// percentile, see [`v_p99`]). Returns an error if that
/// is not reached within 30 t_fric.
pub fn build_body(spec: &BodySpec) -> Result<Relaxed, SphError> {
    let prof = hydrostatic_profile(spec)?;
    let eta = HydroConfig::default().eta();
    let particles = place_particles(spec, &prof, eta, 0);
    let v_esc = libm::sqrt(2.0 * G_SI * spec.mass / prof.radius);
    let rho_mean = 3.0 * spec.mass / (4.0 * PI * prof.radius.powi(3));
    let t_ff = 1.0 / libm::sqrt(G_SI * rho_mean);
    let soft = mean_h(&particles);
    let mut cfg = planet_config(&[spec.core, spec.mantle], soft);
    if spec.envelope.is_some() {
        cfg.materials.push(envelope_gas());
    }
    cfg.hydro.energy_equation = false;
    cfg.hydro.t_fric = Some(t_ff);
    cfg.dt_max = 0.05 * t_ff;
    let mut sim = Sim::new(cfg, particles, 0.0)?;
    let mut t = 0.0;
    loop {
        t += t_ff;
        sim.run_until(t, |_| {});
        let v99 = v_p99(&sim.state.particles);
        if t >= 3.0 * t_ff && v99 < 0.01 * v_esc {
            break;
        }
        if t > 30.0 * t_ff {
            return Err(SphError::NoConvergence(format!(
                "relaxation (v99/v_esc = {:.3e})",
                v99 / v_esc
            )));
        }
    }
    let mut p = sim.state.particles.clone();
    // Re-centre and remove bulk motion exactly.
    let mtot: f64 = p.mass.iter().sum();
    let (mut com, mut vcm) = ([0.0; 3], [0.0; 3]);
    for i in 0..p.len() {
        com = axpy(com, p.mass[i] / mtot, p.pos[i]);
        vcm = axpy(vcm, p.mass[i] / mtot, p.vel[i]);
    }
    for i in 0..p.len() {
        p.pos[i] = sub(p.pos[i], com);
        p.vel[i] = sub(p.vel[i], vcm);
    }
    let v99 = v_p99(&p) / v_esc;
    Ok(Relaxed {
        particles: p,
        radius: prof.radius,
        v_esc,
        t_relax: t,
        v99_over_vesc: v99,
        softening: soft,
    })
}

/// Mass-weighted radius containing `frac` of the mass, about the COM (m).
pub fn mass_radius(p: &Particles, frac: f64) -> f64 {
    let mtot: f64 = p.mass.iter().sum();
    let mut com = [0.0; 3];
    for i in 0..p.len() {
        com = axpy(com, p.mass[i] / mtot, p.pos[i]);
    }
    let mut r: Vec<(f64, f64)> = (0..p.len())
        .map(|i| (norm(sub(p.pos[i], com)), p.mass[i]))
        .collect();
    r.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut acc = 0.0;
    for (ri, mi) in r {
        acc += mi;
        if acc >= frac * mtot {
            return ri;
        }
    }
    0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_gas_is_the_planet_models() {
        let g = crate::planet::envelope::eos::IdealGas::default();
        assert_eq!((g.mu, g.gamma), (ENVELOPE_MU, ENVELOPE_GAMMA));
    }

    /// A 0.5 M⊕ body with a 5 % H/He envelope: the gas layer holds exactly that mass, is
    /// hydrostatic, follows p = (γ − 1)ρu, starts at T = t_base and is continuous in pressure
    /// with the mantle; the particles carry the gas id in proportion, and the body relaxes.
    #[test]
    fn envelope_layer_is_an_ideal_gas_adiabat_on_the_mantle() {
        let spec = BodySpec {
            envelope: Some(GasEnvelope {
                fraction: 0.05,
                t_base: 2000.0,
            }),
            ..BodySpec::earth_like(0.5, 1000)
        };
        let prof = hydrostatic_profile(&spec).unwrap();
        let gas = envelope_gas_id();
        let k0 = prof.mat.iter().position(|&m| m == gas).unwrap();
        let m_env = spec.mass - prof.m[k0 - 1];
        assert!(
            (m_env / spec.mass - 0.05).abs() < 1e-9,
            "envelope mass {m_env}"
        );
        // The adiabat starts at the mantle's top pressure p_b with T = t_base there, and
        // p/ρ^γ stays that of the base through the layer.
        let t =
            |k: usize| prof.p[k] * ENVELOPE_MU * M_H_CGS * 1e-3 / (K_B_CGS * 1e-7 * prof.rho[k]);
        let p_b = prof.p[k0 - 1];
        let rho_b = p_b * ENVELOPE_MU * M_H_CGS * 1e-3 / (K_B_CGS * 1e-7 * 2000.0);
        let k_ad = p_b / libm::pow(rho_b, ENVELOPE_GAMMA);
        for k in k0..prof.r.len() - 1 {
            let ad = prof.p[k] / libm::pow(prof.rho[k], ENVELOPE_GAMMA);
            assert!((ad / k_ad - 1.0).abs() < 1e-9, "shell {k}: off the adiabat");
        }
        assert!(
            (t(k0) / 2000.0 - 1.0).abs() < 0.02,
            "T at the base = {}",
            t(k0)
        );
        let mut worst: f64 = 0.0;
        for k in k0 + 1..prof.r.len() - 20 {
            let eos = (ENVELOPE_GAMMA - 1.0) * prof.rho[k] * prof.u[k];
            assert!((eos / prof.p[k] - 1.0).abs() < 1e-9);
            let dpdr = (prof.p[k + 1] - prof.p[k - 1]) / (prof.r[k + 1] - prof.r[k - 1]);
            let g = G_SI * prof.m[k] * prof.rho[k] / (prof.r[k] * prof.r[k]);
            worst = worst.max((dpdr + g).abs() / g);
        }
        assert!(worst < 1e-2, "hydrostatic residual {worst}");
        // The adiabat cools outward.
        assert!(t(prof.r.len() - 30) < 0.5 * t(k0));
        let eta = HydroConfig::default().eta();
        let p = place_particles(&spec, &prof, eta, 0);
        let n_gas = p.mat.iter().filter(|&&m| m == gas).count();
        assert!((n_gas as f64 / p.len() as f64 - 0.05).abs() < 2.0 / p.len() as f64);
        let body = build_body(&spec).unwrap();
        assert!(
            body.v99_over_vesc < 0.05,
            "v99/v_esc = {}",
            body.v99_over_vesc
        );
        eprintln!(
            "0.5 M_E + 5 % envelope: R = {:.0} km (mantle top {:.0} km), {n_gas} gas particles, relaxed in {:.1} t_ff",
            prof.radius / 1e3,
            prof.r[k0 - 1] / 1e3,
            body.t_relax / (1.0 / libm::sqrt(G_SI * 3.0 * spec.mass / (4.0 * PI * prof.radius.powi(3))))
        );
    }

    #[test]
    fn earth_profile_is_hydrostatic_and_plausible() {
        let prof = hydrostatic_profile(&BodySpec::earth_like(1.0, 1000)).unwrap();
        eprintln!(
            "Earth (Til. Fe/dunite, 30% core): R = {:.0} km, R_core = {:.0} km, ρ_c = {:.0}, p_c = {:.1} GPa",
            prof.radius / 1e3,
            prof.r_core / 1e3,
            prof.rho[0],
            prof.p[0] / 1e9
        );
        // Earth-like radius and core radius for a Tillotson Fe/granite planet.
        assert!(
            prof.radius > 6.0e6 && prof.radius < 6.8e6,
            "R = {}",
            prof.radius
        );
        assert!(
            prof.r_core > 3.0e6 && prof.r_core < 3.7e6,
            "R_core = {}",
            prof.r_core
        );
        // Hydrostatic residual |dp/dr + Gmρ/r²| small relative to Gmρ/r².
        let mut worst: f64 = 0.0;
        for k in 10..prof.r.len() - 10 {
            if prof.mat[k - 1] != prof.mat[k + 1] {
                continue;
            }
            let dpdr = (prof.p[k + 1] - prof.p[k - 1]) / (prof.r[k + 1] - prof.r[k - 1]);
            let g = G_SI * prof.m[k] * prof.rho[k] / (prof.r[k] * prof.r[k]);
            worst = worst.max((dpdr + g).abs() / g);
        }
        assert!(worst < 1e-3, "hydrostatic residual {worst}");
    }

    /// The cold-curve thermal model: hydrostatic, exact mass, and u − c_p T
    /// follows du/dρ = p(ρ, u_cold)/ρ² along the profile (the Tillotson
    /// isentrope through ρ₀), to the accuracy of the shell spacing.
    #[test]
    fn cold_curve_profile_is_hydrostatic_and_isentropic() {
        let spec = BodySpec {
            mantle: TillotsonMaterial::Granite,
            t_core: 1500.0,
            thermal: ThermalModel::ColdCurve,
            ..BodySpec::earth_like(1.0, 1000)
        };
        let prof = hydrostatic_profile(&spec).unwrap();
        eprintln!(
            "Earth (Til. Fe/granite, cold curve + c_p T): R = {:.0} km, R_core = {:.0} km, p_c = {:.1} GPa, u_c = {:.3e}",
            prof.radius / 1e3,
            prof.r_core / 1e3,
            prof.p[0] / 1e9,
            prof.u[0]
        );
        assert!((prof.m[prof.m.len() - 1] / spec.mass - 1.0).abs() < 1e-12);
        let ut = TILLOTSON_CP * 1500.0;
        let mut worst_hs: f64 = 0.0;
        let mut worst_is: f64 = 0.0;
        for k in 10..prof.r.len() - 10 {
            if prof.mat[k - 1] != prof.mat[k + 1] {
                continue;
            }
            let dpdr = (prof.p[k + 1] - prof.p[k - 1]) / (prof.r[k + 1] - prof.r[k - 1]);
            let g = G_SI * prof.m[k] * prof.rho[k] / (prof.r[k] * prof.r[k]);
            worst_hs = worst_hs.max((dpdr + g).abs() / g);
            let e = Tillotson::new(if prof.mat[k] == 100 {
                TillotsonMaterial::Iron
            } else {
                TillotsonMaterial::Granite
            });
            if prof.rho[k - 1] > 1.05 * e.par.rho0 {
                let dudrho = (prof.u[k + 1] - prof.u[k - 1]) / (prof.rho[k + 1] - prof.rho[k - 1]);
                let want = e.state(prof.rho[k], prof.u[k] - ut).p / (prof.rho[k] * prof.rho[k]);
                worst_is = worst_is.max((dudrho / want - 1.0).abs());
            }
        }
        eprintln!(
            "cold curve: hydrostatic residual {worst_hs:.2e}, isentrope residual {worst_is:.2e}"
        );
        assert!(worst_hs < 1e-3, "hydrostatic residual {worst_hs}");
        assert!(worst_is < 1e-2, "isentrope residual {worst_is}");
        // Compression energy: well above c_p T at the centre, c_p T at the surface.
        assert!(prof.u[0] > 2.0 * ut && (prof.u[prof.u.len() - 1] - ut).abs() < 1e-6 * ut);
    }

    #[test]
    fn placement_conserves_mass_and_layers() {
        let spec = BodySpec::earth_like(1.0, 2000);
        let prof = hydrostatic_profile(&spec).unwrap();
        let p = place_particles(&spec, &prof, 1.14, 0);
        let na = p.len() as f64;
        assert!((na / 2000.0 - 1.0).abs() < 0.05, "N_a = {na}");
        let m: f64 = p.mass.iter().sum();
        assert!((m / spec.mass - 1.0).abs() < 1e-12);
        let core = p.mat.iter().filter(|&&x| x == 100).count() as f64 / na;
        assert!((core - 0.3).abs() < 1.0 / na + 1e-12);
        assert!(p.pos.iter().all(|&x| norm(x) <= prof.radius * (1.0 + 1e-9)));
        let a = BodySpec {
            n_particles: 2001,
            ..spec.clone()
        };
        assert_ne!(spec.cache_key(), a.cache_key());
        assert_eq!(
            spec.cache_key(),
            BodySpec::earth_like(1.0, 2000).cache_key()
        );
        assert!(BodySpec {
            core_fraction: 1.2,
            ..spec
        }
        .validate()
        .unwrap_err()
        .to_string()
        .contains("core_fraction"));
    }
}

#[cfg(test)]
mod stability {
    use super::*;

    /// Acceptance: a relaxed differentiated Earth-mass body stays in
    /// equilibrium for 10 dynamical times: radius change < 1 %, 99th-percentile
    /// speed < 1 % of v_esc.
    #[test]
    fn relaxed_earth_stays_in_equilibrium() {
        let spec = BodySpec::earth_like(1.0, 1500);
        let t0 = std::time::Instant::now();
        let body = build_body(&spec).unwrap();
        eprintln!(
            "relaxed N={} in {:.1} s wall, t_relax {:.0} s, v99/vesc {:.2e}",
            body.particles.len(),
            t0.elapsed().as_secs_f64(),
            body.t_relax,
            body.v99_over_vesc
        );
        let rho_mean = 3.0 * spec.mass / (4.0 * PI * body.radius.powi(3));
        let t_dyn = 1.0 / libm::sqrt(G_SI * rho_mean);
        let cfg = planet_config(&[spec.core, spec.mantle], body.softening);
        let r0 = mass_radius(&body.particles, 0.9);
        let mut sim = Sim::new(cfg, body.particles.clone(), 0.0).unwrap();
        let mut worst_v: f64 = 0.0;
        let mut worst_r: f64 = 0.0;
        for k in 1..=10 {
            sim.run_until(k as f64 * t_dyn, |_| {});
            worst_v = worst_v.max(v_p99(&sim.state.particles) / body.v_esc);
            worst_r = worst_r.max((mass_radius(&sim.state.particles, 0.9) / r0 - 1.0).abs());
        }
        eprintln!(
            "stability over 10 t_dyn ({:.0} s, {} steps, {:.1} s wall): max v99/vesc {:.2e}, max |ΔR90/R90| {:.2e}",
            10.0 * t_dyn,
            sim.state.step,
            t0.elapsed().as_secs_f64(),
            worst_v,
            worst_r
        );
        assert!(worst_v < 0.01, "v99/v_esc = {worst_v}");
        assert!(worst_r < 0.01, "ΔR/R = {worst_r}");
    }
}

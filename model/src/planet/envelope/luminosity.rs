//! Luminosity from the energy change over a formation step, (3.13)–(3.17), found
//! self-consistently (the thesis' remedy (a) [E17 §3.2]), and the core luminosity (2.23)
//! with [E17 (3.18)] corrected (decision E10). cgs; times in s.

use super::shooting::{solve_attached_near, solve_detached_with};
use super::{EnvelopeError, Params, Planet, Structure};
use crate::disc::Local;
use crate::units::G_CGS;
use serde::{Deserialize, Serialize};

/// Result of one envelope time step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// The new structure; its luminosity is −(E_tot(t+Δt) − E_tot(t))/Δt (erg s⁻¹).
    pub structure: Structure,
    /// Gas accretion rate (m_e(t+Δt) − m_e(t))/Δt, g s⁻¹.
    pub mdot_env: f64,
    /// Core luminosity L_acc + L_cont,core, erg s⁻¹ (diagnostic: already inside the
    /// envelope's luminosity [E17 §3.2]).
    pub core_luminosity: f64,
    /// Structure solves used by the ξ iteration.
    pub iterations: u32,
}

/// Core luminosity L_acc + L_cont,core in erg s⁻¹: (2.23) G m_c ṁ_c / r_c at the new state
/// plus [E17 (3.18)] corrected (decision E10),
/// L_cont = (3/5) G m_c² (1/r_c − 1/r'_c) / Δt with r'_c = r_c(t) ∛(m_c(t+Δt)/m_c(t)).
/// Masses in g, radii in cm, Δt in s.
pub fn core_luminosity(m_old: f64, r_old: f64, m_new: f64, r_new: f64, dt: f64) -> f64 {
    let mdot = (m_new - m_old) / dt;
    let l_acc = G_CGS * m_new * mdot / r_new;
    let r_prime = r_old * libm::cbrt(m_new / m_old);
    let l_cont = 0.6 * G_CGS * m_new * m_new * (1.0 / r_new - 1.0 / r_prime) / dt;
    l_acc + l_cont
}

/// For the detached phase: the envelope mass at t+Δt (g) and its accretion rate (g s⁻¹).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Detached {
    /// Envelope mass at t + Δt, g.
    pub envelope_mass: f64,
    /// ṁ_e entering the accretion shock (3.23), g s⁻¹.
    pub mdot_env: f64,
}

/// Advances the envelope over Δt (s) to the new core `planet` (mass and radius at t+Δt).
///
/// The luminosity of a trial is L = −(E′ − E_tot(t))/Δt with the energy guess
/// E′ = ξ G m_t²/r′ (3.16), r′ = r_out(t) ∛(m_t/m_t(t)) (3.17) when attached and the trial
/// radius itself when detached. ξ is iterated until the solved structure's E_tot (3.14)
/// equals the guess, so L is the true energy change: F(ξ) = E_tot r′/(G m_t²) − ξ = 0,
/// started at ξ(t) (3.15), a fixed-point step, then secant steps limited to 4× the last one,
/// switching to Brent as soon as a sign change brackets the root. Converged when the energy
/// mismatch is below 1e-4 of the energy change or 2 rtol |E_tot|; at most 30 solves, else [`EnvelopeError::LuminosityNotConverged`].
pub fn evolve(
    params: &Params,
    prev: &Structure,
    planet: &Planet,
    disc: &Local,
    dt: f64,
    detached: Option<Detached>,
) -> Result<Step, EnvelopeError> {
    super::check("dt", dt, dt > 0.0, "finite and > 0")?;
    let e_prev = prev.total_energy;
    let (m_prev, r_prev) = (prev.total_mass, prev.outer_radius);
    let solves = std::cell::Cell::new(0u32);
    // Each attached solve starts from the envelope mass of the last one (the previous step's
    // at first): successive ξ differ little, so the warm start brackets at once.
    let last_env = std::cell::Cell::new(prev.envelope_mass);
    let solve = |xi: f64| -> Result<(f64, Structure), EnvelopeError> {
        solves.set(solves.get() + 1);
        let r_guess = |m_t: f64, r_out: f64| match detached {
            None => r_prev * libm::cbrt(m_t / m_prev),
            Some(_) => r_out,
        };
        let lum =
            |m_t: f64, r_out: f64| -(xi * G_CGS * m_t * m_t / r_guess(m_t, r_out) - e_prev) / dt;
        let s = match detached {
            None => solve_attached_near(params, planet, disc, &lum, Some(last_env.get()))?,
            Some(d) => {
                solve_detached_with(params, planet, disc, d.envelope_mass, d.mdot_env, &lum)?
            }
        };
        last_env.set(s.envelope_mass);
        let rg = r_guess(s.total_mass, s.outer_radius);
        let f = s.total_energy * rg / (G_CGS * s.total_mass * s.total_mass) - xi;
        Ok((f, s))
    };
    // Converged when the energy mismatch |F| G m_t²/r′ is below 1e-4 of the energy change
    // (L to 1e-4) or at the integrator's own accuracy, 2 rtol |E_tot|.
    let converged = |f: f64, s: &Structure| {
        let scale = G_CGS * s.total_mass * s.total_mass
            / match detached {
                None => r_prev * libm::cbrt(s.total_mass / m_prev),
                Some(_) => s.outer_radius,
            };
        (f * scale).abs()
            <= (1e-4 * (s.total_energy - e_prev).abs())
                .max(2.0 * params.rtol * s.total_energy.abs())
    };
    let done = |s: Structure| {
        let core_luminosity = core_luminosity(
            prev.core_mass,
            prev.core_radius,
            planet.core_mass,
            planet.core_radius,
            dt,
        );
        Ok(Step {
            mdot_env: (s.envelope_mass - prev.envelope_mass) / dt,
            structure: s,
            core_luminosity,
            iterations: solves.get(),
        })
    };
    let x0 = prev.xi;
    let (f0, s0) = solve(x0)?;
    if converged(f0, &s0) {
        return done(s0);
    }
    let (mut xa, mut fa) = (x0, f0);
    let mut xb = x0 + f0;
    let mut last_change = f64::INFINITY;
    for _ in 0..30 {
        let (fb, sb) = solve(xb)?;
        if converged(fb, &sb) {
            return done(sb);
        }
        if (fa > 0.0) != (fb > 0.0) {
            // Bracketed: Brent on F, then one last solve at the root.
            let g = |x: f64| Ok::<f64, EnvelopeError>(solve(x)?.0);
            let xtol = params.rtol * xb.abs();
            let r = super::roots::brent(g, xa, xb, fa, fb, xtol, 0.0, 40)?;
            let (x, _) = r.ok_or(EnvelopeError::LuminosityNotConverged {
                iterations: solves.get(),
                last_change,
            })?;
            let (_, s) = solve(x)?;
            return done(s);
        }
        let step_prev = xb - xa;
        let mut step = -fb * (xb - xa) / (fb - fa);
        if !step.is_finite() {
            step = fb;
        }
        step = step.clamp(-4.0 * step_prev.abs(), 4.0 * step_prev.abs());
        last_change = (step / xb).abs();
        xa = xb;
        fa = fb;
        xb += step;
    }
    Err(EnvelopeError::LuminosityNotConverged {
        iterations: solves.get(),
        last_change,
    })
}

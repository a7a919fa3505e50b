//! Gas-accretion limits, [E17 (3.19)–(3.22)]. cgs, rates in g s⁻¹.

use crate::disc::Local;
use std::f64::consts::PI;

/// Accretion efficiency k_lub of (3.22): part of the gas flows past the planet (Lubow &
/// D'Angelo 2006; [E17 §3.2]).
pub const K_LUB: f64 = 0.9;

/// Disc mass flow (3.19) at the radius where `local` was taken, g s⁻¹, positive inward:
/// Ṁ = 3πν̃Σ + 6πr ∂(ν̃Σ)/∂r = 3πν̃Σ (1 + 2 ∂ln(ν̃Σ)/∂ln r). For the α disc ν̃ = α c_s²/Ω
/// ∝ T r^{3/2}, so ∂ln ν̃/∂ln r = ∂ln T/∂ln r + 3/2.
pub fn disc_flow(local: &Local) -> f64 {
    let nu_sigma = local.nu * local.sigma_g;
    // No gas (or NaN): no flow.
    if nu_sigma.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return 0.0;
    }
    let slope = local.dlnsigma_dlnr + local.dlnt_dlnr + 1.5;
    3.0 * PI * nu_sigma * (1.0 + 2.0 * slope)
}

/// Flow limit (3.20) from the flows (g s⁻¹, positive inward) at r₋ = a − r_H/2 and
/// r₊ = a + r_H/2: the outward flow inside plus the inward flow outside,
/// max(Ṁ(r₊), 0) − min(Ṁ(r₋), 0). The printed |min + max| lets the two cancel; the
/// reading (decision G8) is the sum of magnitudes.
pub fn flow_limit(flow_minus: f64, flow_plus: f64) -> f64 {
    flow_plus.max(0.0) - flow_minus.min(0.0)
}

/// Relative gas–planet speed for the Bondi limit (3.21), cm s⁻¹: the sound speed and the
/// Keplerian shear (3/2)Ω r_out across the envelope, in quadrature (the thesis does not give v_rel; decision G8).
pub fn relative_speed(c_s: f64, omega: f64, r_out: f64) -> f64 {
    let shear = 1.5 * omega * r_out;
    libm::sqrt(c_s * c_s + shear * shear)
}

/// Bondi limit (3.21), g s⁻¹: π r_out² ρ_disc v_rel, with r_out in cm, ρ in g cm⁻³ and
/// v_rel in cm s⁻¹.
pub fn bondi_limit(r_out: f64, rho_disc: f64, v_rel: f64) -> f64 {
    PI * r_out * r_out * rho_disc.max(0.0) * v_rel
}

/// Maximum gas accretion rate (3.22), g s⁻¹: k_lub max(Ṁ_Bondi, Ṁ_Flow).
pub fn max_rate(bondi: f64, flow: f64) -> f64 {
    K_LUB * bondi.max(flow)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn local(sigma: f64, nu: f64, dls: f64, dlt: f64) -> Local {
        Local {
            sigma_g: sigma,
            t_mid: 100.0,
            p_mid: 1.0,
            rho_mid: 1e-11,
            h: 1e12,
            c_s: 6e4,
            nu,
            dlnp_dlnr: dls + 0.5 * dlt - 1.5,
            dlnsigma_dlnr: dls,
            dlnt_dlnr: dlt,
            sigma_s: 1.0,
            e_p: 1e-3,
            i_p: 5e-4,
        }
    }

    #[test]
    fn steady_disc_flow_is_three_pi_nu_sigma() {
        // ν̃Σ independent of r (∂ln Σ/∂ln r = −(∂ln T/∂ln r + 3/2)): Ṁ = 3πν̃Σ exactly.
        let l = local(100.0, 1e15, -1.0, -0.5);
        assert!((disc_flow(&l) / (3.0 * PI * 1e17) - 1.0).abs() < 1e-14);
        // Steep outer decline (ν̃Σ ∝ r^−1): Ṁ = 3πν̃Σ (1 − 2) < 0, outward.
        let l = local(100.0, 1e15, -3.0, 0.5);
        assert!(disc_flow(&l) < 0.0);
        assert_eq!(disc_flow(&local(0.0, 1e15, 0.0, 0.0)), 0.0);
    }

    #[test]
    fn flow_limit_adds_flows_towards_the_planet() {
        // Inside flowing out (−2), outside flowing in (+3): 5, not |−2 + 3| = 1.
        assert_eq!(flow_limit(-2.0, 3.0), 5.0);
        // Both inward: only the outer flow reaches the planet.
        assert_eq!(flow_limit(4.0, 3.0), 3.0);
        assert_eq!(flow_limit(4.0, -1.0), 0.0);
        assert!((max_rate(1.0, 5.0) - 4.5).abs() < 1e-15);
    }

    #[test]
    fn bondi_limit_scales_with_area_density_and_speed() {
        let b = bondi_limit(1e11, 1e-11, 1e5);
        assert!((b / (PI * 1e22 * 1e-11 * 1e5) - 1.0).abs() < 1e-15);
        assert!((relative_speed(3.0, 1.0, 8.0 / 3.0) - 5.0).abs() < 1e-14);
    }
}

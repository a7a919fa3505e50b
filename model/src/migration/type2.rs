//! Type II migration: the planet follows the viscous inflow [E17 (3.36)], slowed when it
//! outweighs the local disc (Hasegawa & Ida 2013, [E17 (3.37)]). cgs in, s out.

/// Type II time scale τ_mig,2 = 2a²/(3ν) / min(1, 2π a² Σ_g/m_t), s; always inward
/// (> 0), +∞ without viscosity or gas. `a` in cm, `nu` in cm² s⁻¹, `sigma` in g cm⁻²,
/// `m_t` in g.
pub fn tau_mig(a: f64, nu: f64, sigma: f64, m_t: f64) -> f64 {
    let disc_mass = 2.0 * std::f64::consts::PI * a * a * sigma;
    let f = (disc_mass / m_t).min(1.0);
    if !(nu > 0.0 && f > 0.0) {
        return f64::INFINITY;
    }
    2.0 * a * a / (3.0 * nu) / f
}

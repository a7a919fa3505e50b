//! One common growth step of every planet in the disc, and the disc's step with their sinks.

use super::*;

/// Grows every planet over one common step of at most `dt` yr in `disc` as it is now, then
/// advances the disc with their sinks and gives each planet what the disc gave; returns the
/// step. A planet whose own step control accepts less shrinks the common step: all planets
/// restart from their states at the start, so every planet and the disc share one Δt.
pub(super) fn grow(
    params: &GrowthParams,
    disc: &mut Disc,
    planets: &mut [(String, Planet)],
    dt: f64,
    timing: &mut Timing,
) -> Result<f64, RunError> {
    let start = Instant::now();
    let m_star = disc.params().m_star;
    let mut dt = dt;
    let grown = loop {
        let mut next: Vec<Planet> = planets.iter().map(|(_, p)| p.clone()).collect();
        let mut common = true;
        for (k, p) in next.iter_mut().enumerate() {
            let taken = p
                .step(params, disc, None, dt)
                .map_err(|e| numerical(format!("planet {}: {e}", planets[k].0)))?;
            if taken < dt {
                dt = taken;
                common = false;
                break;
            }
        }
        if common {
            break next;
        }
    };
    let mut forcing = Forcing::default();
    for p in &grown {
        let f = p.forcing(m_star);
        forcing.gas.extend(f.gas);
        forcing.solids.extend(f.solids);
        forcing.stirrers.extend(f.stirrers);
    }
    timing.growth += start.elapsed().as_secs_f64();
    let start = Instant::now();
    let taken = disc.advance(dt, &forcing);
    timing.disc += start.elapsed().as_secs_f64();
    for (k, ((_, p), g)) in planets.iter_mut().zip(grown).enumerate() {
        let (core0, env0) = (p.m_core, p.m_env);
        *p = g;
        // Exactly what the disc gave: the budget closes even where it ran short.
        p.m_core = core0 + taken.solids_accreted[k] * M_SUN_G;
        p.m_env = env0 + taken.gas[k] * M_SUN_G;
    }
    Ok(dt)
}

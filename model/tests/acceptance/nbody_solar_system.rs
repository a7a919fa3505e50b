//! Outer Solar System over 1000 Jupiter periods: maximum |ΔE/E| sampled 1000 times.
use crate::common;

use model::nbody::IntegratorName;

const P_JUPITER: f64 = 11.862615;

fn max_error(integrator: IntegratorName, dt: Option<f64>) -> f64 {
    let mut s = common::shipped_scene("outer-solar-system.toml");
    s.nbody.integrator = integrator;
    s.nbody.dt = dt;
    s.nbody.energy_samples = Some(1000);
    assert!((s.t_end - 1000.0 * P_JUPITER).abs() < 1e-6);
    let run = common::run_scene(&s);
    let r = run.result();
    let e = r["max_energy_error"].as_f64().unwrap();
    eprintln!("{integrator:?} dt = {dt:?}: max |dE/E| over 1000 samples = {e:e}");
    e
}

#[test]
fn ias15_energy_at_machine_precision() {
    let e = max_error(IntegratorName::Ias15, None);
    assert!(e < 1e-14, "ias15 max |dE/E| = {e:e}");
}

#[test]
fn whfast_energy_at_dt_0_0123_pj() {
    let e = max_error(IntegratorName::Whfast, Some(0.0123 * P_JUPITER));
    assert!(e < 1e-6, "whfast max |dE/E| = {e:e}");
}

#[test]
fn hybrid_energy_at_dt_1e_3_pj() {
    let e = max_error(IntegratorName::Hybrid, Some(1e-3 * P_JUPITER));
    assert!(e < 3e-9, "hybrid max |dE/E| = {e:e}");
}

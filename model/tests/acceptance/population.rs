//! Monte Carlo initial conditions (issue 7): sample statistics of 10 000 draws, placement
//! constraints, reproducibility and spec validation; and a stress population of 200 sampled
//! systems (thesis placement, 10 embryos, 0.2–20 AU) formed over a short time: per system the
//! mass budget closes to 1e-10 relative, and no body ever has a negative mass or a
//! non-finite state.

use model::disc::Disc;
use model::population::calibration::{self, Clamp, Curve};
use model::population::scene::formation_table;
use model::population::stats::{
    chi_square, chi_square_p_value, ks_p_value, ks_statistic, normal_cdf,
};
use model::population::{
    andrews, isolation_mass, sample_system, Population, PopulationSpec, SolidsPair, SpecError,
    SystemDraw,
};
use model::scene::Scene;
use model::units::{AU_CM, M_EARTH_MSUN, M_SUN_G};
use rayon::prelude::*;
use serde_json::Value;
use std::sync::OnceLock;

/// Significance threshold of the goodness-of-fit tests: with a fixed seed the outcome is
/// deterministic; a correct sampler fails a test at this level with probability 1e-3.
const P_MIN: f64 = 1e-3;
const N: u64 = 10_000;

fn spec(n: u64) -> PopulationSpec {
    PopulationSpec::new("test", n, 0x5eed)
}

fn draws() -> &'static [SystemDraw] {
    static D: OnceLock<Vec<SystemDraw>> = OnceLock::new();
    D.get_or_init(|| {
        let pop = Population::new(&spec(N)).unwrap();
        (0..N).map(|i| pop.sample(i).unwrap()).collect()
    })
}

fn feh_cdf(s: &PopulationSpec, shift: f64) -> impl Fn(f64) -> f64 {
    let m = s.metallicity.clone();
    move |x| {
        let z = |v: f64| normal_cdf((v - m.mean - shift) / m.sigma);
        ((z(x) - z(m.min)) / (z(m.max) - z(m.min))).clamp(0.0, 1.0)
    }
}

#[test]
fn metallicity_follows_the_truncated_normal() {
    let s = spec(N);
    let mut x: Vec<f64> = draws().iter().map(|d| d.feh).collect();
    assert!(x
        .iter()
        .all(|&v| v >= s.metallicity.min && v <= s.metallicity.max));
    let d = ks_statistic(&mut x, feh_cdf(&s, 0.0));
    let p = ks_p_value(d, x.len());
    eprintln!("KS [Fe/H]: n = {}, D = {d:.5}, p = {p:.3}", x.len());
    assert!(p > P_MIN, "KS [Fe/H]: D = {d}, p = {p}");
    // The test has power: a 0.02 dex shift of the target (0.09 σ) is rejected.
    let d = ks_statistic(&mut x, feh_cdf(&s, 0.02));
    assert!(
        ks_p_value(d, x.len()) < P_MIN,
        "shifted target accepted: D = {d}"
    );
    for dr in draws() {
        let want = s.metallicity.solids.solar_dust_to_gas() * 10f64.powf(dr.feh);
        assert!((dr.dust_to_gas / want - 1.0).abs() < 1e-14);
        assert_eq!(dr.disc.dust_to_gas, dr.dust_to_gas);
    }
}

#[test]
fn solids_use_one_consistent_pair() {
    // Issue 17 item 6: the thesis pair by default (f_D/G,⊙ = 0.01, ×1 inside and ×4 outside
    // the ice line), Lodders' 0.0149 with ×¼ / ×1 on request, never 0.0149 with ×1 / ×4.
    let mut s = spec(4);
    for (solids, dtg, inside, outside) in [
        (SolidsPair::Thesis, 0.01, 1.0, 4.0),
        (SolidsPair::Lodders, 0.0149, 0.25, 1.0),
    ] {
        s.metallicity.solids = solids;
        let d = Population::new(&s).unwrap().sample(0).unwrap();
        assert!((d.dust_to_gas / (dtg * 10f64.powf(d.feh)) - 1.0).abs() < 1e-14);
        assert_eq!(
            (d.disc.ice_factor_inside, d.disc.ice_factor_outside),
            (inside, outside)
        );
        let disc = Disc::new(d.disc.clone()).unwrap();
        let ice = disc.ice_line_initial().unwrap();
        let p = disc.profile();
        let i = p.r.iter().position(|&r| r > 0.5 * ice && r > 0.1).unwrap();
        let got = p.sigma_s[i] / p.sigma_g[i];
        assert!(
            (got / (d.dust_to_gas * inside) - 1.0).abs() < 1e-12,
            "{solids:?}: {got}"
        );
    }
}

#[test]
fn lifetimes_follow_the_capped_exponential() {
    let s = spec(N);
    let (mean, max) = (s.lifetime.mean, s.lifetime.max);
    let cdf = |t: f64| (1.0 - (-t / mean).exp()) / (1.0 - (-max / mean).exp());
    let mut x: Vec<f64> = draws().iter().map(|d| d.lifetime).collect();
    assert!(x.iter().all(|&t| (0.0..=max).contains(&t)));
    let d = ks_statistic(&mut x, cdf);
    let p = ks_p_value(d, x.len());
    eprintln!("KS lifetime: n = {}, D = {d:.5}, p = {p:.3}", x.len());
    assert!(p > P_MIN, "KS lifetime: D = {d}, p = {p}");
    // Power: a 5 % longer mean is rejected.
    let wrong = |t: f64| (1.0 - (-t / (1.05 * mean)).exp()) / (1.0 - (-max / (1.05 * mean)).exp());
    let d = ks_statistic(&mut x, wrong);
    assert!(ks_p_value(d, x.len()) < P_MIN);
}

#[test]
fn disc_rows_are_uniform_and_sigma0_follows_3_2() {
    let table = andrews::table();
    let mut counts = vec![0u64; table.len()];
    for d in draws() {
        counts[d.disc_row] += 1;
        let row = &table[d.disc_row];
        assert_eq!(
            (d.disc_mass, d.beta, d.r_cutoff),
            (row.mass, row.gamma, row.r_c)
        );
        assert_eq!(d.disc_name, row.name);
        assert_eq!(d.sigma0, d.disc.sigma0());
        assert_eq!(d.disc.mass, row.mass);
    }
    let expected = vec![N as f64 / table.len() as f64; table.len()];
    let chi2 = chi_square(&counts, &expected);
    let p = chi_square_p_value(chi2, table.len() - 1);
    eprintln!("χ² disc rows {counts:?}: {chi2:.3} (8 dof), p = {p:.3}");
    assert!(p > P_MIN, "χ² disc rows {counts:?}: {chi2}, p = {p}");
    // Power: a table missing one row is rejected.
    let skewed: Vec<f64> = (0..table.len())
        .map(|k| {
            if k == 0 {
                0.0
            } else {
                N as f64 / (table.len() - 1) as f64
            }
        })
        .map(|e: f64| e.max(1e-9))
        .collect();
    assert!(chi_square_p_value(chi_square(&counts, &skewed), table.len() - 1) < P_MIN);
    // Without the transition discs only the 6 others are drawn.
    let mut s = spec(200);
    s.disc.transition_discs = false;
    let pop = Population::new(&s).unwrap();
    assert_eq!(pop.rows().len(), 6);
    for i in 0..200 {
        assert!(!table[pop.sample(i).unwrap().disc_row].transition);
    }
}

#[test]
fn embryos_are_hill_separated_isolated_and_in_range() {
    let s = spec(N);
    let m_emb = s.embryos.mass * M_EARTH_MSUN;
    // Mutual Hill radius with both embryo masses, (2.15) with m₁ + m₂.
    let k = (2.0 * m_emb / 3.0_f64).cbrt();
    let mut min_sep = f64::INFINITY;
    for d in draws() {
        assert_eq!(d.embryos.len(), s.n_embryos);
        for e in &d.embryos {
            assert!(e.a >= s.embryos.a_min && e.a <= s.embryos.a_max);
            assert!(e.m_iso > s.embryos.mass, "{}: m_iso {}", d.index, e.m_iso);
            assert_eq!(e.mass, m_emb);
            assert!((0.0..=s.embryos.e_max).contains(&e.e));
            assert!((0.0..=s.embryos.inc_max.to_radians()).contains(&e.inc));
            for ang in [e.node, e.peri, e.mean_anomaly] {
                assert!((0.0..2.0 * std::f64::consts::PI).contains(&ang));
            }
        }
        for w in d.embryos.windows(2) {
            let r_h = k * 0.5 * (w[0].a + w[1].a);
            let sep = (w[1].a - w[0].a) / r_h;
            assert!(sep >= 10.0, "system {}: {sep} r_H", d.index);
            min_sep = min_sep.min(sep);
        }
    }
    eprintln!("smallest embryo separation over {N} systems: {min_sep:.4} mutual Hill radii");
    assert!(min_sep < 12.0, "the constraint never binds: {min_sep}");
    // Independent check of m_iso with each draw's own disc (first 12 systems).
    for d in &draws()[..12] {
        let disc = Disc::new(d.disc.clone()).unwrap();
        for e in &d.embryos {
            let sig = disc.local(e.a).unwrap().sigma_s;
            let m = isolation_mass(sig, e.a * AU_CM, M_SUN_G) / M_SUN_G / M_EARTH_MSUN;
            assert!((m / e.m_iso - 1.0).abs() < 1e-9, "{} vs {}", m, e.m_iso);
        }
    }
    // The rejection depletes the inner disc: fewer embryos inside 1 AU than log-uniform.
    let inner = draws()
        .iter()
        .flat_map(|d| &d.embryos)
        .filter(|e| e.a < 1.0)
        .count() as f64;
    let total = (N as usize * s.n_embryos) as f64;
    let log_uniform = (1.0f64 / 0.2).ln() / (20.0f64 / 0.2).ln();
    assert!(
        inner / total < log_uniform,
        "{} vs {log_uniform}",
        inner / total
    );
}

#[test]
fn isolation_mass_is_the_annulus_fixed_point() {
    // m = 2πa · 2C r_H(m) · Σ_s with r_H = a (m/3M★)^⅓ and C = 2√3 (Lissauer 1993).
    let (sig, a, ms) = (7.0, 5.2 * AU_CM, M_SUN_G);
    let c = 2.0 * 3f64.sqrt();
    let mut m = 1e25;
    for _ in 0..200 {
        m = 2.0 * std::f64::consts::PI * a * 2.0 * c * a * (m / (3.0 * ms)).cbrt() * sig;
    }
    assert!((isolation_mass(sig, a, ms) / m - 1.0).abs() < 1e-12);
}

#[test]
fn wind_rates_invert_the_shipped_calibration() {
    let pop = Population::new(&spec(1)).unwrap();
    let mut inside = 0;
    for d in draws() {
        let k = pop.rows().iter().position(|&r| r == d.disc_row).unwrap();
        let c: &Curve = pop.curve(k);
        assert_eq!(d.disc.wind_sigma_dot, d.wind_sigma_dot);
        match d.wind_clamp {
            Clamp::None => {
                inside += 1;
                assert!((d.lifetime_expected / d.lifetime - 1.0).abs() < 1e-9);
            }
            Clamp::Long => assert!(d.lifetime >= d.lifetime_expected),
            Clamp::Short => assert!(d.lifetime <= d.lifetime_expected),
        }
        assert_eq!(c.lifetime_at(d.wind_sigma_dot), d.lifetime_expected);
    }
    assert!(
        inside > N / 2,
        "only {inside} lifetimes inside the calibration grid"
    );
    // Every row has a curve, lifetimes fall with wind, and the grid data are this model's.
    for (k, &row) in pop.rows().iter().enumerate() {
        let c = pop.curve(k);
        assert!(c.lifetime.windows(2).all(|w| w[1] < w[0]), "row {row}");
    }
    let g = calibration::shipped();
    assert!(g
        .iter()
        .all(|p| p.alpha == 2e-3 && p.m_star == 1.0 && p.r_in == 0.1));
}

#[test]
fn a_system_depends_only_on_seed_and_index() {
    let bytes = |d: &SystemDraw| serde_json::to_string(d).unwrap();
    let small = Population::new(&spec(10)).unwrap();
    let large = Population::new(&spec(100_000)).unwrap();
    for i in [0, 3, 9] {
        let a = bytes(&small.sample(i).unwrap());
        assert_eq!(a, bytes(&large.sample(i).unwrap()), "system {i}");
        assert_eq!(a, bytes(&sample_system(&spec(10), i).unwrap()));
        assert_eq!(a, bytes(&draws()[i as usize]));
        // Round trip through JSON is exact.
        let back: SystemDraw = serde_json::from_str(&a).unwrap();
        assert_eq!(bytes(&back), a);
    }
    assert_ne!(bytes(&draws()[1]), bytes(&draws()[2]));
    let mut other = spec(10);
    other.seed += 1;
    assert_ne!(
        bytes(&sample_system(&other, 1).unwrap()),
        bytes(&draws()[1])
    );
    assert!(matches!(
        small.sample(10),
        Err(SpecError::Invalid(ref e)) if e.field == "system index"
    ));
    // Embryos are drawn last: changing their number leaves the disc draw alone.
    let mut fewer = spec(10);
    fewer.n_embryos = 3;
    let f = sample_system(&fewer, 4).unwrap();
    let d = &draws()[4];
    assert_eq!(
        (f.feh, f.lifetime, f.disc_row),
        (d.feh, d.lifetime, d.disc_row)
    );
}

#[test]
fn example_spec_parses_and_round_trips() {
    let text = include_str!("../../../deploy/populations/example.toml");
    let s = PopulationSpec::from_toml_str(text).unwrap();
    let mut want = PopulationSpec::new("example", 100, 42);
    assert_eq!(s, want);
    assert_eq!(
        PopulationSpec::from_toml_str(&s.to_toml_string()).unwrap(),
        s
    );
    want.t_end = Some(2e7);
    assert_eq!(
        PopulationSpec::from_toml_str(&want.to_toml_string()).unwrap(),
        want
    );
    // Only the three required keys.
    let min = PopulationSpec::from_toml_str("name = \"m\"\nn_systems = 5\nseed = 1\n").unwrap();
    assert_eq!(min, PopulationSpec::new("m", 5, 1));
}

#[test]
fn bad_specs_name_the_field_value_and_range() {
    let base = "name = \"x\"\nn_systems = 5\nseed = 1\n";
    let err = |extra: &str| {
        PopulationSpec::from_toml_str(&format!("{base}{extra}"))
            .unwrap_err()
            .to_string()
    };
    let m = err("[embryos]\na_min = 0.05\n");
    assert!(
        m.contains("embryos.a_min") && m.contains("0.05") && m.contains("disc.r_in"),
        "{m}"
    );
    let m = err("[metallicity]\nsigma = -0.1\n");
    assert!(
        m.contains("metallicity.sigma") && m.contains("-0.1") && m.contains("(0, 2]"),
        "{m}"
    );
    let m = err("[disc]\nalpha = 3e-3\n");
    assert!(
        m.contains("disc.alpha") && m.contains("0.003") && m.contains("calibrat"),
        "{m}"
    );
    let m = err("[lifetime]\nmean = 1.0\n");
    assert!(
        m.contains("lifetime.mean") && m.contains("[1e4, 1e8]"),
        "{m}"
    );
    let m = err("n_embryos = 400\n");
    assert!(
        m.contains("n_embryos") && m.contains("400") && m.contains("packing"),
        "{m}"
    );
    let m = err("colision_model = \"merge\"\n");
    assert!(m.contains("colision_model"), "{m}");
    let m = err("collision_model = \"glue\"\n");
    assert!(m.contains("glue"), "{m}");
    let m = PopulationSpec::from_toml_str("name = \"a b\"\nn_systems = 5\nseed = 1\n")
        .unwrap_err()
        .to_string();
    assert!(m.contains("name") && m.contains("a b"), "{m}");
    let m = PopulationSpec::from_toml_str("name = \"a\"\nn_systems = 0\nseed = 1\n")
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("n_systems") && m.contains("[1, 10000000]"),
        "{m}"
    );
}

#[test]
fn placement_that_cannot_succeed_stops_with_an_error() {
    // A 5 M_earth embryo exceeds the isolation mass almost everywhere inside 1 AU.
    let mut s = spec(3);
    s.embryos.a_min = 0.15;
    s.embryos.a_max = 0.3;
    s.embryos.mass = 5.0;
    s.n_embryos = 2;
    s.embryos.max_attempts = 50;
    match sample_system(&s, 0) {
        Err(SpecError::Placement {
            attempts, wanted, ..
        }) => assert_eq!((attempts, wanted), (100, 2)),
        other => panic!("expected a placement error, got {other:?}"),
    }
}

// ---------------------------------------------------------------- stress population

const N_STRESS: u64 = 200;
/// yr: a few hundred formation steps' worth of the innermost orbits.
const T_END: f64 = 300.0;

/// What is wrong with one finished system, if anything.
fn problems(i: u64, result: &Value) -> Vec<String> {
    let mut out = Vec::new();
    let err = result["budget"]["relative_error"].as_f64();
    if !err.is_some_and(|e| e <= 1e-10) {
        out.push(format!("system {i}: mass budget error {err:?}"));
    }
    for p in result["planets"].as_array().into_iter().flatten() {
        for key in ["m_core", "m_env", "a", "e", "inc", "radius", "t"] {
            let v = p[key].as_f64();
            let ok = match key {
                "m_core" | "m_env" => v.is_some_and(|x| x >= 0.0 && x.is_finite()),
                _ => v.is_some_and(f64::is_finite),
            };
            if !ok {
                out.push(format!(
                    "system {i} body {}: {key} = {:?}",
                    p["name"], p[key]
                ));
            }
        }
    }
    out
}

#[test]
fn two_hundred_systems_close_their_mass_budget_with_finite_non_negative_masses() {
    let mut spec = PopulationSpec::new("stress", N_STRESS, 0x57e55);
    spec.t_end = Some(T_END);
    let pop = Population::new(&spec).unwrap();
    let found: Vec<String> = (0..N_STRESS)
        .into_par_iter()
        .flat_map_iter(|i| {
            let draw = pop.sample(i).unwrap();
            let scene = Scene::from_toml_value(formation_table(&spec, &draw)).unwrap();
            let mut run = scene.start();
            // Check the state every slice, not only at the end: a transient NaN must show.
            let mut seen = Vec::new();
            loop {
                match run.advance(20_000) {
                    Ok(p) => {
                        seen.extend(problems(i, &run.result()));
                        if p.done || !seen.is_empty() {
                            break;
                        }
                    }
                    Err(e) => {
                        seen.push(format!("system {i}: run error {e}"));
                        break;
                    }
                }
            }
            seen
        })
        .collect();
    assert!(
        found.is_empty(),
        "{} problems:\n{}",
        found.len(),
        found.join("\n")
    );
}

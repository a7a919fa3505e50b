//! Acceptance tests of issue 5 for the whole disc.

use super::lbp::l1_errors;
use super::viscous::Scheme;
use super::*;
use crate::units::AU_CM;

/// LBP L1 bound at the default resolution (50 cells per decade, as the default disc grid
/// 0.1–1000 AU with 200 cells) and a step of t_s/1000, at t = t_s, 4 t_s, 16 t_s.
const LBP_DEFAULT_BOUND: f64 = 1e-3;

#[test]
fn lbp_default_resolution_error_is_bounded() {
    let e = l1_errors(50, 1000, &[1.0, 4.0, 16.0], Scheme::TrBdf2);
    println!("LBP default L1 = {e:?}");
    for (k, &x) in e.iter().enumerate() {
        assert!(x < LBP_DEFAULT_BOUND, "time {k}: L1 = {x:e}");
    }
}

#[test]
fn lbp_converges_at_second_order_in_space_and_time() {
    // Space: fine steps so the spatial error dominates.
    let res = [10usize, 20, 40];
    let es: Vec<f64> = res
        .iter()
        .map(|&n| l1_errors(n, 400, &[1.0], Scheme::TrBdf2)[0])
        .collect();
    for w in es.windows(2) {
        let order = libm::log2(w[0] / w[1]);
        assert!(order > 1.7, "spatial order {order} from {es:?}");
    }
    // Time: self-convergence on a fixed grid (the spatial error cancels).
    let grid = 20;
    let runs: Vec<f64> = [5usize, 10, 20, 640]
        .iter()
        .map(|&s| l1_errors(grid, s, &[2.0], Scheme::TrBdf2)[0])
        .collect();
    let reference = runs[3];
    let diffs: Vec<f64> = runs[..3].iter().map(|e| (e - reference).abs()).collect();
    let o1 = libm::log2(diffs[0] / diffs[1]);
    let o2 = libm::log2(diffs[1] / diffs[2]);
    assert!(
        o1 > 1.5 && o2 > 1.5,
        "temporal orders {o1} {o2} from {runs:?}"
    );
}

fn all_sinks() -> Forcing {
    Forcing {
        gas: vec![
            GasSink {
                r: 1.0,
                half_width: 0.1,
                rate: 1e-8,
            },
            GasSink {
                r: 5.2,
                half_width: 0.6,
                rate: 1e-7,
            },
        ],
        solids: vec![SolidSink {
            r: 5.2,
            half_width: 0.6,
            accretion_rate: 1e-9,
            ejection_rate: 1e-10,
        }],
        stirrers: vec![Stirrer {
            a: 5.2,
            mass: 3e-5,
            half_width_hill: 4.0,
        }],
    }
}

#[test]
fn mass_budget_closes_with_all_sinks_active() {
    let p = DiscParams {
        euv_photon_rate: 1e41,
        wind_sigma_dot: 2.83e-7,
        ..DiscParams::default()
    };
    let mut d = Disc::new(p).unwrap();
    let f = all_sinks();
    let mut worst: f64 = 0.0;
    let mut taken_gas = 0.0;
    while !d.dispersed() && d.time() < 2e7 {
        let t = d.advance(1e4, &f);
        taken_gas += t.gas.iter().sum::<f64>();
        worst = worst.max(d.budget().relative_error());
    }
    let b = d.budget();
    assert!(worst < 1e-12, "budget error {worst:e}");
    assert!(b.accreted_by_star > 0.0 && b.photoevaporated_external > 0.0);
    assert!(b.photoevaporated_internal > 0.0 && b.accreted_by_planets > 0.0);
    assert!((taken_gas / b.accreted_by_planets - 1.0).abs() < 1e-10);
    let s = d.solids_budget();
    let serr = (s.disc + s.accreted_by_planets + s.ejected - s.initial).abs() / s.initial;
    assert!(serr < 1e-12, "solids budget error {serr:e}");
    assert!(s.accreted_by_planets > 0.0 && s.ejected > 0.0);
}

#[test]
fn stress_drained_disc_stays_non_negative_and_reports_a_lifetime() {
    let p = DiscParams {
        wind_sigma_dot: 2.83e-5,
        euv_photon_rate: 1e43,
        ..DiscParams::default()
    };
    let mut d = Disc::new(p).unwrap();
    let greedy = Forcing {
        gas: vec![GasSink {
            r: 3.0,
            half_width: 2.9,
            rate: 1e-3,
        }],
        solids: vec![SolidSink {
            r: 3.0,
            half_width: 2.9,
            accretion_rate: 1e-2,
            ejection_rate: 1e-2,
        }],
        stirrers: vec![Stirrer {
            a: 3.0,
            mass: 1e-3,
            half_width_hill: 4.0,
        }],
    };
    while !d.dispersed() && d.time() < 1e7 {
        d.advance(1e3, &greedy);
        let pr = d.profile();
        assert!(pr.sigma_g.iter().all(|&s| s >= 0.0 && s.is_finite()));
        assert!(pr.sigma_s.iter().all(|&s| s >= 0.0 && s.is_finite()));
        assert!(pr.t_mid.iter().all(|&t| t.is_finite() && t >= 10.0));
        for r in [0.2, 1.0, 3.0, 30.0] {
            let l = d.local(r).unwrap();
            assert!(l.e_p.is_finite() && l.i_p.is_finite() && l.nu.is_finite());
        }
    }
    let life = d
        .lifetime()
        .expect("a drained disc must report its lifetime");
    assert!(life > 0.0 && life < 1e7, "lifetime {life}");
    assert!(d.budget().relative_error() < 1e-12);
    assert!(d.gas_mass() < DISPERSAL_MASS);
}

/// Minimum-mass-solar-nebula-like disc: β = 1.5 in (3.1) gives Σ ∝ r^-1.5 as in Hayashi
/// (1981), with Σ(1 AU) ≈ 1700 g cm⁻² for M = 0.016 M_sun and r_cutoff = 30 AU.
fn mmsn() -> DiscParams {
    DiscParams {
        mass: 0.016,
        beta: 1.5,
        r_cutoff: 30.0,
        ..DiscParams::default()
    }
}

#[test]
fn mmsn_midplane_temperature_and_ice_line_are_plausible() {
    let d = Disc::new(mmsn()).unwrap();
    let l = d.local(1.0).unwrap();
    assert!(
        l.sigma_g > 1000.0 && l.sigma_g < 2500.0,
        "Σ(1 AU) = {}",
        l.sigma_g
    );
    // Published midplane T at 1 AU: 280 K for the passive MMSN (Hayashi 1981) up to
    // several hundred K for viscously heated discs accreting 1e-8–1e-7 M_sun/yr
    // (Bell et al. 1997; Garaud & Lin 2007): 150–1000 K.
    assert!(l.t_mid > 150.0 && l.t_mid < 1000.0, "T(1 AU) = {}", l.t_mid);
    // Ice line 1–10 AU for such discs (Hayashi 1981: 2.7 AU; Garaud & Lin 2007 and
    // Oka et al. 2011: ~1–5 AU for 1e-9–1e-7 M_sun/yr, further out in younger discs).
    let a = d.ice_line_initial().unwrap();
    assert!(a > 1.0 && a < 10.0, "ice line {a} AU");
    // Local conditions are self-consistent.
    assert!((l.h / (l.c_s / d.thermal.omega(AU_CM)) - 1.0).abs() < 1e-12);
    assert!(l.dlnp_dlnr < 0.0 && l.dlnsigma_dlnr < 0.0 && l.dlnt_dlnr < 0.0);
}

#[test]
fn thesis_disc_lives_a_few_myr() {
    // α = 2e-3 (thesis) and Σ̇_wind = 2.83e-6 g cm⁻² yr⁻¹ beyond 5 AU (1e-6 M_sun/yr over
    // 5–1000 AU, the order of the NGPPS wind rates, Emsenhuber et al. (2021)).
    let p = DiscParams {
        wind_sigma_dot: 2.83e-6,
        ..DiscParams::default()
    };
    let mut d = Disc::new(p).unwrap();
    while !d.dispersed() && d.time() < 2e7 {
        d.advance(1e5, &Forcing::default());
    }
    let life = d.lifetime().expect("disperses before 20 Myr");
    // Observed 2.7–3.3 Myr e-folding, few discs beyond 10 Myr [E17 ch. 2].
    assert!(life > 1e6 && life < 1e7, "lifetime {life} yr");
}

#[test]
fn restart_from_serialised_state_is_bit_identical() {
    let f = all_sinks();
    let mut a = Disc::new(DiscParams::default()).unwrap();
    a.advance(3e4, &f);
    let json = serde_json::to_string(&a).unwrap();
    let mut b: Disc = serde_json::from_str(&json).unwrap();
    a.advance(2e5, &f);
    b.advance(2e5, &f);
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
}

#[test]
fn direct_and_table_thermal_modes_agree() {
    // A few steps only: direct mode solves the vertical structure in every cell.
    let mut a = Disc::new(DiscParams::default()).unwrap();
    let mut b = Disc::new(DiscParams {
        thermal: ThermalMode::Direct,
        ..DiscParams::default()
    })
    .unwrap();
    a.advance(5.0, &Forcing::default());
    b.advance(5.0, &Forcing::default());
    let (pa, pb) = (a.profile(), b.profile());
    let mut errs: Vec<f64> = (0..pa.r.len())
        .map(|i| (pa.t_mid[i] / pb.t_mid[i] - 1.0).abs())
        .collect();
    errs.sort_by(f64::total_cmp);
    // Away from the opacity-regime jumps (a few cells) the table is within 2 % (DI27).
    let p90 = errs[errs.len() * 9 / 10];
    assert!(p90 < 0.02, "90th percentile T mismatch {p90}");
    assert!((a.gas_mass() / b.gas_mass() - 1.0).abs() < 1e-3);
}

#[test]
fn evolution_uses_the_vertical_structure_of_appendix_a() {
    // Issue 17 item 9: the evolving disc's T_mid is that of the vertical structure
    // (A.1)–(A.8) at each cell's Σ, not the one-zone closure (10–85 % off near τ ≈ 1).
    let mut d = Disc::new(DiscParams::default()).unwrap();
    d.advance(1e5, &Forcing::default());
    let p = d.profile();
    let tp = d.params().thermal_params();
    for r_au in [0.3, 1.0, 3.0, 10.0, 30.0] {
        let i = d.grid.cell_of(r_au * AU_CM).unwrap();
        let v = super::vertical::solve(&tp, d.grid.r[i], p.sigma_g[i]).unwrap();
        let rel = p.t_mid[i] / v.t_c - 1.0;
        println!(
            "r = {:.3} AU Σ = {:.4e}: evolution {:.2} K, vertical {:.2} K",
            p.r[i], p.sigma_g[i], p.t_mid[i], v.t_c
        );
        assert!(
            rel.abs() < 0.02,
            "r = {r_au} AU: {} vs {} K",
            p.t_mid[i],
            v.t_c
        );
    }
}

#[test]
fn one_zone_mode_keeps_the_closure() {
    let d = Disc::new(DiscParams {
        thermal: ThermalMode::OneZone,
        ..DiscParams::default()
    })
    .unwrap();
    let p = d.profile();
    let i = d.grid.cell_of(AU_CM).unwrap();
    let t1 = d.thermal.solve_t(d.grid.r[i], p.sigma_g[i]);
    assert!(
        (p.t_mid[i] / t1 - 1.0).abs() < 0.05,
        "{} vs {t1}",
        p.t_mid[i]
    );
}

#[test]
fn default_solids_are_the_thesis_pair() {
    // Issue 17 item 6: f_D/G = 0.01 with ×1 inside and ×4 outside the ice line [E17 (3.3)–(3.4)].
    let d = Disc::new(DiscParams::default()).unwrap();
    let ice = d.ice_line_initial().unwrap();
    let p = d.profile();
    for (i, &r) in p.r.iter().enumerate() {
        let want = if r < ice { 0.01 } else { 0.04 };
        let got = p.sigma_s[i] / p.sigma_g[i];
        assert!((got / want - 1.0).abs() < 1e-12, "r = {r} AU: {got}");
    }
}

#[test]
fn bad_parameters_are_rejected_with_field_value_and_range() {
    let e = Disc::new(DiscParams {
        alpha: 0.5,
        ..DiscParams::default()
    })
    .unwrap_err();
    assert_eq!(e.field, "disc.alpha");
    assert_eq!(e.value, "0.5");
    assert!(e.to_string().contains("[1e-6, 0.1]"));
    let e = Disc::new(DiscParams {
        beta: f64::NAN,
        ..DiscParams::default()
    })
    .unwrap_err();
    assert_eq!(e.field, "disc.beta");
}

#[test]
fn local_conditions_outside_the_grid_are_none() {
    let d = Disc::new(DiscParams::default()).unwrap();
    assert!(d.local(0.05).is_none());
    assert!(d.local(2000.0).is_none());
    let l = d.local(5.2).unwrap();
    assert!(l.sigma_s > 0.0 && l.e_p > 0.0 && l.i_p > 0.0);
}

//! `popsynth bench collision`: the collision outcome model.
//!
//! 1. Cost of one `Resolver::resolve` call per regime (target: < 1 µs), with the worst
//!    conservation residual of that outcome (mass in ulp of the total; momentum and centre of
//!    mass relative) as its error.
//! 2. Work–precision of the remnant placement: the analytic two-body solution
//!    (`collision::outgoing_state`) against integrating the relative orbit with RK4 until the
//!    separation reaches r0; error = |Δr′|/r0 + |Δv′|/|v′| against the analytic state, whose
//!    own error is its residual in energy and angular momentum.
//!
//! Units: N-body (AU, M_sun, yr, G = 4π²).

use crate::BenchOptions;
use anyhow::{bail, Result};
use model::collision::{
    outgoing_state, setup_pair, setup_relative, Body, CollisionModel, Outcome, Resolver, Units,
};
use model::units::{AU_M, G_AU_MSUN_YR, M_EARTH_MSUN, M_SUN_KG};
use plot::{self, Scale, Series};
use std::hint::black_box;
use std::time::Instant;

type V3 = [f64; 3];

fn radius_au(m: f64, rho: f64) -> f64 {
    (3.0 * m * M_SUN_KG / (4.0 * std::f64::consts::PI * rho)).cbrt() / AU_M
}

/// A heliocentric pair 2 % outside contact with impact speed `t` v_esc and parameter `b`.
pub fn pair(m_t_earth: f64, gamma: f64, t: f64, b: f64) -> Result<(Body, Body)> {
    let mt = m_t_earth * M_EARTH_MSUN;
    let mi = gamma * mt;
    let (rt, ri) = (radius_au(mt, 4000.0), radius_au(mi, 4000.0));
    let mu = G_AU_MSUN_YR * (mt + mi);
    let rc = rt + ri;
    let v = t * (2.0 * mu / rc).sqrt();
    let rel = setup_relative(mu, rc, v, b, 1.02 * rc)?;
    Ok(setup_pair(
        (mt, rt),
        (mi, ri),
        rel,
        [1.0, 0.1, 0.0],
        [-0.6, 6.2, 0.0],
    ))
}

/// The benchmark cases: (name, model, target mass in M⊕, γ, v/v_esc, b).
pub const CASES: [(&str, CollisionModel, f64, f64, f64, f64); 6] = [
    ("perfect_merge", CollisionModel::Ls2012, 1.0, 0.5, 0.9, 0.3),
    (
        "graze_and_merge",
        CollisionModel::Sl2012,
        1.0,
        0.3,
        1.19,
        0.62,
    ),
    ("hit_and_run", CollisionModel::Ls2012, 1.0, 0.2, 1.6, 0.8),
    ("disruption", CollisionModel::Ls2012, 0.5, 0.5, 2.5, 0.3),
    (
        "super_catastrophic",
        CollisionModel::Ls2012,
        0.05,
        0.8,
        8.0,
        0.1,
    ),
    ("merge_model", CollisionModel::Merge, 1.0, 0.5, 2.0, 0.3),
];

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sc(s: f64, a: V3) -> V3 {
    [s * a[0], s * a[1], s * a[2]]
}
fn norm(a: V3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Worst conservation residual of an outcome: mass in units of 4 ulp of the total, momentum
/// and centre of mass relative to Σ m|v| and Σ m|x|.
pub fn conservation_residual(t: &Body, i: &Body, out: &Outcome) -> f64 {
    let m_tot = t.mass + i.mass;
    let ulp = f64::from_bits(m_tot.to_bits() + 1) - m_tot;
    let m_sum: f64 = out.remnants.iter().map(|r| r.mass).sum::<f64>() + out.debris_mass;
    let mut p = out.debris_momentum;
    let mut x = sc(out.debris_mass, out.debris_x);
    for r in &out.remnants {
        p = add(p, sc(r.mass, r.v));
        x = add(x, sc(r.mass, r.x));
    }
    let p_in = add(sc(t.mass, t.v), sc(i.mass, i.v));
    let x_in = add(sc(t.mass, t.x), sc(i.mass, i.x));
    let dp = norm(add(p, sc(-1.0, p_in))) / (t.mass * norm(t.v) + i.mass * norm(i.v));
    let dx = norm(add(x, sc(-1.0, x_in))) / (t.mass * norm(t.x) + i.mass * norm(i.x));
    ((m_sum - m_tot).abs() / (4.0 * ulp) * f64::EPSILON)
        .max(dp)
        .max(dx)
}

/// Seconds per call of `f`, the best of `repeats` timings of `n` calls.
fn time_per_call(n: u64, repeats: usize, f: impl FnMut()) -> f64 {
    time_per_call2(n, repeats, f).0
}

/// (wall, on-CPU) seconds per call of `f`: the best wall time of `repeats` timings of `n`
/// calls, and the CPU time over all of them (tick resolution, so only for long totals).
fn time_per_call2(n: u64, repeats: usize, mut f: impl FnMut()) -> (f64, f64) {
    let c0 = jobs::sys::thread_cpu_seconds();
    let w0 = Instant::now();
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let start = Instant::now();
        for _ in 0..n {
            f();
        }
        best = best.min(start.elapsed().as_secs_f64() / n as f64);
    }
    let calls = (n * repeats as u64) as f64;
    let c1 = jobs::sys::thread_cpu_seconds();
    let cpu = if c1 > c0 {
        (c1 - c0) / calls
    } else {
        w0.elapsed().as_secs_f64() / calls
    };
    (best, cpu)
}

fn rk4_step(r: V3, v: V3, mu: f64, dt: f64) -> (V3, V3) {
    let acc = |r: V3| sc(-mu / norm(r).powi(3), r);
    let (k1r, k1v) = (v, acc(r));
    let (k2r, k2v) = (add(v, sc(dt / 2.0, k1v)), acc(add(r, sc(dt / 2.0, k1r))));
    let (k3r, k3v) = (add(v, sc(dt / 2.0, k2v)), acc(add(r, sc(dt / 2.0, k2r))));
    let (k4r, k4v) = (add(v, sc(dt, k3v)), acc(add(r, sc(dt, k3r))));
    let rn = add(
        r,
        sc(
            dt / 6.0,
            add(add(k1r, sc(2.0, k2r)), add(sc(2.0, k3r), k4r)),
        ),
    );
    let vn = add(
        v,
        sc(
            dt / 6.0,
            add(add(k1v, sc(2.0, k2v)), add(sc(2.0, k3v), k4v)),
        ),
    );
    (rn, vn)
}

/// RK4 from (r, v) with step `dt` until the separation grows through r0 while moving apart;
/// the last step is bisected (re-integrated from its start) to land on r0.
fn rk4_to_r0(r: V3, v: V3, mu: f64, r0: f64, dt: f64, max_steps: usize) -> Option<(V3, V3)> {
    let (mut r, mut v) = (r, v);
    for _ in 0..max_steps {
        let (rn, vn) = rk4_step(r, v, mu, dt);
        let outgoing = rn[0] * vn[0] + rn[1] * vn[1] + rn[2] * vn[2] > 0.0;
        if outgoing && norm(rn) >= r0 {
            let (mut lo, mut hi) = (0.0, dt);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if norm(rk4_step(r, v, mu, mid).0) >= r0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some(rk4_step(r, v, mu, hi));
        }
        (r, v) = (rn, vn);
    }
    None
}

/// Run the benchmark: `collision.csv`, `collision_placement.png` and
/// `collision_resolve.png` in `opts.out`.
pub fn run(opts: &BenchOptions) -> Result<()> {
    let (n_calls, repeats) = if opts.quick {
        (20_000, 3)
    } else {
        (400_000, 5)
    };
    let mut rows: Vec<Vec<String>> = Vec::new();
    let mut resolve_pts = Vec::new();
    let mut resolve_cpu_pts = Vec::new();
    for (k, (name, model, m, g, t, b)) in CASES.iter().enumerate() {
        let (tb, ib) = pair(*m, *g, *t, *b)?;
        let r = Resolver::new(*model, Units::AuYrMsun);
        let out = r.resolve(&tb, &ib)?;
        let regime = serde_json::to_value(out.regime)?;
        let regime = regime.as_str().unwrap_or("?").to_string();
        if *name != "merge_model" && regime != *name {
            bail!("bench case {name} resolved as {regime}");
        }
        let (secs, cpu) = time_per_call2(n_calls, repeats, || {
            let _ = black_box(r.resolve(black_box(&tb), black_box(&ib)));
        });
        let err = conservation_residual(&tb, &ib, &out);
        println!(
            "resolve {name:<20} {:8.1} ns/call wall (best), {:8.1} ns on-CPU (mean), residual {err:.1e}",
            secs * 1e9,
            cpu * 1e9
        );
        for (kind, t) in [("resolve", secs), ("resolve_on_cpu", cpu)] {
            rows.push(vec![
                kind.into(),
                name.to_string(),
                regime.clone(),
                format!("{t:e}"),
                format!("{err:e}"),
            ]);
        }
        resolve_pts.push((k as f64, secs * 1e9));
        resolve_cpu_pts.push((k as f64, cpu * 1e9));
    }

    // Placement work–precision on the hit-and-run pair's relative orbit.
    let (tb, ib) = pair(1.0, 0.2, 1.6, 0.8)?;
    let rel_r = add(ib.x, sc(-1.0, tb.x));
    let rel_v = add(ib.v, sc(-1.0, tb.v));
    let mu = G_AU_MSUN_YR * (tb.mass + ib.mass);
    let r0 = 1.01 * (tb.radius + ib.radius);
    let Some((ra, va)) = outgoing_state(rel_r, rel_v, mu, r0) else {
        bail!("placement case cannot reach r0");
    };
    let e_in = 0.5 * norm(rel_v).powi(2) - mu / norm(rel_r);
    let e_out = 0.5 * norm(va).powi(2) - mu / r0;
    let h_in = cross(rel_r, rel_v);
    let dh = norm(add(cross(ra, va), sc(-1.0, h_in))) / norm(h_in);
    let analytic_err = ((e_out - e_in) / e_in).abs() + dh + (norm(ra) - r0).abs() / r0;
    let analytic_secs = time_per_call(n_calls, repeats, || {
        let _ = black_box(outgoing_state(black_box(rel_r), black_box(rel_v), mu, r0));
    });
    rows.push(vec![
        "placement".into(),
        "two_body_analytic".into(),
        "-".into(),
        format!("{analytic_secs:e}"),
        format!("{analytic_err:e}"),
    ]);
    // Flight time from the fine-step reference, then RK4 at coarser steps.
    let t_flight = {
        let dt = 1e-4 * norm(rel_r) / norm(rel_v);
        let mut tt = 0.0;
        let (mut r, mut v) = (rel_r, rel_v);
        while !(norm(r) >= r0 && r[0] * v[0] + r[1] * v[1] + r[2] * v[2] > 0.0) {
            (r, v) = rk4_step(r, v, mu, dt);
            tt += dt;
        }
        tt
    };
    let mut rk_pts = Vec::new();
    let steps: &[usize] = if opts.quick {
        &[4, 16, 64, 256]
    } else {
        &[4, 8, 16, 32, 64, 128, 256, 512, 1024]
    };
    for &n in steps {
        let dt = t_flight / n as f64;
        let Some((rr, vr)) = rk4_to_r0(rel_r, rel_v, mu, r0, dt, 4 * n + 16) else {
            continue;
        };
        let err = norm(add(rr, sc(-1.0, ra))) / r0 + norm(add(vr, sc(-1.0, va))) / norm(va);
        let reps = if opts.quick { 200 } else { 2000 };
        let secs = time_per_call(reps, 3, || {
            let _ = black_box(rk4_to_r0(
                black_box(rel_r),
                black_box(rel_v),
                mu,
                r0,
                dt,
                4 * n + 16,
            ));
        });
        rows.push(vec![
            "placement".into(),
            "rk4".into(),
            n.to_string(),
            format!("{secs:e}"),
            format!("{err:e}"),
        ]);
        rk_pts.push((secs, err.max(1e-17)));
    }
    println!(
        "placement two-body analytic: {:.1} ns, error {analytic_err:.1e}",
        analytic_secs * 1e9
    );
    plot::write_csv(
        &opts.out.join("collision.csv"),
        &["kind", "method", "parameter", "wall_seconds", "error"],
        &rows,
    )?;
    plot::line_plot(
        &opts.out.join("collision_placement.png"),
        "Remnant placement at r0 = 1.01 r_coll: work against precision",
        "wall time per placement [s]",
        "relative error of (r', v')",
        (Scale::Log, Scale::Log),
        &[
            Series {
                name: "two-body analytic (outgoing_state)".into(),
                points: vec![(analytic_secs, analytic_err.max(1e-17))],
            },
            Series {
                name: "RK4 on the relative orbit".into(),
                points: rk_pts,
            },
        ],
    )?;
    plot::line_plot(
        &opts.out.join("collision_resolve.png"),
        "Cost of one resolve call (cases: merge, graze-merge, hit-and-run, disruption, super-cat., merge model)",
        "case index",
        "ns per call",
        (Scale::Linear, Scale::Linear),
        &[
            Series {
                name: "wall (best of repeats)".into(),
                points: resolve_pts,
            },
            Series {
                name: "on-CPU (mean)".into(),
                points: resolve_cpu_pts,
            },
        ],
    )?;
    Ok(())
}

//! Implicit, conservative viscous evolution of the gas surface density, [E17 (2.8)].
//!
//! Finite volumes on the cell masses M_i = Σ_i A_i. With g = ν Σ r^½ the mass flux through
//! an edge (outward positive, g s⁻¹) is F = −6π r^½ ∂g/∂r, so ∂M_i/∂t = F_{i−½} − F_{i+½}
//! and the scheme telescopes: mass changes only through the two boundary fluxes, which are
//! booked as accretion onto the star (inner edge) and outflow (outer edge).
//!
//! Boundaries: zero torque, νΣ = 0, at both edges (ghost g = 0 on the edge itself). At the
//! inner edge this is the standard condition for a disc accreting through a boundary layer
//! onto the star; at the outer edge it lets the disc spread: gas reaching r_out leaves
//! freely, and the loss is booked, never hidden.
//!
//! Time integration: TR-BDF2 (γ = 2 − √2; Bank et al. 1985), second order and L-stable, so
//! steps far above the explicit limit damp stiff modes instead of ringing like
//! Crank–Nicolson. Both stages use the same matrix I − (γ/2) Δt A.
//!
//! ν depends on Σ through the midplane temperature. Freezing ν over a step makes the
//! ν(Σ) feedback explicit and rings at opacity transitions (the ice line) at long steps,
//! so g = νΣr^½ is linearised about the start of the step, g ≈ gⁿ + (∂g/∂M)(M − Mⁿ) with
//! ∂g/∂M = c (1 + ∂ln ν/∂ln Σ): a linearly implicit scheme, exact for Σ-independent ν.
//! TR-BDF2 is not positivity-preserving; a step that would make any M_i negative is redone
//! with backward Euler, whose matrix is an M-matrix (column sums 1, off-diagonals ≤ 0), so
//! the Thomas solve returns M ≥ 0 exactly for any Δt.

use super::grid::Grid;

/// Mass (g) that left through the two edges during one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EdgeLoss {
    /// Gas accreted onto the star through the inner edge, g.
    pub inner: f64,
    /// Gas leaving through the outer edge, g.
    pub outer: f64,
    /// True if the step fell back to backward Euler.
    pub fallback: bool,
}

/// Reusable work arrays for [`step`] (avoids allocation in the per-step hot path).
#[derive(Clone, Debug, Default)]
pub struct Workspace {
    c: Vec<f64>,
    lo: Vec<f64>,
    di: Vec<f64>,
    up: Vec<f64>,
    cp: Vec<f64>,
    m0: Vec<f64>,
    ms: Vec<f64>,
    rhs: Vec<f64>,
    flux: Vec<f64>,
    ce: Vec<f64>,
    b: Vec<f64>,
    fb: Vec<f64>,
    one: Vec<f64>,
}

/// Integration scheme for [`step`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scheme {
    /// TR-BDF2 with backward-Euler fallback (the production scheme).
    TrBdf2,
    /// Backward Euler only (first order; used in benchmarks for comparison).
    BackwardEuler,
}

const GAMMA: f64 = 2.0 - std::f64::consts::SQRT_2;

/// Advances cell masses `m` (g) by `dt` (s) with viscosity `nu` (cm² s⁻¹ per cell) and,
/// optionally, its logarithmic slope ∂ln ν/∂ln Σ per cell (dimensionless).
pub fn step(
    grid: &Grid,
    nu: &[f64],
    slope: Option<&[f64]>,
    m: &mut [f64],
    dt: f64,
    scheme: Scheme,
    ws: &mut Workspace,
) -> EdgeLoss {
    let n = grid.len();
    ws.c.clear();
    ws.c.extend((0..n).map(|i| nu[i] * libm::sqrt(grid.r[i]) / grid.area[i]));
    ws.m0.clear();
    ws.m0.extend_from_slice(m);
    ws.one.resize(n, 1.0);
    if scheme == Scheme::TrBdf2 {
        // Linearised g = ce M + b; ∂ln ν/∂ln Σ ≥ −0.5 keeps ce > 0 (well-posed diffusion).
        ws.ce.clear();
        ws.b.clear();
        for i in 0..n {
            let s = slope.map_or(0.0, |s| s[i].max(-0.5));
            ws.ce.push(ws.c[i] * (1.0 + s));
            ws.b.push(-ws.c[i] * s * ws.m0[i]);
        }
        let theta = 0.5 * GAMMA * dt;
        factor(
            grid, &ws.ce, theta, &mut ws.lo, &mut ws.di, &mut ws.up, &mut ws.cp,
        );
        // Stage 1, trapezoidal rule to t + γΔt.
        fluxes(grid, &ws.c, &ws.m0, None, &mut ws.flux);
        let (in0, out0) = (-theta * ws.flux[0], theta * ws.flux[n]);
        ws.rhs.clear();
        ws.rhs
            .extend((0..n).map(|i| ws.m0[i] + theta * (ws.flux[i] - ws.flux[i + 1])));
        // The affine part b of the linearised flux moves to the right-hand side.
        fluxes(grid, &ws.b, &ws.one, None, &mut ws.fb);
        ws.ms.clear();
        ws.ms
            .extend((0..n).map(|i| ws.rhs[i] + theta * (ws.fb[i] - ws.fb[i + 1])));
        solve(&ws.lo, &ws.di, &ws.up, &ws.cp, &mut ws.ms);
        let (in1, out1) = reconstruct(
            grid,
            &ws.ce,
            Some(&ws.b),
            theta,
            &ws.rhs,
            &mut ws.ms,
            &mut ws.flux,
        );
        // Stage 2, BDF2 from (t, t + γΔt) to t + Δt; its implicit weight (1−γ)/(2−γ)
        // equals γ/2, so the same factorisation is reused.
        let a = 1.0 / (GAMMA * (2.0 - GAMMA));
        // b = (1−γ)²/(γ(2−γ)) = a − 1; written as a − 1 (exact in floating point) so the
        // stage weights sum to exactly 1 and no mass is created by rounding each step.
        let b = a - 1.0;
        ws.rhs.clear();
        ws.rhs.extend((0..n).map(|i| a * ws.ms[i] - b * ws.m0[i]));
        for i in 0..n {
            m[i] = ws.rhs[i] + theta * (ws.fb[i] - ws.fb[i + 1]);
        }
        solve(&ws.lo, &ws.di, &ws.up, &ws.cp, m);
        let (in2, out2) = reconstruct(grid, &ws.ce, Some(&ws.b), theta, &ws.rhs, m, &mut ws.flux);
        if m.iter().all(|&x| x >= 0.0) {
            // Stage-2 rhs weights the stage-1 state by a and the start by b (a − b = 1),
            // so stage-1 boundary losses count a times.
            return EdgeLoss {
                inner: a * (in0 + in1) + in2,
                outer: a * (out0 + out1) + out2,
                fallback: false,
            };
        }
    }
    // Backward Euler: positivity for any Δt.
    factor(
        grid, &ws.c, dt, &mut ws.lo, &mut ws.di, &mut ws.up, &mut ws.cp,
    );
    m.copy_from_slice(&ws.m0);
    solve(&ws.lo, &ws.di, &ws.up, &ws.cp, m);
    fluxes(grid, &ws.c, m, None, &mut ws.flux);
    // The raw solution is exactly ≥ 0; book the boundary fluxes it implies and re-balance
    // the interior with the flux form so the step telescopes to rounding level.
    let inner = -dt * ws.flux[0];
    let outer = dt * ws.flux[n];
    for i in 0..n {
        let x = ws.m0[i] + dt * (ws.flux[i] - ws.flux[i + 1]);
        m[i] = x.max(0.0);
    }
    EdgeLoss {
        inner,
        outer,
        fallback: scheme == Scheme::TrBdf2,
    }
}

/// Edge fluxes (g s⁻¹, outward positive) for g = c m + b (b = 0 if None): n + 1 values.
fn fluxes(grid: &Grid, c: &[f64], m: &[f64], b: Option<&[f64]>, flux: &mut Vec<f64>) {
    let n = grid.len();
    let g = |i: usize| c[i] * m[i] + b.map_or(0.0, |b| b[i]);
    flux.clear();
    flux.push(-grid.w[0] * g(0));
    for j in 1..n {
        flux.push(-grid.w[j] * (g(j) - g(j - 1)));
    }
    flux.push(grid.w[n] * g(n - 1));
}

/// Rewrites the implicit-stage solution `x` of (I − θA) x = rhs in flux form,
/// x_i = rhs_i + θ (F_{i−½}(x) − F_{i+½}(x)), and returns the (inner, outer) edge losses.
fn reconstruct(
    grid: &Grid,
    c: &[f64],
    b: Option<&[f64]>,
    theta: f64,
    rhs: &[f64],
    x: &mut [f64],
    flux: &mut Vec<f64>,
) -> (f64, f64) {
    let n = grid.len();
    fluxes(grid, c, x, b, flux);
    for i in 0..n {
        x[i] = rhs[i] + theta * (flux[i] - flux[i + 1]);
    }
    (-theta * flux[0], theta * flux[n])
}

/// Builds and LU-factors (Thomas) I − θ A, with A the viscous operator on cell masses.
fn factor(
    grid: &Grid,
    c: &[f64],
    theta: f64,
    lo: &mut Vec<f64>,
    di: &mut Vec<f64>,
    up: &mut Vec<f64>,
    cp: &mut Vec<f64>,
) {
    let n = grid.len();
    lo.clear();
    di.clear();
    up.clear();
    for i in 0..n {
        lo.push(if i > 0 {
            -theta * grid.w[i] * c[i - 1]
        } else {
            0.0
        });
        di.push(1.0 + theta * (grid.w[i] + grid.w[i + 1]) * c[i]);
        up.push(if i + 1 < n {
            -theta * grid.w[i + 1] * c[i + 1]
        } else {
            0.0
        });
    }
    // Forward elimination factors: cp_i = up_i / (di_i − lo_i cp_{i−1}), stored with the
    // pivot in di.
    cp.clear();
    let mut prev = 0.0;
    for i in 0..n {
        let piv = di[i] - lo[i] * prev;
        di[i] = piv;
        prev = up[i] / piv;
        cp.push(prev);
    }
}

/// Solves the factored tridiagonal system in place.
fn solve(lo: &[f64], piv: &[f64], _up: &[f64], cp: &[f64], x: &mut [f64]) {
    let n = x.len();
    let mut prev = 0.0;
    for i in 0..n {
        let v = (x[i] - lo[i] * prev) / piv[i];
        x[i] = v;
        prev = v;
    }
    for i in (0..n - 1).rev() {
        x[i] -= cp[i] * x[i + 1];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup(n: usize) -> (Grid, Vec<f64>, Vec<f64>) {
        let g = Grid::log(1e12, 1e16, n);
        let nu: Vec<f64> = g.r.iter().map(|&r| 1e15 * (r / 1e14)).collect();
        let m: Vec<f64> = (0..n)
            .map(|i| {
                let x = g.r[i] / 1e14;
                g.area[i] * 100.0 / x * libm::exp(-x)
            })
            .collect();
        (g, nu, m)
    }

    #[test]
    fn conserves_mass_to_rounding_and_stays_positive_at_huge_steps() {
        for scheme in [Scheme::TrBdf2, Scheme::BackwardEuler] {
            let (g, nu, mut m) = setup(120);
            let m_init: f64 = super::super::sum::sum(&m);
            let mut ws = Workspace::default();
            let mut lost = super::super::sum::Neumaier::default();
            // Explicit limit at the inner edge is ~ Δr²/ν ~ 1e7 s; take 1e12 s steps.
            for _ in 0..200 {
                let e = step(&g, &nu, None, &mut m, 1e12, scheme, &mut ws);
                assert!(e.inner >= 0.0 && e.outer >= 0.0);
                lost.add(e.inner);
                lost.add(e.outer);
                assert!(m.iter().all(|&x| x >= 0.0 && x.is_finite()));
            }
            let now = super::super::sum::sum(&m);
            let err = (now + lost.value() - m_init).abs() / m_init;
            assert!(err < 1e-13, "{scheme:?}: budget error {err}");
            assert!(now < 0.9 * m_init, "the disc must actually evolve");
        }
    }

    #[test]
    fn steady_state_accretion_rate_is_3_pi_nu_sigma() {
        // Constant ν fed near the outer edge: the inner disc relaxes to the zero-torque
        // steady state νΣ = Ṁ/(3π) (1 − √(r_in/r)), so the accretion rate onto the star
        // must equal 3πνΣ / (1 − √(r_in/r)) at an interior cell.
        let n = 200;
        let g = Grid::log(1e12, 1e14, n);
        let nu = vec![1e15; n];
        let mut m = vec![0.0; n];
        let mut ws = Workspace::default();
        let feed = 1e18; // g/s into the outermost 10 cells
        let dt = 1e10;
        let mut last = EdgeLoss::default();
        for _ in 0..20000 {
            for mi in m.iter_mut().skip(n - 10) {
                *mi += feed * dt / 10.0;
            }
            last = step(&g, &nu, None, &mut m, dt, Scheme::TrBdf2, &mut ws);
        }
        let mdot_star = last.inner / dt;
        let i = 60;
        let sigma = m[i] / g.area[i];
        let expected =
            3.0 * std::f64::consts::PI * nu[i] * sigma / (1.0 - libm::sqrt(g.edges[0] / g.r[i]));
        assert!(
            (mdot_star / expected - 1.0).abs() < 0.02,
            "{mdot_star} vs {expected}"
        );
    }
}

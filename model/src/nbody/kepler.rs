//! Two-body propagation in universal variables (Stumpff functions), for every conic.
//!
//! The solver brackets the root of the universal Kepler equation (monotone in s, since its
//! derivative is the distance r > 0) and polishes it with Laguerre–Conway steps, falling
//! back to bisection, so it converges for e → 0, e → 1 and hyperbolic orbits alike.

use crate::vec3::{self, Vec3};

/// Stumpff functions c0..c3 of z, by series after quartering z and the doubling identities.
fn stumpff(z: f64) -> [f64; 4] {
    let mut z = z;
    let mut n = 0;
    while z.abs() > 0.1 {
        z *= 0.25;
        n += 1;
    }
    // Series to z^6 (|z| ≤ 0.1 makes the next term < 1e-17 relative).
    let c3 = (1.0
        - z / 20.0
            * (1.0
                - z / 42.0
                    * (1.0
                        - z / 72.0 * (1.0 - z / 110.0 * (1.0 - z / 156.0 * (1.0 - z / 210.0))))))
        / 6.0;
    let c2 = (1.0
        - z / 12.0
            * (1.0
                - z / 30.0
                    * (1.0 - z / 56.0 * (1.0 - z / 90.0 * (1.0 - z / 132.0 * (1.0 - z / 182.0))))))
        / 2.0;
    let mut c = [1.0 - z * c2, 1.0 - z * c3, c2, c3];
    for _ in 0..n {
        let [c0, c1, c2, c3] = c;
        c = [
            2.0 * c0 * c0 - 1.0,
            c0 * c1,
            0.5 * c1 * c1,
            0.25 * (c2 + c0 * c3),
        ];
    }
    c
}

/// Universal functions G0..G3 at s for β = 2μ/r0 − v0².
#[inline]
fn g_functions(beta: f64, s: f64) -> [f64; 4] {
    let c = stumpff(beta * s * s);
    [c[0], s * c[1], s * s * c[2], s * s * s * c[3]]
}

/// Propagate a Kepler orbit with gravitational parameter `mu` (AU³/yr²) from position `x0`
/// (AU) and velocity `v0` (AU/yr) by `dt` (yr, either sign). Returns (x, v).
pub fn propagate(mu: f64, x0: Vec3, v0: Vec3, dt: f64) -> (Vec3, Vec3) {
    if dt == 0.0 || mu == 0.0 {
        return (vec3::axpy(x0, dt, v0), v0);
    }
    let r0 = vec3::norm(x0);
    let eta = vec3::dot(x0, v0);
    let beta = 2.0 * mu / r0 - vec3::norm2(v0);
    let zeta = mu - beta * r0;
    // Whole periods change nothing; removing them keeps β s² small for the series.
    let mut dt_red = dt;
    if beta > 0.0 {
        let period = 2.0 * std::f64::consts::PI * mu / (beta * libm::sqrt(beta));
        if dt.abs() > period {
            dt_red = dt - period * libm::trunc(dt / period);
        }
    }
    let kepler = |s: f64| -> (f64, f64, f64, [f64; 4]) {
        let g = g_functions(beta, s);
        let f = r0 * g[1] + eta * g[2] + mu * g[3] - dt_red;
        let fp = r0 * g[0] + eta * g[1] + mu * g[2];
        let fpp = eta * g[0] + zeta * g[1];
        (f, fp, fpp, g)
    };
    // Bracket the root: f is increasing in s and f(0) = −dt. For hyperbolae, t grows like
    // sinh(√−β s), so the first guess comes from its asymptote (dt/r0 would overflow).
    let sign = dt_red.signum();
    let mut guess = dt_red.abs() / r0;
    if beta > 0.0 {
        // One period spans s ∈ [0, 2π/√β] and |dt_red| is less than a period.
        guess = guess.min(2.0 * std::f64::consts::PI / libm::sqrt(beta));
    } else if beta < 0.0 {
        let k = libm::sqrt(-beta);
        guess = guess.min(1.1 * libm::asinh(dt_red.abs() * k * k * k / mu) / k + 1e-300);
    }
    let mut lo = 0.0f64;
    let mut hi = sign * guess.max(1e-300);
    // A non-finite f only arises from overflow at too large |s|: it counts as past the root.
    let past = |f: f64| !f.is_finite() || f * sign > 0.0;
    let mut at_hi = kepler(hi);
    let mut doubled = false;
    for _ in 0..2000 {
        if past(at_hi.0) {
            break;
        }
        lo = hi;
        hi *= 2.0;
        at_hi = kepler(hi);
        doubled = true;
    }
    let (mut a, mut b) = if sign > 0.0 { (lo, hi) } else { (hi, lo) };
    // Laguerre–Conway (n = 5) inside the bracket, bisection when a step leaves it. For the
    // short steps of a symplectic map dt/r0 is already close to the root, so start there.
    let (mut s, mut out) = if !doubled && at_hi.0.is_finite() {
        (hi, at_hi)
    } else {
        let s = 0.5 * (a + b);
        (s, kepler(s))
    };
    for _ in 0..300 {
        let (f, fp, fpp, _) = out;
        if f == 0.0 {
            break;
        }
        if past(f) == (sign > 0.0) {
            b = s;
        } else {
            a = s;
        }
        let n = 5.0;
        let disc = ((n - 1.0) * (n - 1.0) * fp * fp - n * (n - 1.0) * f * fpp).abs();
        let denom = fp + fp.signum() * libm::sqrt(disc);
        let mut s_new = s - n * f / denom;
        if !(s_new > a && s_new < b && s_new.is_finite() && f.is_finite()) {
            s_new = 0.5 * (a + b);
        }
        let ds = s_new - s;
        s = s_new;
        out = kepler(s);
        if ds.abs() <= 2.0 * f64::EPSILON * s.abs() || b - a <= 2.0 * f64::EPSILON * s.abs() {
            break;
        }
    }
    let (_, r, _, g) = out;
    let f = 1.0 - mu * g[2] / r0;
    let gg = r0 * g[1] + eta * g[2];
    let fdot = -mu * g[1] / (r * r0);
    let gdot = 1.0 - mu * g[2] / r;
    let x = vec3::add(vec3::scale(x0, f), vec3::scale(v0, gg));
    let v = vec3::add(vec3::scale(x0, fdot), vec3::scale(v0, gdot));
    (x, v)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Energy and angular momentum are invariants of the two-body flow.
    fn invariants(mu: f64, x: Vec3, v: Vec3) -> (f64, Vec3) {
        (0.5 * vec3::norm2(v) - mu / vec3::norm(x), vec3::cross(x, v))
    }

    #[test]
    fn conserves_energy_and_angular_momentum_for_every_conic() {
        let mu = 4.0 * std::f64::consts::PI * std::f64::consts::PI;
        // From pericentre at 1 AU with speeds giving e = 0 … 5, including near-parabolic.
        for &e in &[0.0, 0.3, 0.99, 0.999_999, 1.0, 1.000_001, 2.0, 5.0] {
            let x0 = [1.0, 0.0, 0.0];
            let v0 = [0.0, (mu * (1.0 + e)).sqrt(), 0.1];
            let (e0, h0) = invariants(mu, x0, v0);
            for &dt in &[1e-6, 0.01, 0.37, 1.0, 13.7, 250.0] {
                let (x, v) = propagate(mu, x0, v0, dt);
                let (e1, h1) = invariants(mu, x, v);
                let scale = e0.abs().max(mu / vec3::norm(x));
                assert!(
                    (e1 - e0).abs() < 1e-11 * scale,
                    "e = {e}, dt = {dt}: energy {e0} -> {e1}"
                );
                let dh = vec3::norm(vec3::sub(h1, h0)) / vec3::norm(h0);
                assert!(dh < 1e-11, "e = {e}, dt = {dt}: h error {dh:e}");
                // Backwards returns to the start.
                let (xb, vb) = propagate(mu, x, v, -dt);
                let err =
                    vec3::norm(vec3::sub(xb, x0)) + vec3::norm(vec3::sub(vb, v0)) / vec3::norm(v0);
                assert!(
                    err < 1e-8 * (1.0 + vec3::norm(x)),
                    "e = {e}, dt = {dt}: round trip {err:e}"
                );
            }
        }
    }

    #[test]
    fn circular_orbit_matches_rotation() {
        let mu = 4.0 * std::f64::consts::PI * std::f64::consts::PI;
        let (x, v) = propagate(mu, [1.0, 0.0, 0.0], [0.0, mu.sqrt(), 0.0], 0.25);
        assert!((x[0]).abs() < 1e-14 && (x[1] - 1.0).abs() < 1e-14, "{x:?}");
        assert!(
            (v[0] + mu.sqrt()).abs() < 1e-13 && v[1].abs() < 1e-13,
            "{v:?}"
        );
    }

    #[test]
    fn lands_at_the_time_kepler_equation_gives() {
        // From pericentre, the eccentric anomaly after t solves E − e sin E = n t.
        let mu = 4.0 * std::f64::consts::PI * std::f64::consts::PI;
        for &e in &[0.0, 0.5, 0.99, 0.999_999] {
            let a: f64 = 1.3;
            let q = a * (1.0 - e);
            let n = (mu / a.powi(3)).sqrt();
            for &m in &[0.1, 0.7, 3.0, 6.0, 40.0] {
                let (x, _) = propagate(
                    mu,
                    [q, 0.0, 0.0],
                    [0.0, (mu * (1.0 + e) / q).sqrt(), 0.0],
                    m / n,
                );
                let mm = m.rem_euclid(2.0 * std::f64::consts::PI);
                let mut big_e = std::f64::consts::PI;
                for _ in 0..200 {
                    big_e -= (big_e - e * big_e.sin() - mm) / (1.0 - e * big_e.cos());
                }
                let want = [
                    a * (big_e.cos() - e),
                    a * (1.0 - e * e).sqrt() * big_e.sin(),
                ];
                let err = ((x[0] - want[0]).powi(2) + (x[1] - want[1]).powi(2)).sqrt() / a;
                // The start state (q, v_q) fixes a only to ~ε/(1 − e): that conditioning, not
                // the solver, bounds the agreement as e → 1.
                let tol = 1e-12 + 1e-14 / (1.0 - e);
                assert!(err < tol, "e = {e}, M = {m}: {err:e}");
            }
        }
    }
}

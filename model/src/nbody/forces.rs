//! Accelerations: heliocentric gravity ([E17 (4.2)], with the sign of [E17 (4.1)] corrected) and
//! the disc forces of Papaloizou & Larwood (2000) ([E17 (4.7)–(4.9)]), all in the heliocentric frame.
//!
//! Units: AU, yr, M_sun, G = 4π²; accelerations in AU/yr².

use super::body::{Body, Damping, Star};
use crate::units::G_AU_MSUN_YR;
use crate::vec3::{self, Vec3};

/// An acceleration field a(x, v) over all bodies: what the general-purpose integrators
/// (IAS15, Bulirsch–Stoer) integrate. Positions in AU, velocities AU/yr, output AU/yr².
pub trait Acceleration {
    /// Write the accelerations at positions `x` and velocities `v` into `a`.
    fn eval(&self, x: &[Vec3], v: &[Vec3], a: &mut [Vec3]);
    /// True if `eval` reads `v`, so integrators must predict velocities too.
    fn velocity_dependent(&self) -> bool;
}

impl Acceleration for Forces {
    fn eval(&self, x: &[Vec3], v: &[Vec3], a: &mut [Vec3]) {
        self.total(x, v, a);
    }
    fn velocity_dependent(&self) -> bool {
        self.velocity_dependent
    }
}

/// Heliocentric gravity alone [E17 (4.2)], without disc forces: the flow that the hybrid
/// integrator brackets between operator-split disc kicks.
pub struct GravityOnly<'a>(pub &'a Forces);

impl Acceleration for GravityOnly<'_> {
    fn eval(&self, x: &[Vec3], _v: &[Vec3], a: &mut [Vec3]) {
        self.0.gravity(x, a);
    }
    fn velocity_dependent(&self) -> bool {
        false
    }
}

/// Force model of one integration call: masses and disc time scales are fixed over it.
#[derive(Debug, Clone)]
pub struct Forces {
    /// G·M_star in AU³/yr².
    pub gm0: f64,
    /// G·m_i in AU³/yr².
    pub gm: Vec<f64>,
    /// Inverse disc time scales per body (1/yr): (1/τ_a, 1/τ_e, 1/τ_i), 0 where off.
    inv_tau: Vec<[f64; 3]>,
    /// Inner edge of the disc per body, AU (0: no taper), [`super::inner_edge`].
    edge: Vec<f64>,
    /// True if any disc force acts, i.e. the accelerations depend on velocities.
    pub velocity_dependent: bool,
}

impl Forces {
    /// Build the force model of `bodies` around `star`.
    pub fn new(star: &Star, bodies: &[Body]) -> Self {
        let inv = |t: Option<f64>| t.map_or(0.0, |t| 1.0 / t);
        let inv_tau: Vec<[f64; 3]> = bodies
            .iter()
            .map(|b| {
                let d: Damping = b.damping;
                [inv(d.tau_a), inv(d.tau_e), inv(d.tau_i)]
            })
            .collect();
        let velocity_dependent = inv_tau.iter().any(|t| t.iter().any(|&x| x != 0.0));
        Forces {
            gm0: G_AU_MSUN_YR * star.mass,
            gm: bodies.iter().map(|b| G_AU_MSUN_YR * b.mass).collect(),
            inv_tau,
            edge: bodies
                .iter()
                .map(|b| b.damping.inner_edge.unwrap_or(0.0))
                .collect(),
            velocity_dependent,
        }
    }

    /// Inverse time scales of body `i` at `x` (AU), `v` (AU/yr), tapered at the disc's inner
    /// edge by its osculating semi-major axis (its distance when unbound), decision F16.
    fn inv_tau_at(&self, i: usize, x: Vec3, v: Vec3) -> [f64; 3] {
        let t = self.inv_tau[i];
        let r_in = self.edge[i];
        if r_in == 0.0 || t == [0.0; 3] {
            return t;
        }
        let r = vec3::norm(x);
        let inv_a = 2.0 / r - vec3::norm2(v) / (self.gm0 + self.gm[i]);
        let a = if inv_a > 0.0 { 1.0 / inv_a } else { r };
        let s = super::inner_edge::taper(a, r_in);
        [s * t[0], s * t[1], s * t[2]]
    }

    /// Number of bodies.
    pub fn len(&self) -> usize {
        self.gm.len()
    }

    /// True when there are no bodies.
    pub fn is_empty(&self) -> bool {
        self.gm.is_empty()
    }

    /// Total acceleration (gravity plus disc forces) at heliocentric positions `x` (AU) and
    /// velocities `v` (AU/yr), written to `a` (AU/yr²).
    pub fn total(&self, x: &[Vec3], v: &[Vec3], a: &mut [Vec3]) {
        self.gravity(x, a);
        if self.velocity_dependent {
            self.add_disc(x, v, a);
        }
    }

    /// Heliocentric gravity, [E17 (4.2)]: the star, the other bodies and the indirect term.
    pub fn gravity(&self, x: &[Vec3], a: &mut [Vec3]) {
        let n = x.len();
        let mut indirect = [0.0; 3];
        for i in 0..n {
            let r2 = vec3::norm2(x[i]);
            let r = libm::sqrt(r2);
            let inv_r3 = 1.0 / (r2 * r);
            a[i] = vec3::scale(x[i], -self.gm0 * inv_r3);
            indirect = vec3::axpy(indirect, self.gm[i] * inv_r3, x[i]);
        }
        self.add_interactions(x, a, |_, _| true);
        for ai in a.iter_mut().take(n) {
            *ai = vec3::sub(*ai, indirect);
        }
    }

    /// Add the mutual attraction between body pairs accepted by `pair` (i < j) to `a`.
    pub fn add_interactions(
        &self,
        x: &[Vec3],
        a: &mut [Vec3],
        pair: impl Fn(usize, usize) -> bool,
    ) {
        let n = x.len();
        for i in 0..n {
            for j in (i + 1)..n {
                if (self.gm[i] == 0.0 && self.gm[j] == 0.0) || !pair(i, j) {
                    continue;
                }
                let d = vec3::sub(x[i], x[j]);
                let r2 = vec3::norm2(d);
                let inv_r3 = 1.0 / (r2 * libm::sqrt(r2));
                a[i] = vec3::axpy(a[i], -self.gm[j] * inv_r3, d);
                a[j] = vec3::axpy(a[j], self.gm[i] * inv_r3, d);
            }
        }
    }

    /// Add the disc forces (4.7)–(4.9) in heliocentric coordinates to `a`, tapered at the
    /// disc's inner edge.
    pub fn add_disc(&self, x: &[Vec3], v: &[Vec3], a: &mut [Vec3]) {
        for i in 0..x.len() {
            let [ia, ie, ii] = self.inv_tau_at(i, x[i], v[i]);
            if ia != 0.0 {
                a[i] = vec3::axpy(a[i], -0.5 * ia, v[i]);
            }
            if ie != 0.0 {
                let xv = vec3::dot(x[i], v[i]);
                let r2 = vec3::norm2(x[i]);
                a[i] = vec3::axpy(a[i], -2.0 * ie * xv / r2, x[i]);
            }
            if ii != 0.0 {
                a[i][2] -= 2.0 * ii * v[i][2];
            }
        }
    }

    /// True if body `i` feels a disc force.
    pub fn has_disc(&self, i: usize) -> bool {
        self.inv_tau[i].iter().any(|&t| t != 0.0)
    }
}

/// Total energy of the system in the barycentric frame, in M_sun AU²/yr², from heliocentric
/// states: kinetic energy including the star's reflex motion, and the full potential.
pub fn energy(star: &Star, bodies: &[Body]) -> f64 {
    let m: Vec<f64> = bodies.iter().map(|b| b.mass).collect();
    let x: Vec<Vec3> = bodies.iter().map(|b| b.x).collect();
    let v: Vec<Vec3> = bodies.iter().map(|b| b.v).collect();
    energy_of(star.mass, &m, &x, &v)
}

/// [`energy`] on plain arrays: star mass and masses in M_sun, heliocentric `x` (AU) and
/// `v` (AU/yr).
pub fn energy_of(m0: f64, m: &[f64], x: &[Vec3], v: &[Vec3]) -> f64 {
    let g = G_AU_MSUN_YR;
    let mtot: f64 = m0 + m.iter().sum::<f64>();
    let mut p = [0.0; 3];
    let mut kin = 0.0;
    let mut pot = 0.0;
    for i in 0..m.len() {
        p = vec3::axpy(p, m[i], v[i]);
        kin += 0.5 * m[i] * vec3::norm2(v[i]);
        pot -= g * m0 * m[i] / vec3::norm(x[i]);
        for j in (i + 1)..m.len() {
            pot -= g * m[i] * m[j] / vec3::norm(vec3::sub(x[i], x[j]));
        }
    }
    kin - 0.5 * vec3::norm2(p) / mtot + pot
}

/// Hill radius of a body of mass `m` (M_sun) at heliocentric distance `r` (AU) around a
/// star of mass `m0` (M_sun), in AU. The current distance rather than the semi-major axis
/// keeps it local, which is what an encounter criterion needs on eccentric orbits.
pub fn hill_radius(m0: f64, m: f64, r: f64) -> f64 {
    r * libm::cbrt(m / (3.0 * m0))
}

impl Forces {
    /// Apply the disc forces for `h` yr as a kick on heliocentric velocities `v` (AU/yr)
    /// with positions `x` (AU) held fixed: the operator-split form used by the symplectic
    /// integrators. At fixed x the disc acceleration is linear in v, a = −A v, so the kick
    /// is the Cayley map v' = (I + hA/2)⁻¹ (I − hA/2) v: time-symmetric, second order and
    /// stable for any h/τ. The inner-edge taper (of the osculating a) is taken at the
    /// velocity before the kick; it varies only within the thin taper zone.
    pub fn disc_kick(&self, x: &[Vec3], v: &mut [Vec3], h: f64) {
        if !self.velocity_dependent {
            return;
        }
        for i in 0..x.len() {
            let [ia, ie, ii] = self.inv_tau_at(i, x[i], v[i]);
            if ia == 0.0 && ie == 0.0 && ii == 0.0 {
                continue;
            }
            let r2 = vec3::norm2(x[i]);
            let mut m = [[0.0; 3]; 3];
            for (r, row) in m.iter_mut().enumerate() {
                for (c, e) in row.iter_mut().enumerate() {
                    *e = 2.0 * ie * x[i][r] * x[i][c] / r2;
                }
                row[r] += 0.5 * ia;
            }
            m[2][2] += 2.0 * ii;
            let half = 0.5 * h;
            let mut lhs = [[0.0; 3]; 3];
            let mut rhs = [0.0; 3];
            for r in 0..3 {
                for c in 0..3 {
                    lhs[r][c] = half * m[r][c] + if r == c { 1.0 } else { 0.0 };
                    rhs[r] += (if r == c { 1.0 } else { 0.0 } - half * m[r][c]) * v[i][c];
                }
            }
            v[i] = solve3(lhs, rhs);
        }
    }
}

/// Solve the 3×3 system `m y = b` by Cramer's rule (m is well conditioned here: I + hA/2
/// with A positive semi-definite, or nearly so).
fn solve3(m: [[f64; 3]; 3], b: Vec3) -> Vec3 {
    let det = |m: &[[f64; 3]; 3]| vec3::dot(m[0], vec3::cross(m[1], m[2]));
    let d = det(&m);
    let mut out = [0.0; 3];
    for (c, o) in out.iter_mut().enumerate() {
        let mut mc = m;
        for r in 0..3 {
            mc[r][c] = b[r];
        }
        *o = det(&mc) / d;
    }
    out
}

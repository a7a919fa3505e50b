//! Operators of the Wisdom–Holman map in democratic-heliocentric coordinates
//! (Duncan, Levison & Lee 1998): heliocentric positions Q and barycentric velocities u.
//! H = H_Kepler + H_interaction + H_jump, each solved exactly. Shared by WHFast and the
//! hybrid integrator. Units: AU, yr; accelerations AU/yr².

use super::forces::Forces;
use super::kepler;
use crate::vec3::{self, Vec3};

/// Heliocentric velocities `v` → barycentric `u`: u_i = v_i − Σ m_j v_j / M_total.
pub fn to_barycentric(f: &Forces, v: &[Vec3], u: &mut Vec<Vec3>) {
    let gm_tot = f.gm0 + f.gm.iter().sum::<f64>();
    let mut p = [0.0; 3];
    for (gm, vi) in f.gm.iter().zip(v) {
        p = vec3::axpy(p, *gm, *vi);
    }
    let shift = vec3::scale(p, 1.0 / gm_tot);
    u.clear();
    u.extend(v.iter().map(|vi| vec3::sub(*vi, shift)));
}

/// Barycentric velocities `u` → heliocentric `v`: v_i = u_i + Σ m_j u_j / M_star.
pub fn to_heliocentric(f: &Forces, u: &[Vec3], v: &mut [Vec3]) {
    let shift = vec3::scale(momentum(f, u), 1.0 / f.gm0);
    for (vi, ui) in v.iter_mut().zip(u) {
        *vi = vec3::add(*ui, shift);
    }
}

fn momentum(f: &Forces, u: &[Vec3]) -> Vec3 {
    let mut p = [0.0; 3];
    for (gm, ui) in f.gm.iter().zip(u) {
        p = vec3::axpy(p, *gm, *ui);
    }
    p
}

/// H_jump for `h` yr: every position drifts with the star's reflex, Σ m_j u_j / M_star.
pub fn jump(f: &Forces, x: &mut [Vec3], u: &[Vec3], h: f64) {
    let shift = vec3::scale(momentum(f, u), h / f.gm0);
    for xi in x.iter_mut() {
        *xi = vec3::add(*xi, shift);
    }
}

/// H_Kepler for `h` yr for the bodies selected by `moves`: each orbits the star alone
/// (μ = G M_star in these coordinates).
pub fn kepler_drift(
    f: &Forces,
    x: &mut [Vec3],
    u: &mut [Vec3],
    h: f64,
    moves: impl Fn(usize) -> bool,
) {
    for i in 0..x.len() {
        if moves(i) {
            let (xn, un) = kepler::propagate(f.gm0, x[i], u[i], h);
            x[i] = xn;
            u[i] = un;
        }
    }
}

/// Pairwise interaction accelerations, remembered with the masses, positions and excluded
/// pairs they were computed for. The kick that ends one step and the one that starts the
/// next act at the same positions; reusing the result halves the force evaluations and,
/// being the same arithmetic, cannot change a bit of the result. The masses are part of the
/// key because they change between integration calls at unchanged positions (a formation
/// step's growth).
#[derive(Debug, Clone, Default)]
pub struct KickCache {
    gm: Vec<f64>,
    x: Vec<Vec3>,
    excluded: Vec<(usize, usize)>,
    a: Vec<Vec3>,
}

impl KickCache {
    /// Interaction accelerations at `x` without the `excluded` pairs (sorted, i < j).
    pub fn accel(&mut self, f: &Forces, x: &[Vec3], excluded: &[(usize, usize)]) -> &[Vec3] {
        if self.gm != f.gm || self.x.as_slice() != x || self.excluded.as_slice() != excluded {
            self.gm.clone_from(&f.gm);
            self.x.clear();
            self.x.extend_from_slice(x);
            self.excluded.clear();
            self.excluded.extend_from_slice(excluded);
            self.a.clear();
            self.a.resize(x.len(), [0.0; 3]);
            f.add_interactions(x, &mut self.a, |i, j| {
                excluded.binary_search(&(i, j)).is_err()
            });
        }
        &self.a
    }
}

/// H_interaction for `h` yr: u_i += h a_i.
pub fn kick(u: &mut [Vec3], a: &[Vec3], h: f64) {
    for (ui, ai) in u.iter_mut().zip(a) {
        *ui = vec3::axpy(*ui, h, *ai);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nbody::{Body, Star};

    /// New masses at the same positions (the start of a formation step after growth) give
    /// new accelerations, not the remembered ones.
    #[test]
    fn the_kick_cache_follows_the_masses() {
        let star = Star {
            mass: 1.0,
            radius: 0.0,
        };
        let body = |name: &str, m: f64, x: f64| Body {
            name: name.into(),
            mass: m,
            radius: 0.0,
            x: [x, 0.0, 0.0],
            v: [0.0, 6.0, 0.0],
            damping: Default::default(),
        };
        let x = [[1.0, 0.0, 0.0], [1.5, 0.0, 0.0]];
        let mut cache = KickCache::default();
        let light = Forces::new(&star, &[body("a", 1e-6, 1.0), body("b", 1e-6, 1.5)]);
        let a_light = cache.accel(&light, &x, &[]).to_vec();
        let heavy = Forces::new(&star, &[body("a", 2e-6, 1.0), body("b", 3e-6, 1.5)]);
        let a_heavy = cache.accel(&heavy, &x, &[]).to_vec();
        let mut fresh = KickCache::default();
        assert_eq!(a_heavy, fresh.accel(&heavy, &x, &[]));
        assert_ne!(a_heavy, a_light);
    }
}

//! Remnant analysis at save points [E17 §6.6.4]. Units follow the particles
//! (SI in impacts); `g` is G in those units.
//!
//! Clumps: iterative bound mass. Particles are visited in order of potential
//! energy; a clump is seeded with the most bound remaining particle and grows
//! by every particle whose two-body energy relative to the clump's centre of
//! mass, ½|v − v_c|² − G M_c/|r − r_c|, is negative. Passes repeat until a pass
//! adds nothing (the clump COM and mass are updated after each addition).

use super::eos::EosTable;
use super::Particles;
use crate::vec3::*;
use serde::{Deserialize, Serialize};

/// One bound remnant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Remnant {
    /// Total bound mass (M).
    pub mass: f64,
    /// Mass per SWIFT material id, sorted by id: (id, mass).
    pub material_mass: Vec<(u32, f64)>,
    /// Mass originating from the target (particle id < `n_target`) (M).
    pub from_target: f64,
    /// Centre of mass (L).
    pub com: [f64; 3],
    /// COM velocity (L T⁻¹).
    pub vcom: [f64; 3],
    /// Spin angular momentum about the COM (M L² T⁻¹).
    pub spin: [f64; 3],
    /// Central-body mass (M) and radius (L) from the density limit.
    pub central_mass: f64,
    /// Radius of the central body (L).
    pub radius: f64,
    /// Bound mass on orbits with periapsis below the radius (M).
    pub reimpacting_mass: f64,
    /// Bound mass on orbits with periapsis above the radius: the disc (M).
    pub disc_mass: f64,
    /// Angular momentum of the disc about the COM (M L² T⁻¹).
    pub disc_l: [f64; 3],
    /// Particle count.
    pub n: usize,
}

/// Analysis of one output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Analysis {
    /// Time (T).
    pub t: f64,
    /// Kinetic, thermal, potential energy (M L² T⁻²).
    pub energies: [f64; 3],
    /// Largest remnant.
    pub largest: Remnant,
    /// Second-largest remnant (zero mass if none).
    pub second: Remnant,
    /// Mass bound to no clump (M).
    pub escaping_mass: f64,
    /// Total linear momentum (M L T⁻¹).
    pub momentum: [f64; 3],
    /// Total angular momentum about the origin (M L² T⁻¹).
    pub angular_momentum: [f64; 3],
    /// Particle count analysed.
    pub n: usize,
}

/// Particles of each clump (indices), largest first; `pot` is the
/// per-particle potential (L² T⁻²) used only for the visiting order.
pub fn find_clumps(p: &Particles, pot: &[f64], g: f64, max_clumps: usize) -> Vec<Vec<usize>> {
    let n = p.len();
    let mut order: Vec<usize> = (0..n).collect();
    // Most bound first; ties by index for determinism.
    order.sort_by(|&a, &b| pot[a].total_cmp(&pot[b]).then(a.cmp(&b)));
    let mut taken = vec![false; n];
    let mut clumps = Vec::new();
    while clumps.len() < max_clumps {
        let Some(&seed) = order.iter().find(|&&i| !taken[i]) else {
            break;
        };
        taken[seed] = true;
        let mut members = vec![seed];
        let mut m = p.mass[seed];
        let mut mr = scale(p.pos[seed], m);
        let mut mv = scale(p.vel[seed], m);
        loop {
            let mut added = false;
            for &i in &order {
                if taken[i] {
                    continue;
                }
                let rc = scale(mr, 1.0 / m);
                let vc = scale(mv, 1.0 / m);
                let dv = sub(p.vel[i], vc);
                let d = norm(sub(p.pos[i], rc)).max(p.h[i]);
                if 0.5 * dot(dv, dv) - g * m / d < 0.0 {
                    taken[i] = true;
                    members.push(i);
                    m += p.mass[i];
                    mr = axpy(mr, p.mass[i], p.pos[i]);
                    mv = axpy(mv, p.mass[i], p.vel[i]);
                    added = true;
                }
            }
            if !added {
                break;
            }
        }
        if members.len() == 1 {
            // A lone particle is not a clump: release it and stop.
            taken[seed] = false;
            break;
        }
        clumps.push(members);
    }
    clumps.sort_by(|a, b| {
        let ma: f64 = a.iter().map(|&i| p.mass[i]).sum();
        let mb: f64 = b.iter().map(|&i| p.mass[i]).sum();
        mb.total_cmp(&ma)
    });
    clumps
}

/// Describe a clump. The central body is the set of members inside radius R,
/// R = mean distance of members whose density lies within ±5 % of ¾ρ₀ of
/// their material (band widened ×2 until ≥ 8 particles); the rest are
/// re-impacting if their two-body periapsis is below R, else disc.
pub fn describe(
    p: &Particles,
    members: &[usize],
    eos: &EosTable,
    g: f64,
    n_target: u64,
) -> Remnant {
    let mut r = Remnant {
        n: members.len(),
        ..Remnant::default()
    };
    let mut mr = [0.0; 3];
    let mut mv = [0.0; 3];
    for &i in members {
        r.mass += p.mass[i];
        mr = axpy(mr, p.mass[i], p.pos[i]);
        mv = axpy(mv, p.mass[i], p.vel[i]);
        if p.id[i] < n_target {
            r.from_target += p.mass[i];
        }
        match r.material_mass.iter_mut().find(|x| x.0 == p.mat[i]) {
            Some(x) => x.1 += p.mass[i],
            None => r.material_mass.push((p.mat[i], p.mass[i])),
        }
    }
    r.material_mass.sort_by_key(|x| x.0);
    if r.mass <= 0.0 {
        return r;
    }
    r.com = scale(mr, 1.0 / r.mass);
    r.vcom = scale(mv, 1.0 / r.mass);
    for &i in members {
        r.spin = add(
            r.spin,
            scale(
                cross(sub(p.pos[i], r.com), sub(p.vel[i], r.vcom)),
                p.mass[i],
            ),
        );
    }
    // Radius from the density limit.
    let mut band = 0.05;
    let mut radius = 0.0;
    for _ in 0..6 {
        let (mut s, mut c) = (0.0, 0);
        for &i in members {
            let lim = 0.75 * eos.get(p.mat[i]).reference_density();
            if lim > 0.0 && (p.rho[i] / lim - 1.0).abs() < band {
                s += norm(sub(p.pos[i], r.com));
                c += 1;
            }
        }
        if c >= 8 {
            radius = s / c as f64;
            break;
        }
        band *= 2.0;
    }
    if radius == 0.0 {
        // No material reference density (ideal gas): use the 90 % mass radius.
        let mut d: Vec<(f64, f64)> = members
            .iter()
            .map(|&i| (norm(sub(p.pos[i], r.com)), p.mass[i]))
            .collect();
        d.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut acc = 0.0;
        for (x, m) in d {
            acc += m;
            radius = x;
            if acc >= 0.9 * r.mass {
                break;
            }
        }
    }
    r.radius = radius;
    let mu = g * r.mass;
    for &i in members {
        let x = sub(p.pos[i], r.com);
        let d = norm(x);
        if d <= radius {
            r.central_mass += p.mass[i];
            continue;
        }
        let v = sub(p.vel[i], r.vcom);
        let hv = cross(x, v);
        let h2 = dot(hv, hv);
        let eps = 0.5 * dot(v, v) - mu / d;
        let e = libm::sqrt((1.0 + 2.0 * eps * h2 / (mu * mu)).max(0.0));
        let q = h2 / mu / (1.0 + e);
        if q < radius {
            r.reimpacting_mass += p.mass[i];
        } else {
            r.disc_mass += p.mass[i];
            r.disc_l = add(r.disc_l, scale(hv, p.mass[i]));
        }
    }
    r
}

/// Full analysis of a state with its potentials.
#[allow(clippy::too_many_arguments)]
pub fn analyse(
    t: f64,
    p: &Particles,
    pot: &[f64],
    energies: (f64, f64, f64),
    eos: &EosTable,
    g: f64,
    n_target: u64,
) -> Analysis {
    let clumps = find_clumps(p, pot, g, 2);
    let mut a = Analysis {
        t,
        energies: [energies.0, energies.1, energies.2],
        n: p.len(),
        ..Analysis::default()
    };
    let mut bound = 0.0;
    if let Some(c) = clumps.first() {
        a.largest = describe(p, c, eos, g, n_target);
        bound += a.largest.mass;
    }
    if let Some(c) = clumps.get(1) {
        a.second = describe(p, c, eos, g, n_target);
        bound += a.second.mass;
    }
    let mtot: f64 = p.mass.iter().sum();
    a.escaping_mass = (mtot - bound).max(0.0);
    let (lin, ang) = super::integrate::momenta(p);
    a.momentum = lin;
    a.angular_momentum = ang;
    a
}

/// Escaping-particle removal criterion (decision S14): a particle is
/// removed if it is unbound (two-body energy > 0) from both the largest and
/// the second remnant and farther than `factor` × the largest remnant's
/// radius from the largest remnant's COM. Returns the keep mask.
pub fn escaping_mask(p: &Particles, a: &Analysis, g: f64, factor: f64) -> Vec<bool> {
    let unbound = |i: usize, r: &Remnant| {
        if r.mass <= 0.0 {
            return true;
        }
        let d = norm(sub(p.pos[i], r.com));
        let v = sub(p.vel[i], r.vcom);
        0.5 * dot(v, v) - g * r.mass / d.max(1e-300) > 0.0
    };
    (0..p.len())
        .map(|i| {
            let d = norm(sub(p.pos[i], a.largest.com));
            !(unbound(i, &a.largest) && unbound(i, &a.second) && d > factor * a.largest.radius)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::eos::{MaterialSpec, TillotsonMaterial};

    fn ball(n: usize, c: [f64; 3], v: [f64; 3], id0: u64) -> Particles {
        let mut p = Particles::default();
        let mut k = 0;
        let s = (n as f64).cbrt().ceil() as i64;
        for i in 0..s {
            for j in 0..s {
                for l in 0..s {
                    let x = [
                        (i as f64 + 0.5) / s as f64 - 0.5,
                        (j as f64 + 0.5) / s as f64 - 0.5,
                        (l as f64 + 0.5) / s as f64 - 0.5,
                    ];
                    if norm(x) < 0.5 {
                        p.push(add(c, x), v, 1.0, 0.1, 7800.0 * 0.75, 0.0, 100, id0 + k);
                        k += 1;
                    }
                }
            }
        }
        p
    }

    #[test]
    fn two_separated_clumps_and_an_escaper() {
        let eos = EosTable::new(&[MaterialSpec::Tillotson {
            material: TillotsonMaterial::Iron,
        }])
        .unwrap();
        let mut p = ball(1000, [0.0; 3], [0.0; 3], 0);
        let n1 = p.len();
        p.extend(&ball(300, [20.0, 0.0, 0.0], [0.0, 20.0, 0.0], 10_000));
        let n2 = p.len() - n1;
        // A fast particle: escaping.
        p.push(
            [0.0, 40.0, 0.0],
            [0.0, 1e3, 0.0],
            1.0,
            0.1,
            1.0,
            0.0,
            100,
            99_999,
        );
        let pot: Vec<f64> = (0..p.len())
            .map(|i| -(1.0 / (1.0 + norm(p.pos[i]))))
            .collect();
        let a = analyse(0.0, &p, &pot, (0.0, 0.0, 0.0), &eos, 1.0, 10_000);
        assert_eq!(a.largest.n, n1);
        assert_eq!(a.second.n, n2);
        assert!((a.escaping_mass - 1.0).abs() < 1e-12);
        assert!((a.largest.from_target - n1 as f64).abs() < 1e-9);
        assert!(a.second.from_target == 0.0);
        assert!(norm(a.largest.spin) < 1e-9);
        let keep = escaping_mask(&p, &a, 1.0, 10.0);
        assert_eq!(keep.iter().filter(|&&k| !k).count(), 1);
    }
}

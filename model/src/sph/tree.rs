//! Octree over Morton-sorted particles: neighbour search and Barnes–Hut
//! gravity with quadrupole moments, softened with the M4 spline.
//!
//! Build: Morton keys (parallel), a total-order sort on (key, index) so the
//! tree is unique, then a serial O(N) recursive split. Walks are per target
//! particle in a fixed child order, so every sum has one order whatever the
//! thread count. Units follow the inputs (L, M; G passed in).

use super::kernel::{grav_force_factor, grav_potential};
use crate::vec3::*;
use rayon::prelude::*;

/// Maximum particles in a leaf (a performance choice; the thesis refines to 1).
pub const LEAF_SIZE: usize = 8;
const MAX_DEPTH: u32 = 21;
const NONE: u32 = u32::MAX;

/// One tree cell.
#[derive(Debug, Clone)]
pub struct Node {
    /// Cube centre (L).
    pub center: [f64; 3],
    /// Cube half side (L).
    pub half: f64,
    /// Range of `Tree::order` holding this cell's particles.
    pub start: u32,
    /// End (exclusive) of that range.
    pub end: u32,
    /// Children (NONE if absent); empty for leaves.
    pub child: [u32; 8],
    /// Whether the cell is a leaf.
    pub leaf: bool,
    /// Total mass (M).
    pub mass: f64,
    /// Centre of mass (L).
    pub com: [f64; 3],
    /// Traceless quadrupole Σm(3xxᵀ − x²I) about the COM, (xx,yy,zz,xy,xz,yz) (M L²).
    pub quad: [f64; 6],
    /// Largest smoothing length in the cell (L).
    pub hmax: f64,
    /// Tight bounding box of the particles (L).
    pub bmin: [f64; 3],
    /// Tight bounding box, upper corner (L).
    pub bmax: [f64; 3],
}

/// The octree.
#[derive(Debug, Clone)]
pub struct Tree {
    /// Cells; index 0 is the root.
    pub nodes: Vec<Node>,
    /// Particle indices in Morton order.
    pub order: Vec<u32>,
}

fn spread(mut x: u64) -> u64 {
    x &= 0x1f_ffff;
    x = (x | x << 32) & 0x1f00000000ffff;
    x = (x | x << 16) & 0x1f0000ff0000ff;
    x = (x | x << 8) & 0x100f00f00f00f00f;
    x = (x | x << 4) & 0x10c30c30c30c30c3;
    x = (x | x << 2) & 0x1249249249249249;
    x
}

fn dist2_to_box(x: [f64; 3], bmin: [f64; 3], bmax: [f64; 3]) -> f64 {
    let mut d2 = 0.0;
    for k in 0..3 {
        let d = if x[k] < bmin[k] {
            bmin[k] - x[k]
        } else if x[k] > bmax[k] {
            x[k] - bmax[k]
        } else {
            0.0
        };
        d2 += d * d;
    }
    d2
}

impl Tree {
    /// Build the tree for positions `pos`, masses `mass` and smoothing lengths `h`.
    pub fn build(pos: &[[f64; 3]], mass: &[f64], h: &[f64]) -> Tree {
        let n = pos.len();
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in pos {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if n == 0 {
            lo = [0.0; 3];
            hi = [0.0; 3];
        }
        let mut half = 0.0f64;
        let mut center = [0.0; 3];
        for k in 0..3 {
            center[k] = 0.5 * (lo[k] + hi[k]);
            half = half.max(0.5 * (hi[k] - lo[k]));
        }
        half = half * (1.0 + 1e-12) + f64::MIN_POSITIVE.max(1e-300);
        let scale = (1u64 << MAX_DEPTH) as f64 / (2.0 * half);
        let corner = [center[0] - half, center[1] - half, center[2] - half];
        let mut keyed: Vec<(u64, u32)> = pos
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                let mut key = 0u64;
                for k in 0..3 {
                    let c = (((p[k] - corner[k]) * scale) as u64).min((1 << MAX_DEPTH) - 1);
                    key |= spread(c) << (2 - k);
                }
                (key, i as u32)
            })
            .collect();
        keyed.par_sort_unstable();
        let keys: Vec<u64> = keyed.iter().map(|k| k.0).collect();
        let order: Vec<u32> = keyed.iter().map(|k| k.1).collect();
        let mut tree = Tree {
            nodes: Vec::with_capacity(2 * n / LEAF_SIZE + 16),
            order,
        };
        tree.build_node(&keys, pos, mass, h, 0, n as u32, center, half, 0);
        tree
    }

    #[allow(clippy::too_many_arguments)]
    fn build_node(
        &mut self,
        keys: &[u64],
        pos: &[[f64; 3]],
        mass: &[f64],
        h: &[f64],
        start: u32,
        end: u32,
        center: [f64; 3],
        half: f64,
        depth: u32,
    ) -> u32 {
        let idx = self.nodes.len() as u32;
        self.nodes.push(Node {
            center,
            half,
            start,
            end,
            child: [NONE; 8],
            leaf: true,
            mass: 0.0,
            com: [0.0; 3],
            quad: [0.0; 6],
            hmax: 0.0,
            bmin: [f64::INFINITY; 3],
            bmax: [f64::NEG_INFINITY; 3],
        });
        let count = (end - start) as usize;
        if count > LEAF_SIZE && depth < MAX_DEPTH {
            let shift = 3 * (MAX_DEPTH - 1 - depth);
            let mut s = start as usize;
            let mut children = [NONE; 8];
            for oct in 0..8u64 {
                // First position whose octant digit at this depth exceeds `oct`.
                let e = s + keys[s..end as usize].partition_point(|k| (k >> shift) & 7 <= oct);
                if e > s {
                    let q = 0.5 * half;
                    let cc = [
                        center[0] + if oct & 4 != 0 { q } else { -q },
                        center[1] + if oct & 2 != 0 { q } else { -q },
                        center[2] + if oct & 1 != 0 { q } else { -q },
                    ];
                    children[oct as usize] =
                        self.build_node(keys, pos, mass, h, s as u32, e as u32, cc, q, depth + 1);
                }
                s = e;
            }
            let node = &mut self.nodes[idx as usize];
            node.child = children;
            node.leaf = false;
        }
        self.moments(idx, pos, mass, h);
        idx
    }

    fn moments(&mut self, idx: u32, pos: &[[f64; 3]], mass: &[f64], h: &[f64]) {
        let node = self.nodes[idx as usize].clone();
        let mut m = 0.0;
        let mut mx = [0.0; 3];
        let mut hmax = 0.0f64;
        let mut bmin = [f64::INFINITY; 3];
        let mut bmax = [f64::NEG_INFINITY; 3];
        let mut quad = [0.0; 6];
        if node.leaf {
            for &j in &self.order[node.start as usize..node.end as usize] {
                let j = j as usize;
                m += mass[j];
                mx = axpy(mx, mass[j], pos[j]);
                hmax = hmax.max(h[j]);
                for k in 0..3 {
                    bmin[k] = bmin[k].min(pos[j][k]);
                    bmax[k] = bmax[k].max(pos[j][k]);
                }
            }
            let com = if m > 0.0 {
                scale(mx, 1.0 / m)
            } else {
                node.center
            };
            for &j in &self.order[node.start as usize..node.end as usize] {
                let j = j as usize;
                add_quad(&mut quad, mass[j], sub(pos[j], com));
            }
            let nd = &mut self.nodes[idx as usize];
            nd.mass = m;
            nd.com = com;
            nd.quad = quad;
            nd.hmax = hmax;
            nd.bmin = bmin;
            nd.bmax = bmax;
        } else {
            for &c in node.child.iter().filter(|&&c| c != NONE) {
                let cn = &self.nodes[c as usize];
                m += cn.mass;
                mx = axpy(mx, cn.mass, cn.com);
                hmax = hmax.max(cn.hmax);
                for k in 0..3 {
                    bmin[k] = bmin[k].min(cn.bmin[k]);
                    bmax[k] = bmax[k].max(cn.bmax[k]);
                }
            }
            let com = if m > 0.0 {
                scale(mx, 1.0 / m)
            } else {
                node.center
            };
            for &c in node.child.iter().filter(|&&c| c != NONE) {
                let cn = &self.nodes[c as usize];
                for (q, cq) in quad.iter_mut().zip(cn.quad.iter()) {
                    *q += cq;
                }
                add_quad(&mut quad, cn.mass, sub(cn.com, com));
            }
            let nd = &mut self.nodes[idx as usize];
            nd.mass = m;
            nd.com = com;
            nd.quad = quad;
            nd.hmax = hmax;
            nd.bmin = bmin;
            nd.bmax = bmax;
        }
    }

    /// Call `f(j)` for every particle j ≠ `skip` with |x − x_j| < max(r_i, 2h_j)
    /// where r_i = `radius`, i.e. the symmetric neighbour condition
    /// r < 2·max(h_i, h_j) when `radius` = 2h_i. Order: tree order.
    pub fn neighbours(
        &self,
        x: [f64; 3],
        radius: f64,
        pos: &[[f64; 3]],
        h: &[f64],
        skip: usize,
        mut f: impl FnMut(usize, f64),
    ) {
        if self.nodes.is_empty() || self.order.is_empty() {
            return;
        }
        let mut stack = [0u32; 8 * MAX_DEPTH as usize + 8];
        let mut sp = 1;
        stack[0] = 0;
        while sp > 0 {
            sp -= 1;
            let nd = &self.nodes[stack[sp] as usize];
            let reach = radius.max(2.0 * nd.hmax);
            if dist2_to_box(x, nd.bmin, nd.bmax) >= reach * reach {
                continue;
            }
            if nd.leaf {
                for &j in &self.order[nd.start as usize..nd.end as usize] {
                    let j = j as usize;
                    if j == skip {
                        continue;
                    }
                    let d = sub(x, pos[j]);
                    let r2 = dot(d, d);
                    let rr = radius.max(2.0 * h[j]);
                    if r2 < rr * rr {
                        f(j, libm::sqrt(r2));
                    }
                }
            } else {
                // Push in reverse so children are visited in ascending octant order.
                for &c in nd.child.iter().rev() {
                    if c != NONE {
                        stack[sp] = c;
                        sp += 1;
                    }
                }
            }
        }
    }

    /// Softened gravitational acceleration (L T⁻², times 1/G) and potential
    /// (per unit G, L² T⁻² / G) at particle `i` from all others, by Barnes–Hut
    /// with opening angle `theta` on the cell side and quadrupole terms.
    /// Pair softening uses h_ij = (h_i + h_j)/2, or the fixed length `eps`
    /// if given (then h is only used for cell extents).
    pub fn gravity_at(
        &self,
        i: usize,
        theta: f64,
        pos: &[[f64; 3]],
        mass: &[f64],
        h: &[f64],
        eps: Option<f64>,
    ) -> ([f64; 3], f64) {
        let x = pos[i];
        let hi = eps.unwrap_or(h[i]);
        let mut acc = [0.0; 3];
        let mut pot = 0.0;
        if self.nodes.is_empty() {
            return (acc, pot);
        }
        let mut stack = [0u32; 8 * MAX_DEPTH as usize + 8];
        let mut sp = 1;
        stack[0] = 0;
        while sp > 0 {
            sp -= 1;
            let nd = &self.nodes[stack[sp] as usize];
            let d = sub(x, nd.com);
            let r2 = dot(d, d);
            let side = 2.0 * nd.half;
            let soft = hi + eps.unwrap_or(nd.hmax);
            // Barnes–Hut s/d < θ with s the cube side and d measured from the
            // particle to the nearest point of the cell's particle bounding
            // box (a conservative d; with d to the COM the median error at
            // θ = 0.7 is 1.1–1.6e-3, see decision S6).
            let dd = side / theta;
            let de2 = dist2_to_box(x, nd.bmin, nd.bmax);
            let far = !nd.leaf && dd * dd < de2 && dist2_to_box(x, nd.bmin, nd.bmax) >= soft * soft;
            if far {
                let r = libm::sqrt(r2);
                let inv_r = 1.0 / r;
                let inv_r2 = inv_r * inv_r;
                let inv_r3 = inv_r * inv_r2;
                let inv_r5 = inv_r3 * inv_r2;
                let q = &nd.quad;
                let qr = [
                    q[0] * d[0] + q[3] * d[1] + q[4] * d[2],
                    q[3] * d[0] + q[1] * d[1] + q[5] * d[2],
                    q[4] * d[0] + q[5] * d[1] + q[2] * d[2],
                ];
                let rqr = dot(d, qr);
                // a = G[−M r/r³ + Q r/r⁵ − (5/2)(rᵀQr) r/r⁷]
                let s = -nd.mass * inv_r3 - 2.5 * rqr * inv_r5 * inv_r2;
                acc = axpy(acc, s, d);
                acc = axpy(acc, inv_r5, qr);
                pot -= nd.mass * inv_r + 0.5 * rqr * inv_r5;
            } else if nd.leaf {
                for &j in &self.order[nd.start as usize..nd.end as usize] {
                    let j = j as usize;
                    if j == i {
                        continue;
                    }
                    let dj = sub(x, pos[j]);
                    let r = libm::sqrt(dot(dj, dj));
                    let hij = eps.unwrap_or(0.5 * (hi + h[j]));
                    acc = axpy(acc, -mass[j] * grav_force_factor(r, hij), dj);
                    pot -= mass[j] * grav_potential(r, hij);
                }
            } else {
                for &c in nd.child.iter().rev() {
                    if c != NONE {
                        stack[sp] = c;
                        sp += 1;
                    }
                }
            }
        }
        (acc, pot)
    }
}

fn add_quad(q: &mut [f64; 6], m: f64, d: [f64; 3]) {
    let r2 = dot(d, d);
    q[0] += m * (3.0 * d[0] * d[0] - r2);
    q[1] += m * (3.0 * d[1] * d[1] - r2);
    q[2] += m * (3.0 * d[2] * d[2] - r2);
    q[3] += m * 3.0 * d[0] * d[1];
    q[4] += m * 3.0 * d[0] * d[2];
    q[5] += m * 3.0 * d[1] * d[2];
}

/// Direct-summation softened gravity (per unit G) at particle `i`; O(N).
/// Pairwise antisymmetric, so total momentum is conserved to round-off.
pub fn direct_gravity_at(
    i: usize,
    pos: &[[f64; 3]],
    mass: &[f64],
    h: &[f64],
    eps: Option<f64>,
) -> ([f64; 3], f64) {
    let x = pos[i];
    let mut acc = [0.0; 3];
    let mut pot = 0.0;
    for j in 0..pos.len() {
        if j == i {
            continue;
        }
        let d = sub(x, pos[j]);
        let r = libm::sqrt(dot(d, d));
        let hij = eps.unwrap_or(0.5 * (h[i] + h[j]));
        acc = axpy(acc, -mass[j] * grav_force_factor(r, hij), d);
        pot -= mass[j] * grav_potential(r, hij);
    }
    (acc, pot)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn plummer(n: usize, seed: u64) -> (Vec<[f64; 3]>, Vec<f64>, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut pos = Vec::with_capacity(n);
        while pos.len() < n {
            let x: f64 = rng.random::<f64>().max(1e-10);
            let r = 1.0 / (x.powf(-2.0 / 3.0) - 1.0).sqrt();
            if r > 10.0 {
                continue;
            }
            let z: f64 = 2.0 * rng.random::<f64>() - 1.0;
            let ph: f64 = 2.0 * std::f64::consts::PI * rng.random::<f64>();
            let s = (1.0 - z * z).sqrt();
            pos.push([r * s * ph.cos(), r * s * ph.sin(), r * z]);
        }
        (pos, vec![1.0 / n as f64; n], vec![0.01; n])
    }

    #[test]
    fn tree_contains_every_particle_once() {
        let (pos, m, h) = plummer(3000, 1);
        let t = Tree::build(&pos, &m, &h);
        let mut seen = t.order.clone();
        seen.sort();
        assert!(seen.iter().enumerate().all(|(i, &j)| i as u32 == j));
        assert!((t.nodes[0].mass - 1.0).abs() < 1e-12);
    }

    #[test]
    fn neighbour_search_matches_brute_force() {
        let (pos, m, _) = plummer(2000, 2);
        let h: Vec<f64> = (0..pos.len())
            .map(|i| 0.05 + 0.1 * (i % 7) as f64 / 7.0)
            .collect();
        let t = Tree::build(&pos, &m, &h);
        for i in (0..pos.len()).step_by(37) {
            let mut got = Vec::new();
            t.neighbours(pos[i], 2.0 * h[i], &pos, &h, i, |j, _| got.push(j));
            got.sort();
            let want: Vec<usize> = (0..pos.len())
                .filter(|&j| j != i && norm(sub(pos[i], pos[j])) < 2.0 * h[i].max(h[j]))
                .collect();
            assert_eq!(got, want, "particle {i}");
        }
    }

    fn uniform_sphere(n: usize, seed: u64) -> (Vec<[f64; 3]>, Vec<f64>, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut pos = Vec::with_capacity(n);
        while pos.len() < n {
            let p = [
                2.0 * rng.random::<f64>() - 1.0,
                2.0 * rng.random::<f64>() - 1.0,
                2.0 * rng.random::<f64>() - 1.0,
            ];
            if dot(p, p) < 1.0 {
                pos.push(p);
            }
        }
        (pos, vec![1.0 / n as f64; n], vec![0.01; n])
    }

    fn force_errors(pos: &[[f64; 3]], m: &[f64], h: &[f64]) -> (f64, f64, f64) {
        let t = Tree::build(pos, m, h);
        let mut err: Vec<f64> = (0..pos.len())
            .into_par_iter()
            .map(|i| {
                let (a, _) = t.gravity_at(i, 0.7, pos, m, h, None);
                let (b, _) = direct_gravity_at(i, pos, m, h, None);
                norm(sub(a, b)) / norm(b)
            })
            .collect();
        err.sort_by(|a, b| a.partial_cmp(b).unwrap());
        (
            err[err.len() / 2],
            err[err.len() * 99 / 100],
            err[err.len() - 1],
        )
    }

    /// Acceptance: median relative force error at θ = 0.7 below 1e-3 for a
    /// planet-like (uniform) body; the cuspier Plummer sphere is reported.
    #[test]
    fn tree_gravity_vs_direct_summation() {
        let (pos, m, h) = uniform_sphere(5000, 3);
        let (med, p99, max) = force_errors(&pos, &m, &h);
        eprintln!("tree θ=0.7 quad, uniform sphere N=5000: median {med:.3e}, p99 {p99:.3e}, max {max:.3e}");
        let (pos, m, h) = plummer(5000, 3);
        let (pmed, pp99, pmax) = force_errors(&pos, &m, &h);
        eprintln!(
            "tree θ=0.7 quad, Plummer N=5000: median {pmed:.3e}, p99 {pp99:.3e}, max {pmax:.3e}"
        );
        assert!(med < 1e-3, "median {med}");
        assert!(p99 < 1e-2, "p99 {p99}");
        assert!(pmed < 2e-3 && pp99 < 2e-2, "plummer {pmed} {pp99}");
    }

    #[test]
    fn tree_gravity_is_thread_count_independent() {
        let (pos, m, h) = plummer(3000, 4);
        let run = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let t = Tree::build(&pos, &m, &h);
                (0..pos.len())
                    .into_par_iter()
                    .map(|i| t.gravity_at(i, 0.7, &pos, &m, &h, None))
                    .collect::<Vec<_>>()
            })
        };
        let a = run(1);
        let b = run(2);
        assert!(a
            .iter()
            .zip(&b)
            .all(|(x, y)| x.0.map(f64::to_bits) == y.0.map(f64::to_bits)
                && x.1.to_bits() == y.1.to_bits()));
    }
}

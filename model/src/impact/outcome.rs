//! An SPH result in formation terms: remnant masses, compositions and spins, the outcome's
//! regime, and the remnants' states carried from the SPH frame into the N-body frame.

use super::sph_run::{ImpactStage, SphScene};
use super::Contact;
use crate::collision::Regime;
use crate::sph::analysis::Remnant;
use crate::sph::orbit::ImpactStart;
use crate::sph::setup::envelope_gas_id;
use crate::units::{AU_M, AU_PER_YR_M_S, G_SI, M_EARTH_KG};
use crate::vec3::{add, cross, dot, norm, scale, sub};
use serde::{Deserialize, Serialize};

/// Clumps of fewer particles than this are not resolved remnants: their mass is debris.
pub const MIN_REMNANT_PARTICLES: usize = 10;

/// Moment-of-inertia factor I/(MR²) used for the spin period of a remnant (a differentiated
/// rocky planet; Earth's is 0.33).
pub const INERTIA_FACTOR: f64 = 0.33;

/// One remnant of an SPH impact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RemnantOutcome {
    /// Bound mass, M⊕.
    pub mass: f64,
    /// Core-material mass fraction.
    pub core_fraction: f64,
    /// Envelope-gas mass, M⊕.
    pub envelope: f64,
    /// Mass that came from the target, M⊕.
    pub from_target: f64,
    /// Centre of mass, m, and its velocity, m s⁻¹, in the SPH barycentric frame.
    pub com: [f64; 3],
    pub vcom: [f64; 3],
    /// Spin angular momentum about the centre of mass, kg m² s⁻¹ (SPH frame).
    pub spin: [f64; 3],
    /// Spin period 2π I/|L| with I = [`INERTIA_FACTOR`] M R², h.
    pub spin_period_h: f64,
    /// Radius of the central body, km.
    pub radius_km: f64,
    /// Particles.
    pub n: usize,
}

/// The outcome of one SPH impact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SphOutcome {
    /// Regime, classified from the remnants (decision H5).
    pub regime: Regime,
    pub largest: RemnantOutcome,
    /// None when no second clump of at least [`MIN_REMNANT_PARTICLES`] exists.
    pub second: Option<RemnantOutcome>,
    /// Bound disc around the largest remnant, M⊕.
    pub disc_mass: f64,
    /// Mass bound to no clump, M⊕.
    pub escaping_mass: f64,
    /// Everything in no kept remnant, M⊕: the debris of the mass budget.
    pub debris: f64,
    /// Simulated time after first contact at the end, h.
    pub time_after_contact_h: f64,
    /// Target and impactor masses, M⊕.
    pub m_target: f64,
    pub m_impactor: f64,
    /// The SPH frame's contact basis: line of centres, in-plane normal, orbit normal.
    pub contact_frame: [[f64; 3]; 3],
}

fn remnant(r: &Remnant, core_ids: &[u32], gas_id: u32) -> RemnantOutcome {
    let by = |keep: &dyn Fn(u32) -> bool| -> f64 {
        r.material_mass
            .iter()
            .filter(|(id, _)| keep(*id))
            .map(|(_, m)| m)
            .sum()
    };
    let core = by(&|id| core_ids.contains(&id) && id != gas_id);
    let env = by(&|id| id == gas_id);
    let l = norm(r.spin);
    let inertia = INERTIA_FACTOR * r.mass * r.radius * r.radius;
    RemnantOutcome {
        mass: r.mass / M_EARTH_KG,
        core_fraction: if r.mass > 0.0 { core / r.mass } else { 0.0 },
        envelope: env / M_EARTH_KG,
        from_target: r.from_target / M_EARTH_KG,
        com: r.com,
        vcom: r.vcom,
        spin: r.spin,
        spin_period_h: if l > 0.0 {
            std::f64::consts::TAU * inertia / l / 3600.0
        } else {
            f64::INFINITY
        },
        radius_km: r.radius / 1e3,
        n: r.n,
    }
}

/// Regime of an SPH outcome, in the collision model's names (masses M⊕): hit-and-run when a
/// second remnant of at least 10 % of the impactor is mostly impactor material; perfect merge
/// when the largest holds ≥ 95 % of the total; super-catastrophic below 10 % of it;
/// disruption (partial accretion or erosion) otherwise.
pub fn classify(m_t: f64, m_i: f64, largest: f64, second: Option<&RemnantOutcome>) -> Regime {
    let total = m_t + m_i;
    if let Some(s) = second {
        if s.mass >= 0.1 * m_i && s.from_target < 0.5 * s.mass {
            return Regime::HitAndRun;
        }
    }
    if largest >= 0.95 * total {
        Regime::PerfectMerge
    } else if largest < 0.1 * total {
        Regime::SuperCatastrophic
    } else {
        Regime::Disruption
    }
}

/// The regime classes compared between SPH and the scaling laws: graze-and-merge and perfect
/// merge are one class (SPH at a day after contact cannot tell them apart).
pub fn regime_class(r: Regime) -> &'static str {
    match r {
        Regime::PerfectMerge | Regime::GrazeAndMerge | Regime::EnvelopeMerge => "merge",
        Regime::HitAndRun => "hit_and_run",
        Regime::Disruption => "disruption",
        Regime::SuperCatastrophic => "super_catastrophic",
    }
}

impl SphOutcome {
    /// The outcome of `stage` (its last analysis) for `scene`.
    pub fn from_analysis(scene: &SphScene, stage: &ImpactStage) -> SphOutcome {
        let a = &stage.last;
        let core_ids = [scene.target.core.swift_id(), scene.impactor.core.swift_id()];
        let gas_id = envelope_gas_id();
        let largest = remnant(&a.largest, &core_ids, gas_id);
        let second =
            (a.second.n >= MIN_REMNANT_PARTICLES).then(|| remnant(&a.second, &core_ids, gas_id));
        let (m_t, m_i) = (scene.target.mass_earth, scene.impactor.mass_earth);
        let kept = largest.mass + second.as_ref().map_or(0.0, |s| s.mass);
        SphOutcome {
            regime: classify(m_t, m_i, largest.mass, second.as_ref()),
            debris: (m_t + m_i - kept).max(0.0),
            disc_mass: a.largest.disc_mass / M_EARTH_KG,
            escaping_mass: a.escaping_mass / M_EARTH_KG,
            time_after_contact_h: (stage.sim.state.t + stage.start.t0) / 3600.0,
            largest,
            second,
            m_target: m_t,
            m_impactor: m_i,
            contact_frame: {
                let (r, v) = sph_contact(&stage.start);
                contact_frame(r, v)
            },
        }
    }
}

/// Orthonormal frame of an incoming pair at contact: the relative position, its in-plane
/// normal towards the motion, and the orbit normal. A head-on pair (no orbital plane) takes
/// the axis least aligned with the line of centres to fix the plane.
fn contact_frame(r: [f64; 3], v: [f64; 3]) -> [[f64; 3]; 3] {
    let e1 = scale(r, 1.0 / norm(r));
    let h = cross(r, v);
    let e3 = if norm(h) > 1e-12 * norm(r) * norm(v) {
        scale(h, 1.0 / norm(h))
    } else {
        let k = (0..3)
            .min_by(|&a, &b| e1[a].abs().total_cmp(&e1[b].abs()))
            .unwrap_or(2);
        let mut axis = [0.0; 3];
        axis[k] = 1.0;
        let n = cross(e1, axis);
        scale(n, 1.0 / norm(n))
    };
    [e1, cross(e3, e1), e3]
}

/// Relative position at first contact of the SPH start orbit (impactor − target, SPH frame)
/// and a velocity with the orbit's angular momentum: the incoming point at r_coll of the conic
/// through (r0, v0), found from its eccentricity vector (μ = v_esc² r_coll / 2).
fn sph_contact(st: &ImpactStart) -> ([f64; 3], [f64; 3]) {
    let h = cross(st.r0, st.v0);
    let hn = norm(h);
    if hn <= 1e-12 * norm(st.r0) * norm(st.v0) {
        // Head-on: the line of centres does not turn.
        return (scale(st.r0, 1.0 / norm(st.r0)), st.v0);
    }
    let mu = 0.5 * st.v_esc * st.v_esc * st.r_coll;
    let ecc = sub(
        scale(cross(st.v0, h), 1.0 / mu),
        scale(st.r0, 1.0 / norm(st.r0)),
    );
    let e = norm(ecc).max(1e-300);
    let p = hn * hn / mu;
    let pp = scale(ecc, 1.0 / e);
    let q = scale(cross(h, pp), 1.0 / hn);
    // Incoming branch: negative true anomaly.
    let f = -libm::acos(((p / st.r_coll - 1.0) / e).clamp(-1.0, 1.0));
    let rc = add(scale(pp, libm::cos(f)), scale(q, libm::sin(f)));
    (rc, scale(cross(h, rc), 1.0 / hn))
}

/// Rotates `w` from frame `from` into frame `to`.
fn rotate(w: [f64; 3], from: &[[f64; 3]; 3], to: &[[f64; 3]; 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for k in 0..3 {
        out = add(out, scale(to[k], dot(w, from[k])));
    }
    out
}

/// A remnant as an N-body body: mass (M_sun), position (AU) and velocity (AU yr⁻¹) in the
/// N-body frame, envelope (M_sun), and which body it replaces (0 target, 1 impactor).
#[derive(Debug, Clone, PartialEq)]
pub struct RemnantBody {
    pub mass: f64,
    pub x: [f64; 3],
    pub v: [f64; 3],
    pub envelope: f64,
    pub source: usize,
}

/// The kept remnants in the N-body frame, on the diverging states SPH gives, about the pair's
/// centre of mass at contact. A second remnant still bound to the largest on an orbit that
/// returns inside their radii is merged into it (as D7 merges a bound scaling-law pair); the
/// bool says whether that happened.
pub fn remnant_bodies(out: &SphOutcome, c: &Contact) -> (Vec<RemnantBody>, bool) {
    let m_pair = c.m_target + c.m_impactor;
    let xc = scale(
        add(
            scale(c.x_target, c.m_target),
            scale(c.x_impactor, c.m_impactor),
        ),
        1.0 / m_pair,
    );
    let vc = scale(
        add(
            scale(c.v_target, c.m_target),
            scale(c.v_impactor, c.m_impactor),
        ),
        1.0 / m_pair,
    );
    let from = out.contact_frame;
    let to = contact_frame(sub(c.x_impactor, c.x_target), sub(c.v_impactor, c.v_target));
    let msun = M_EARTH_KG / crate::units::M_SUN_KG;
    let body = |r: &RemnantOutcome, source: usize| RemnantBody {
        mass: r.mass * msun,
        x: add(xc, scale(rotate(r.com, &from, &to), 1.0 / AU_M)),
        v: add(vc, scale(rotate(r.vcom, &from, &to), 1.0 / AU_PER_YR_M_S)),
        envelope: r.envelope * msun,
        source,
    };
    let mut bodies = vec![body(&out.largest, 0)];
    let mut merged = false;
    if let Some(s) = &out.second {
        let l = &out.largest;
        let dr = sub(s.com, l.com);
        let dv = sub(s.vcom, l.vcom);
        let mu = G_SI * (l.mass + s.mass) * M_EARTH_KG;
        let eps = 0.5 * dot(dv, dv) - mu / norm(dr);
        let h = norm(cross(dr, dv));
        let returns = eps < 0.0 && {
            let a = -mu / (2.0 * eps);
            let e = (1.0 - h * h / (mu * a)).max(0.0).sqrt();
            a * (1.0 - e) < (l.radius_km + s.radius_km) * 1e3
        };
        if returns {
            let b = &mut bodies[0];
            let t = body(s, 1);
            let m = b.mass + t.mass;
            b.x = scale(add(scale(b.x, b.mass), scale(t.x, t.mass)), 1.0 / m);
            b.v = scale(add(scale(b.v, b.mass), scale(t.v, t.mass)), 1.0 / m);
            b.envelope += t.envelope;
            b.mass = m;
            merged = true;
        } else {
            bodies.push(body(s, 1));
        }
    }
    (bodies, merged)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nbody::kepler;
    use crate::sph::orbit::ImpactGeometry;

    fn geometry(angle: f64) -> ImpactGeometry {
        ImpactGeometry {
            m_tar: 0.6 * M_EARTH_KG,
            m_imp: 0.3 * M_EARTH_KG,
            r_tar: 5.5e6,
            r_imp: 4.4e6,
            v_over_vesc: 1.3,
            angle_deg: angle,
            separation: 3.0,
        }
    }

    /// The contact point of the SPH start orbit is where the two-body orbit from the start
    /// state reaches r_coll (Kepler propagation over −t0), to 1e-9 in direction.
    #[test]
    fn the_sph_contact_direction_is_where_the_start_orbit_reaches_r_coll() {
        for angle in [0.0, 20.0, 45.0, 75.0] {
            let g = geometry(angle);
            let st = g.start(G_SI).unwrap();
            let (rc, _) = sph_contact(&st);
            let mu = G_SI * (g.m_tar + g.m_imp);
            let (x, _) = kepler::propagate(mu, st.r0, st.v0, -st.t0);
            assert!(
                (norm(x) / st.r_coll - 1.0).abs() < 1e-6,
                "contact at {}",
                norm(x)
            );
            let d = norm(sub(scale(x, 1.0 / norm(x)), rc));
            assert!(d < 1e-9, "angle {angle}: direction off by {d}");
        }
    }

    /// Bodies placed at the SPH contact state map onto the N-body contact state, whatever
    /// the N-body frame's orientation: positions and velocities to 1e-9 (relative).
    #[test]
    fn remnants_at_the_contact_state_map_onto_the_nbody_contact() {
        let g = geometry(40.0);
        let st = g.start(G_SI).unwrap();
        let mu = G_SI * (g.m_tar + g.m_imp);
        let (xc, vc) = kepler::propagate(mu, st.r0, st.v0, -st.t0);
        let (ft, fi) = (g.m_imp / (g.m_tar + g.m_imp), g.m_tar / (g.m_tar + g.m_imp));
        let rem = |m: f64, com, vcom| RemnantOutcome {
            mass: m / M_EARTH_KG,
            core_fraction: 0.3,
            envelope: 0.0,
            from_target: 0.0,
            com,
            vcom,
            spin: [0.0; 3],
            spin_period_h: f64::INFINITY,
            radius_km: 1.0,
            n: 100,
        };
        let out = SphOutcome {
            regime: Regime::HitAndRun,
            largest: rem(g.m_tar, scale(xc, -ft), scale(vc, -ft)),
            second: Some(rem(g.m_imp, scale(xc, fi), scale(vc, fi))),
            disc_mass: 0.0,
            escaping_mass: 0.0,
            debris: 0.0,
            time_after_contact_h: 0.0,
            m_target: 0.6,
            m_impactor: 0.3,
            contact_frame: {
                let (r, v) = sph_contact(&st);
                contact_frame(r, v)
            },
        };
        // An N-body frame rotated by 1 rad about (1, 2, 3), centred at 1 AU, in AU and AU/yr.
        let axis = scale([1.0, 2.0, 3.0], 1.0 / 14f64.sqrt());
        let rot = |w: [f64; 3]| {
            let (c, s) = (1f64.cos(), 1f64.sin());
            add(
                add(scale(w, c), scale(cross(axis, w), s)),
                scale(axis, dot(axis, w) * (1.0 - c)),
            )
        };
        let msun = M_EARTH_KG / crate::units::M_SUN_KG;
        let (x0, v0) = ([1.0, 0.0, 0.0], [0.0, std::f64::consts::TAU, 0.0]);
        let at = |f: f64| add(x0, scale(rot(scale(xc, f)), 1.0 / AU_M));
        let vat = |f: f64| add(v0, scale(rot(scale(vc, f)), 1.0 / AU_PER_YR_M_S));
        let c = Contact {
            x_target: at(-ft),
            v_target: vat(-ft),
            x_impactor: at(fi),
            v_impactor: vat(fi),
            m_target: 0.6 * msun,
            m_impactor: 0.3 * msun,
            r_target: 1e-5,
            r_impactor: 1e-5,
        };
        let (bodies, merged) = remnant_bodies(&out, &c);
        assert!(!merged && bodies.len() == 2);
        for (b, (x, v)) in bodies
            .iter()
            .zip([(c.x_target, c.v_target), (c.x_impactor, c.v_impactor)])
        {
            let dx = norm(sub(sub(b.x, x0), sub(x, x0))) / norm(sub(x, x0));
            let dv = norm(sub(sub(b.v, v0), sub(v, v0))) / norm(sub(v, v0));
            assert!(dx < 1e-9 && dv < 1e-9, "dx {dx}, dv {dv}");
        }
    }

    #[test]
    fn regimes_follow_the_remnants() {
        let s = |mass: f64, from_target: f64| RemnantOutcome {
            mass,
            core_fraction: 0.3,
            envelope: 0.0,
            from_target,
            com: [0.0; 3],
            vcom: [0.0; 3],
            spin: [0.0; 3],
            spin_period_h: 1.0,
            radius_km: 1.0,
            n: 100,
        };
        assert_eq!(
            classify(1.0, 0.5, 1.0, Some(&s(0.4, 0.0))),
            Regime::HitAndRun
        );
        assert_eq!(classify(1.0, 0.5, 1.46, None), Regime::PerfectMerge);
        assert_eq!(classify(1.0, 0.5, 1.2, None), Regime::Disruption);
        assert_eq!(classify(1.0, 0.5, 0.1, None), Regime::SuperCatastrophic);
        // A second clump of target material is a fragment, not a surviving impactor.
        assert_eq!(
            classify(1.0, 0.5, 0.9, Some(&s(0.2, 0.2))),
            Regime::Disruption
        );
    }
}

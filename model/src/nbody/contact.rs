//! A contact settled by the run's collision model: perfect merging, or the remnants of the
//! scaling-law and envelope models (`crate::collision`) in place of the pair, with the
//! envelopes carried over by body name.
//!
//! Units: AU, M_sun, Gaussian year (G = 4π²); velocities AU/yr; angles in degrees.

use super::event_log::EventRecord;
use super::run::{Envelope, NbodyRun};
use super::Body;
use crate::collision::{self, CollisionModel, EnvelopeOutcome, Regime, Resolver, Units};
use crate::run::RunError;
use crate::units::G_AU_MSUN_YR;

/// What one resolved collision left: remnant masses (M_sun, largest first) and debris (M_sun).
pub(crate) struct Collided {
    pub(crate) regime: Regime,
    pub(crate) masses: Vec<f64>,
    pub(crate) debris: f64,
    pub(crate) envelope: Option<EnvelopeOutcome>,
    /// (v_imp/v_esc, angle in degrees, γ) at contact.
    pub(crate) impact: Option<(f64, f64, f64)>,
}

impl Collided {
    /// Writes the outcome into the event's record.
    pub(crate) fn fill(self, record: &mut EventRecord) {
        record.regime = Some(self.regime);
        record.remnant_masses = Some(self.masses);
        record.debris_mass = Some(self.debris);
        record.envelope = self.envelope;
        if let Some((v, angle, gamma)) = self.impact {
            record.v_ratio = Some(v);
            record.angle = Some(angle);
            record.gamma = Some(gamma);
        }
    }
}

/// (v_imp/v_esc, impact angle in degrees, γ = m_imp/m_tar) of two massive bodies at contact,
/// from the two-body corrected impact geometry [E17 (5.4)–(5.7)]; None for a massless body
/// or a pair whose orbit never reaches contact.
pub(crate) fn impact_of(a: &Body, b: &Body) -> Option<(f64, f64, f64)> {
    if a.mass <= 0.0 || b.mass <= 0.0 {
        return None;
    }
    // The more massive is the target, the first on a tie (as the outcome model takes it).
    let (t, i) = if b.mass > a.mass { (b, a) } else { (a, b) };
    let c = |x: &Body| collision::Body::new(x.mass, x.radius, x.x, x.v);
    let iq = collision::impact_quantities(&c(t), &c(i), G_AU_MSUN_YR).ok()?;
    Some((iq.v_coll / iq.v_esc, iq.theta.to_degrees(), i.mass / t.mass))
}

impl<H> NbodyRun<H> {
    /// Resolves the contact of bodies `i` and `j` with the run's collision model. The largest
    /// remnant takes the target's name and disc forces, the second the impactor's. Massless
    /// bodies and the `merge` model use perfect merging, which keeps both envelopes. After a
    /// scaling-law outcome (envelopes ≤ 1 %, D8) the envelopes count as remnant mass and no
    /// remnant carries one; after the envelope model the largest remnant keeps what it says.
    pub(crate) fn collide(&mut self, i: usize, j: usize) -> Result<Collided, RunError> {
        let names = [
            self.sim.bodies[i].name.clone(),
            self.sim.bodies[j].name.clone(),
        ];
        let gone = names.clone().map(|n| self.envelopes.remove(&n));
        let (a, b) = (&self.sim.bodies[i], &self.sim.bodies[j]);
        let impact = impact_of(a, b);
        if self.collision_model == CollisionModel::Merge || a.mass <= 0.0 || b.mass <= 0.0 {
            let m = a.mass + b.mass;
            let keep = if b.mass > a.mass {
                &names[1]
            } else {
                &names[0]
            };
            let env: f64 = gone.iter().flatten().map(|e| e.mass).sum();
            if env > 0.0 {
                // Binding energies of two envelopes do not add; the merged one is estimated.
                self.envelopes.insert(
                    keep.clone(),
                    Envelope {
                        mass: env,
                        binding_energy: None,
                    },
                );
            }
            self.sim.merge(i, j);
            return Ok(Collided {
                regime: Regime::PerfectMerge,
                masses: vec![m],
                debris: 0.0,
                envelope: None,
                impact,
            });
        }
        let to_c = |b: &Body| {
            let mut c = collision::Body::new(b.mass, b.radius, b.x, b.v);
            let k = usize::from(b.name == names[1]);
            if let Some(e) = gone[k] {
                c.envelope_mass = Some(e.mass);
                c.envelope_binding_energy = e.binding_energy;
            }
            c
        };
        let out = Resolver::new(self.collision_model, Units::AuYrMsun)
            .resolve(&to_c(a), &to_c(b))
            .map_err(|e| {
                RunError::Numerical(format!(
                    "collision of {} and {} at t = {} yr: {e}",
                    a.name, b.name, self.sim.t
                ))
            })?;
        let sources = if out.target_index == 0 {
            [i, j]
        } else {
            [j, i]
        };
        let remnants: Vec<Body> = out
            .remnants
            .iter()
            .zip(sources)
            .map(|(r, src)| {
                let name = self.sim.bodies[src].name.clone();
                if r.envelope_mass > 0.0 {
                    self.envelopes.insert(
                        name.clone(),
                        Envelope {
                            mass: r.envelope_mass,
                            binding_energy: None,
                        },
                    );
                }
                Body {
                    name,
                    mass: r.mass,
                    radius: r.radius,
                    x: r.x,
                    v: r.v,
                    damping: self.sim.bodies[src].damping,
                }
            })
            .collect();
        let masses = remnants.iter().map(|b| b.mass).collect();
        self.sim.replace(&[i, j], remnants);
        Ok(Collided {
            regime: out.regime,
            masses,
            debris: out.debris_mass,
            envelope: out.envelope,
            impact,
        })
    }
}

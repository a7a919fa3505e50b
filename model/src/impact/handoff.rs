//! The N-body side of the hand-off: a qualifying collision becomes an [`ImpactRequest`] (and,
//! in resolve mode, parks the run), and an SPH outcome becomes remnant bodies.

use super::outcome::{regime_class, remnant_bodies, SphOutcome};
use super::sph_run::{BodyInput, SphScene};
use super::{Contact, ImpactRequest, Prediction, Resolution, SphMode, SphPolicy};
use crate::nbody::contact::{impact_of, Collided};
use crate::nbody::{Body, ContactHook, Envelope, EventRecord, NbodyRun, Pending, SphNote};
use crate::run::RunError;
use crate::units::M_EARTH_MSUN;
use serde::{Deserialize, Serialize};

/// An envelope needs this many SPH particles to be a layer of its own; a thinner one counts
/// as mantle mass (as the scaling laws count envelopes ≤ 1 % as remnant mass, D8).
pub const MIN_ENVELOPE_PARTICLES: f64 = 10.0;

/// The SPH hand-off's state in a run's N-body, serialised inside the run.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct SphHandOff {
    /// The policy; None: the collision model settles every collision.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sph: Option<SphPolicy>,
    /// The collision parked for its SPH outcome (resolve mode); nothing advances meanwhile.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pending: Option<Pending>,
    /// Every SPH request made so far, in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub impacts: Vec<ImpactRequest>,
}

impl ContactHook for SphHandOff {
    fn contact(
        run: &mut NbodyRun<Self>,
        i: usize,
        j: usize,
        record: &mut EventRecord,
    ) -> Result<bool, RunError> {
        run.hand_off(i, j, record)
    }

    fn parked(&self) -> bool {
        self.pending.is_some()
    }
}

impl NbodyRun<SphHandOff> {
    /// Applies the SPH policy to the contact of bodies `i`, `j`: notes the decision in
    /// `record`, queues a request, and in resolve mode parks the run (returns true; the
    /// collision is then settled by [`NbodyRun::resolve_pending`]).
    pub(crate) fn hand_off(
        &mut self,
        i: usize,
        j: usize,
        record: &mut EventRecord,
    ) -> Result<bool, RunError> {
        let Some(policy) = self.hook.sph.clone().filter(|p| p.mode != SphMode::Off) else {
            return Ok(false);
        };
        let (a, b) = (&self.sim.bodies[i], &self.sim.bodies[j]);
        if a.mass <= 0.0 || b.mass <= 0.0 {
            return Ok(false);
        }
        // The more massive is the target, the first on a tie (as the collision model takes it).
        let (t, k) = if b.mass > a.mass { (j, i) } else { (i, j) };
        let (bt, bi) = (&self.sim.bodies[t], &self.sim.bodies[k]);
        let env = |b: &Body| self.envelopes.get(&b.name).map_or(0.0, |e| e.mass) / M_EARTH_MSUN;
        let (m_t, m_i) = (bt.mass / M_EARTH_MSUN, bi.mass / M_EARTH_MSUN);
        let (env_t, env_i) = (env(bt), env(bi));
        let key = self.events.len() as u64;
        let note = |decision: &str, reason: String| SphNote {
            key: None,
            decision: decision.into(),
            reason,
            time_offset_h: None,
        };
        if let Err(reason) = policy.qualifies(m_t, m_i, env_t, env_i) {
            record.sph = Some(note("not_qualified", reason));
            return Ok(false);
        }
        let Some((v_ratio, angle, gamma)) = impact_of(a, b) else {
            record.sph = Some(note("not_qualified", "no two-body contact geometry".into()));
            return Ok(false);
        };
        let n_t = policy.particles as f64 * m_t / (m_t + m_i);
        let input = |m: f64, e: f64, n: f64| {
            // An envelope too thin for its own particles counts as mantle (see above).
            let f_env = if e / m * n >= MIN_ENVELOPE_PARTICLES {
                e / m
            } else {
                0.0
            };
            BodyInput {
                core: policy.core,
                mantle: policy.mantle,
                envelope_fraction: f_env,
                ..BodyInput::new(m, policy.core_fraction * (1.0 - f_env))
            }
        };
        // Through JSON, so that every key the request leaves out takes its serde default.
        let scene: SphScene = serde_json::from_value(serde_json::json!({
            "kind": "sph",
            "target": input(m_t, env_t, n_t),
            "impactor": input(m_i, env_i, policy.particles as f64 - n_t),
            "n_particles": policy.particles,
            // Grazing contacts sit at the geometry's limit (angle < 90°).
            "v_over_vesc": v_ratio.min(100.0),
            "angle_deg": angle.min(89.9),
            "duration_h": policy.duration,
            "after_contact": true,
            "output_every_h": policy.output_every(),
        }))
        .map_err(|e| RunError::Numerical(format!("sph request: {e}")))?;
        if let Err(e) = scene.validate() {
            record.sph = Some(note(
                "not_qualified",
                format!("no valid SPH scene: scene: {e}"),
            ));
            return Ok(false);
        }
        // The collision model's outcome of the same contact, on a copy.
        let predicted = self.clone().collide(i, j)?;
        let msum: f64 = predicted.masses.iter().sum();
        let to_e = |m: f64| m / M_EARTH_MSUN;
        let request = ImpactRequest {
            key,
            mode: policy.mode,
            t: self.sim.t,
            target: bt.name.clone(),
            impactor: bi.name.clone(),
            m_target: m_t,
            m_impactor: m_i,
            env_target: env_t,
            env_impactor: env_i,
            v_ratio,
            angle,
            gamma,
            scene,
            predicted: Prediction {
                regime: regime_class(predicted.regime).into(),
                m_largest: to_e(predicted.masses.first().copied().unwrap_or(0.0)),
                m_second: to_e(predicted.masses.get(1).copied().unwrap_or(0.0)),
                debris: to_e(bt.mass + bi.mass - msum),
            },
            contact: Contact {
                x_target: bt.x,
                v_target: bt.v,
                x_impactor: bi.x,
                v_impactor: bi.v,
                m_target: bt.mass,
                m_impactor: bi.mass,
                r_target: bt.radius,
                r_impactor: bi.radius,
            },
            max_jobs: policy.max_jobs,
        };
        self.hook.impacts.push(request);
        if policy.mode == SphMode::Record {
            record.sph = Some(SphNote {
                key: Some(key),
                decision: "recorded".into(),
                reason:
                    "sph.mode = record: the collision model settles it; SPH runs for comparison"
                        .into(),
                time_offset_h: None,
            });
            return Ok(false);
        }
        self.hook.pending = Some(Pending {
            i,
            j,
            record: record.clone(),
            key,
        });
        Ok(true)
    }

    /// The request of the parked collision, if any.
    pub fn pending_impact(&self) -> Option<&ImpactRequest> {
        let p = self.hook.pending.as_ref()?;
        self.hook.impacts.iter().find(|r| r.key == p.key)
    }

    /// Settles the parked collision with `resolution` and records the event.
    pub fn resolve_pending(&mut self, resolution: Resolution) -> Result<(), RunError> {
        let Some(p) = self.hook.pending.take() else {
            return Err(RunError::Numerical(
                "no collision is waiting for an SPH outcome".into(),
            ));
        };
        let request = self
            .hook
            .impacts
            .iter()
            .find(|r| r.key == p.key)
            .cloned()
            .ok_or_else(|| RunError::Numerical(format!("no SPH request {}", p.key)))?;
        let mut record = p.record;
        match resolution {
            Resolution::Sph(out) => {
                let (collided, merged) = self.apply_sph(p.i, p.j, &request, &out);
                collided.fill(&mut record);
                let mut reason = format!(
                    "SPH outcome applied ({} particles, {:.2} h after contact)",
                    request.scene.n_particles, out.time_after_contact_h
                );
                if merged {
                    reason.push_str("; bound second remnant returning to contact merged (D7)");
                }
                record.sph = Some(SphNote {
                    key: Some(p.key),
                    decision: "resolved".into(),
                    reason,
                    time_offset_h: Some(out.time_after_contact_h),
                });
            }
            Resolution::Fallback(reason) => {
                self.collide(p.i, p.j)?.fill(&mut record);
                record.sph = Some(SphNote {
                    key: Some(p.key),
                    decision: "fallback".into(),
                    reason,
                    time_offset_h: None,
                });
            }
        }
        self.events.push(record);
        Ok(())
    }

    /// Replaces the pair by the SPH remnants: the largest takes the target's name and disc
    /// forces, the second the impactor's; radii scale as m^{1/3} from the body each replaces.
    /// Debris is what the remnants do not hold, so the mass budget closes exactly.
    fn apply_sph(
        &mut self,
        i: usize,
        j: usize,
        request: &ImpactRequest,
        out: &SphOutcome,
    ) -> (Collided, bool) {
        let impact = impact_of(&self.sim.bodies[i], &self.sim.bodies[j]);
        let (t, k) = if self.sim.bodies[i].name == request.target {
            (i, j)
        } else {
            (j, i)
        };
        for n in [&request.target, &request.impactor] {
            self.envelopes.remove(n);
        }
        let (rb, merged) = remnant_bodies(out, &request.contact);
        let remnants: Vec<Body> = rb
            .iter()
            .map(|r| {
                let src = &self.sim.bodies[if r.source == 0 { t } else { k }];
                if r.envelope > 0.0 {
                    self.envelopes.insert(
                        src.name.clone(),
                        Envelope {
                            mass: r.envelope,
                            binding_energy: None,
                        },
                    );
                }
                Body {
                    name: src.name.clone(),
                    mass: r.mass,
                    radius: src.radius * libm::cbrt(r.mass / src.mass),
                    x: r.x,
                    v: r.v,
                    damping: src.damping,
                }
            })
            .collect();
        let masses: Vec<f64> = remnants.iter().map(|b| b.mass).collect();
        let debris = (request.contact.m_target + request.contact.m_impactor
            - masses.iter().sum::<f64>())
        .max(0.0);
        self.sim.replace(&[i, j], remnants);
        (
            Collided {
                regime: out.regime,
                masses,
                debris,
                envelope: None,
                impact,
            },
            merged,
        )
    }
}

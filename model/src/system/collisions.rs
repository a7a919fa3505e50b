//! Collisions in a formation run: N-body events mapped onto the planets, and the giant
//! impacts handed to SPH and settled.

use super::*;

impl SystemRun {
    /// Maps new N-body events onto the planets.
    pub(super) fn handle_events(&mut self) {
        let m_e = |m_sun: f64| m_sun * M_SUN_G / M_EARTH_G;
        while self.events_seen < self.nbody.events.len() {
            let ev = self.nbody.events[self.events_seen].clone();
            self.events_seen += 1;
            let alive =
                |name: &str, sim: &Simulation| sim.bodies.iter().position(|b| b.name == name);
            match ev.kind {
                EventKind::Ejection | EventKind::Star => {
                    let name = &ev.bodies[0];
                    let k = self.planet_index(name);
                    let (_, p) = self.planets.remove(k);
                    let fate = if ev.kind == EventKind::Ejection {
                        Fate::Ejected
                    } else {
                        Fate::CollidedWithStar
                    };
                    self.budget.body_lost(fate, p.m_total() / M_SUN_G);
                    self.update_record(name, &p, ev.t, fate);
                }
                EventKind::Collision => {
                    let (a, b) = (&ev.bodies[0], &ev.bodies[1]);
                    let (ka, kb) = (self.planet_index(a), self.planet_index(b));
                    let (ma, mb) = (self.planets[ka].1.m_total(), self.planets[kb].1.m_total());
                    // The outcome model takes the more massive as the target (first on a tie).
                    let (target, impactor) = if mb > ma { (b, a) } else { (a, b) };
                    let env_before = self.planets[ka].1.m_env + self.planets[kb].1.m_env;
                    let debris = ev.debris_mass.unwrap_or(0.0);
                    let idx = self.collisions.len();
                    let mut env_after = 0.0;
                    for name in [target, impactor] {
                        let k = self.planet_index(name);
                        match alive(name, &self.nbody.sim) {
                            Some(j) => {
                                let body = &self.nbody.sim.bodies[j];
                                let env = self.nbody.envelopes.get(name).map_or(0.0, |e| e.mass);
                                let p = &mut self.planets[k].1;
                                p.m_env = env * M_SUN_G;
                                p.m_core = body.mass * M_SUN_G - p.m_env;
                                keep_phase(p);
                                env_after += p.m_env;
                                let p = p.clone();
                                self.update_record(name, &p, ev.t, Fate::Survived);
                                let r = self.records.iter_mut().find(|r| r.name == *name);
                                if let Some(r) = r {
                                    r.from_collision = Some(idx);
                                }
                            }
                            None => {
                                let (_, p) = self.planets.remove(k);
                                let fate = if alive(
                                    if name == target { impactor } else { target },
                                    &self.nbody.sim,
                                )
                                .is_some()
                                {
                                    Fate::Merged
                                } else {
                                    Fate::Destroyed
                                };
                                self.update_record(name, &p, ev.t, fate);
                            }
                        }
                    }
                    self.budget.debris(debris);
                    let m_t = if mb > ma { mb } else { ma };
                    let m_i = if mb > ma { ma } else { mb };
                    self.collisions.push(CollisionRecord {
                        t: ev.t,
                        target: target.clone(),
                        impactor: impactor.clone(),
                        m_target: m_t / M_EARTH_G,
                        m_impactor: m_i / M_EARTH_G,
                        regime: ev
                            .regime
                            .map(|r| {
                                serde_json::to_value(r)
                                    .ok()
                                    .and_then(|v| v.as_str().map(str::to_string))
                                    .unwrap_or_default()
                            })
                            .unwrap_or_default(),
                        remnant_masses: ev
                            .remnant_masses
                            .unwrap_or_default()
                            .into_iter()
                            .map(m_e)
                            .collect(),
                        debris: m_e(debris),
                        envelope_lost: ((env_before - env_after) / M_EARTH_G).max(0.0),
                        model: self.config.nbody.collision_model,
                        v_ratio: ev.v_ratio,
                        angle: ev.angle,
                        gamma: ev.gamma,
                        sph: ev.sph,
                    });
                }
            }
        }
        // Keep the planets in the N-body's body order (remnants are appended there).
        let order: Vec<String> = self
            .nbody
            .sim
            .bodies
            .iter()
            .map(|b| b.name.clone())
            .collect();
        self.planets
            .sort_by_key(|(name, _)| order.iter().position(|n| n == name));
    }

    fn planet_index(&self, name: &str) -> usize {
        self.planets
            .iter()
            .position(|(n, _)| n == name)
            .expect("every N-body body is a planet")
    }

    pub(super) fn update_record(&mut self, name: &str, p: &Planet, t: f64, fate: Fate) {
        if let Some(r) = self.records.iter_mut().find(|r| r.name == name) {
            let from = r.from_collision;
            let formed = r.t_formed;
            *r = record(name, p, formed, from);
            r.t = t;
            r.fate = fate;
            if !fate.is_present() {
                let r = r.clone();
                self.tracks.push(&r);
            }
        }
    }

    /// The collision parked for its SPH outcome (resolve mode), if any.
    pub fn pending_impact(&self) -> Option<&ImpactRequest> {
        self.nbody.pending_impact()
    }

    /// Every SPH request made so far (record and resolve).
    pub fn impact_requests(&self) -> &[ImpactRequest] {
        &self.nbody.hook.impacts
    }

    /// Settles the parked collision and maps it onto the planets; the run then goes on.
    pub fn resolve_impact(&mut self, resolution: Resolution) -> Result<(), RunError> {
        let start = Instant::now();
        self.nbody.resolve_pending(resolution)?;
        self.handle_events();
        self.timing.collisions += start.elapsed().as_secs_f64();
        Ok(())
    }
}

/// The phase a surviving body keeps through a collision (decision G14). A detached envelope
/// that survived (what the outcome model left of it; the rest went to debris) stays
/// detached, keeping its last structure as the start of the next detached solve, so a bound
/// giant envelope is never handed back to the disc [E17 §4.1.1]. Anything else (an attached
/// envelope, a bare core, an envelope stripped) is solved afresh at the next step, where an
/// attached excess over the static envelope returns to the disc (F14).
fn keep_phase(p: &mut Planet) {
    if p.phase == Phase::Detached && p.m_env > 0.0 {
        return;
    }
    p.structure = None;
    p.phase = Phase::Solid;
}

pub(super) fn record(name: &str, p: &Planet, t_formed: f64, from: Option<usize>) -> PlanetRecord {
    PlanetRecord {
        name: name.to_string(),
        t_formed,
        t: p.t,
        m_core: p.m_core / M_EARTH_G,
        m_env: p.m_env / M_EARTH_G,
        a: p.a,
        e: p.e,
        inc: p.i,
        radius: p.r_core / 1e5,
        phase: p.phase,
        fate: Fate::Survived,
        from_collision: from,
    }
}

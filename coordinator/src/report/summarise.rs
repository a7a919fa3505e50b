//! Summarise: counts of a loaded population (systems by status, surviving planets by
//! mass class, bodies by fate, collisions by regime, SPH impacts against the collision model).

use std::collections::BTreeMap;

use model::system::Fate;

use super::load::Data;

/// Planet classes by total mass m, M⊕: (name, lo, hi) with lo < m ≤ hi. Giants are above
/// 100 M⊕, super-Earths 1–10 M⊕ (the README's SQL uses the same bounds).
pub const CLASSES: [(&str, f64, f64); 4] = [
    ("giants", 100.0, f64::INFINITY),
    ("intermediate", 10.0, 100.0),
    ("super_earths", 1.0, 10.0),
    ("sub_earths", f64::NEG_INFINITY, 1.0),
];

/// Counts that summarise a population.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub population: String,
    /// Systems by `systems.status` (pending, done, failed, cancelled).
    pub systems: BTreeMap<String, u64>,
    /// Latest end time over finished systems, yr (0 if none).
    pub t_max: f64,
    /// Surviving planets by class ([`CLASSES`]).
    pub classes: BTreeMap<String, u64>,
    /// Every body by fate.
    pub fates: BTreeMap<String, u64>,
    /// Collisions by regime.
    pub regimes: BTreeMap<String, u64>,
    /// Surviving planets.
    pub survivors: u64,
    /// Collisions.
    pub collisions: u64,
    /// Compute time summed over systems, s.
    pub wall_seconds: f64,
    /// SPH jobs by status (queued, done, failed, cancelled).
    pub impacts: BTreeMap<String, u64>,
    /// Done SPH jobs whose regime class is the collision model's.
    pub impacts_agree: u64,
    /// Done SPH jobs by "collision-model regime → SPH regime".
    pub impact_pairs: BTreeMap<String, u64>,
}

/// Class of a planet of `m` M⊕.
pub fn class_of(m: f64) -> &'static str {
    CLASSES
        .iter()
        .find(|(_, lo, hi)| m > *lo && m <= *hi)
        .map_or("sub_earths", |c| c.0)
}

fn count<'a>(keys: impl Iterator<Item = &'a str>) -> BTreeMap<String, u64> {
    let mut m = BTreeMap::new();
    for k in keys {
        *m.entry(k.to_string()).or_insert(0) += 1;
    }
    m
}

/// Summary counts of `d`.
pub fn summarise(d: &Data) -> Summary {
    let status = d.systems.texts("status");
    let t_max = d
        .systems
        .reals("t_end")
        .iter()
        .zip(&status)
        .filter(|(t, s)| s.as_str() == "done" && t.is_finite())
        .map(|(t, _)| *t)
        .fold(0.0, f64::max);
    let mut systems = count(status.iter().map(String::as_str));
    for s in ["pending", "done", "failed"] {
        systems.entry(s.to_string()).or_insert(0);
    }
    let fate = d.planets.texts("fate");
    let mass = d.planets.reals("m_total");
    let mut classes: BTreeMap<String, u64> = CLASSES.iter().map(|c| (c.0.into(), 0)).collect();
    for (m, _) in mass
        .iter()
        .zip(&fate)
        .filter(|(_, f)| Fate::name_is_present(f))
    {
        *classes.entry(class_of(*m).into()).or_insert(0) += 1;
    }
    let survivors = fate.iter().filter(|f| Fate::name_is_present(f)).count() as u64;
    let regimes = count(d.collisions.texts("regime").iter().map(String::as_str));
    let (st, pred, sph) = (
        d.impacts.texts("status"),
        d.impacts.texts("pred_regime"),
        d.impacts.texts("regime"),
    );
    let done: Vec<usize> = (0..st.len()).filter(|&i| st[i] == "done").collect();
    let pairs: Vec<String> = done
        .iter()
        .map(|&i| format!("{} → {}", pred[i], sph[i]))
        .collect();
    Summary {
        impacts: count(st.iter().map(String::as_str)),
        impacts_agree: done.iter().filter(|&&i| pred[i] == sph[i]).count() as u64,
        impact_pairs: count(pairs.iter().map(String::as_str)),
        population: d.population.clone(),
        systems,
        t_max,
        classes,
        fates: count(fate.iter().map(String::as_str)),
        regimes,
        survivors,
        collisions: d.collisions.rows.len() as u64,
        wall_seconds: d
            .systems
            .reals("wall_seconds")
            .iter()
            .filter(|v| v.is_finite())
            .fold(0.0, |a, b| a + b),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classes() {
        assert_eq!(class_of(318.0), "giants");
        assert_eq!(class_of(100.0), "intermediate");
        assert_eq!(class_of(17.0), "intermediate");
        assert_eq!(class_of(1.0), "sub_earths");
        assert_eq!(class_of(10.0), "super_earths");
        assert_eq!(class_of(1.01), "super_earths");
        assert_eq!(class_of(0.0123), "sub_earths");
    }
}

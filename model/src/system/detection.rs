//! The N-body detection (collision) radius of a planet (decision N14): the thesis' method
//! [E17 (4.4)] applies the core's density to the whole planet; its enhanced model uses the
//! planetesimal capture radius while the envelope is detached [E17 §5.2, Table 5.2].

use crate::planet::growth::Planet;
use crate::planet::track::Phase;
use serde::{Deserialize, Serialize};

/// How a planet's N-body detection radius follows from its state (`[nbody] detection_radius`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DetectionRadius {
    /// R = r_c (m_t/m_c)^{1/3} [E17 (4.4)]: the core density applied to the whole planet.
    #[default]
    CoreDensity,
    /// The planetesimal capture radius while detached (when its structure is solved),
    /// [E17 (4.4)] otherwise.
    Capture,
}

impl DetectionRadius {
    /// The detection radius of `p`, cm.
    pub fn radius(self, p: &Planet) -> f64 {
        let core_density = p.r_core * libm::cbrt(p.m_total() / p.m_core);
        match self {
            DetectionRadius::Capture if p.phase == Phase::Detached && p.structure.is_some() => {
                p.r_capture.max(p.r_core)
            }
            _ => core_density,
        }
    }

    /// The name written in scenes and results.
    pub fn name(self) -> &'static str {
        match self {
            DetectionRadius::CoreDensity => "core_density",
            DetectionRadius::Capture => "capture",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::disc::{Disc, DiscParams};
    use crate::planet::envelope;
    use crate::planet::growth::{Params, M_EARTH_G};
    use crate::units::{AU_CM, M_SUN_G};

    /// (4.4) scales the core radius by (m_t/m_c)^{1/3}; `capture` takes the capture radius
    /// only while detached with a solved structure.
    #[test]
    fn the_detection_radius_follows_the_choice_and_the_phase() {
        let params = Params::default();
        let disc = Disc::new(DiscParams {
            n_cells: 60,
            ..DiscParams::default()
        })
        .unwrap();
        let mut p = Planet::new(&params, &disc, 5.0 * M_EARTH_G, 5.0, 0.0, 0.0, false).unwrap();
        let bare = DetectionRadius::CoreDensity.radius(&p);
        assert_eq!(bare, p.r_core);
        p.m_env = 3.0 * p.m_core;
        let r44 = p.r_core * libm::cbrt(4.0);
        for choice in [DetectionRadius::CoreDensity, DetectionRadius::Capture] {
            assert!((choice.radius(&p) - r44).abs() < 1e-12 * r44);
        }
        let planet = envelope::Planet {
            core_mass: p.m_core,
            core_radius: p.r_core,
            star_mass: M_SUN_G,
            a: 5.0 * AU_CM,
        };
        let local = disc.local(5.0).unwrap();
        p.structure =
            Some(envelope::solve_attached(&params.envelope, &planet, &local, 1e26).unwrap());
        p.r_capture = 7.0 * p.r_core;
        p.phase = Phase::Attached;
        assert!((DetectionRadius::Capture.radius(&p) - r44).abs() < 1e-12 * r44);
        p.phase = Phase::Detached;
        assert_eq!(DetectionRadius::Capture.radius(&p), 7.0 * p.r_core);
        assert!((DetectionRadius::CoreDensity.radius(&p) - r44).abs() < 1e-12 * r44);
    }
}

//! Gas and solids mass budgets: every sink's compensated sum against the initial mass.

use super::sum::{self, Neumaier};
use super::Disc;
use crate::units::M_SUN_G;
use serde::{Deserialize, Serialize};

/// Gas mass budget, M_sun.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MassBudget {
    /// Initial gas mass on the grid.
    pub initial: f64,
    /// Gas now in the disc.
    pub disc: f64,
    /// Accreted onto the star through the inner edge.
    pub accreted_by_star: f64,
    /// Removed by photo-evaporation (external + internal).
    pub photoevaporated: f64,
    /// Of which by the external wind.
    pub photoevaporated_external: f64,
    /// Of which by internal EUV.
    pub photoevaporated_internal: f64,
    /// Accreted by planets, net of the gas they returned.
    pub accreted_by_planets: f64,
    /// Left through the open outer edge.
    pub outflow_outer_edge: f64,
}

impl MassBudget {
    /// |disc + sinks − initial| / initial.
    pub fn relative_error(&self) -> f64 {
        let mut s = Neumaier::default();
        for x in [
            self.disc,
            self.accreted_by_star,
            self.photoevaporated_external,
            self.photoevaporated_internal,
            self.accreted_by_planets,
            self.outflow_outer_edge,
            -self.initial,
        ] {
            s.add(x);
        }
        s.value().abs() / self.initial
    }
}

/// Solids mass budget, M_sun.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolidsBudget {
    /// Initial solids on the grid.
    pub initial: f64,
    /// Solids now in the disc.
    pub disc: f64,
    /// Accreted by planets.
    pub accreted_by_planets: f64,
    /// Ejected by planets.
    pub ejected: f64,
}

impl Disc {
    /// Current gas mass in the disc, M_sun.
    pub fn gas_mass(&self) -> f64 {
        sum::sum(&self.m_gas) / M_SUN_G
    }

    /// Gas mass budget, M_sun.
    pub fn budget(&self) -> MassBudget {
        let ext = self.pe_ext.value() / M_SUN_G;
        let int = self.pe_int.value() / M_SUN_G;
        MassBudget {
            initial: self.initial_gas / M_SUN_G,
            disc: sum::sum(&self.m_gas) / M_SUN_G,
            accreted_by_star: self.star.value() / M_SUN_G,
            photoevaporated: ext + int,
            photoevaporated_external: ext,
            photoevaporated_internal: int,
            accreted_by_planets: self.planets.value() / M_SUN_G,
            outflow_outer_edge: self.outer.value() / M_SUN_G,
        }
    }

    /// Solids mass budget, M_sun.
    pub fn solids_budget(&self) -> SolidsBudget {
        SolidsBudget {
            initial: self.initial_solids / M_SUN_G,
            disc: sum::sum(&self.m_solid) / M_SUN_G,
            accreted_by_planets: self.solids_accreted.value() / M_SUN_G,
            ejected: self.solids_ejected.value() / M_SUN_G,
        }
    }
}

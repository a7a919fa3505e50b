//! Photo-evaporation and planet sinks of gas and solids, each cell giving at most what it
//! holds.

use super::sum::Neumaier;
use super::{Disc, Forcing, Taken};
use crate::units::{AU_CM, M_SUN_G, YEAR_S};

impl Disc {
    /// Applies photo-evaporation and planet gas sinks over `dt` (s), each cell giving at
    /// most what it holds; competing demands in a cell are scaled down in proportion. Gas
    /// returned by planets (negative rates) goes into the cells first, so it is available to
    /// the sinks of the same step.
    pub(super) fn gas_sinks(&mut self, dt: f64, forcing: &Forcing, taken: &mut Taken) {
        let n = self.grid.len();
        for (k, s) in forcing.gas.iter().enumerate().filter(|(_, s)| s.rate < 0.0) {
            let total = -s.rate * M_SUN_G / YEAR_S * dt;
            let mut back = Neumaier::default();
            for (i, w) in self.zone_weights(s.r, s.half_width) {
                let d = total * w;
                self.m_gas[i] += d;
                back.add(d);
            }
            self.planets.add(-back.value());
            taken.gas[k] -= back.value() / M_SUN_G;
        }
        // Planet demand per cell: uniform per unit area over the zone's part on the grid.
        let mut planet_cells: Vec<Vec<(usize, f64)>> = Vec::with_capacity(forcing.gas.len());
        for s in &forcing.gas {
            let total = s.rate.max(0.0) * M_SUN_G / YEAR_S * dt;
            let cells = self.zone_weights(s.r, s.half_width);
            planet_cells.push(cells.into_iter().map(|(i, w)| (i, total * w)).collect());
        }
        let mut planet_demand = vec![0.0; n];
        for cells in &planet_cells {
            for &(i, d) in cells {
                planet_demand[i] += d;
            }
        }
        let mut scale = vec![1.0; n];
        for i in 0..n {
            let a = self.grid.area[i];
            let dw = self.wind[i] * a * dt;
            let de = self.euv[i] * a * dt;
            let demand = dw + de + planet_demand[i];
            if demand <= 0.0 {
                continue;
            }
            let have = self.m_gas[i];
            let s = if demand <= have { 1.0 } else { have / demand };
            scale[i] = s;
            let (mut gw, mut ge, mut gp) = (dw * s, de * s, planet_demand[i] * s);
            // The cell keeps what was not booked; when it is emptied, the rounding
            // remainder (|rest| ~ ulp) is charged to the largest share, so the cell and the
            // books change by exactly the same amount.
            let rest = have - gw - ge - gp;
            if demand > have || rest < 0.0 {
                if gw >= ge && gw >= gp {
                    gw += rest;
                } else if ge >= gp {
                    ge += rest;
                } else {
                    gp += rest;
                }
                self.m_gas[i] = 0.0;
            } else {
                self.m_gas[i] = rest;
            }
            self.pe_ext.add(gw);
            self.pe_int.add(ge);
            self.planets.add(gp);
        }
        for (k, cells) in planet_cells.iter().enumerate() {
            let mut s = Neumaier::default();
            for &(i, d) in cells {
                s.add(d * scale[i]);
            }
            taken.gas[k] += s.value() / M_SUN_G;
        }
    }

    /// The cells of the zone `r` ± `half_width` (AU) on the grid with their weights, uniform
    /// per unit area and summing to 1 (none when the zone misses the grid).
    fn zone_weights(&self, r: f64, half_width: f64) -> Vec<(usize, f64)> {
        let ov = self
            .grid
            .overlap((r - half_width) * AU_CM, (r + half_width) * AU_CM);
        let zone: f64 = ov.iter().map(|&(i, f)| f * self.grid.area[i]).sum();
        if zone <= 0.0 {
            return Vec::new();
        }
        ov.into_iter()
            .map(|(i, f)| (i, f * self.grid.area[i] / zone))
            .collect()
    }

    /// Solids sinks over `dt` (s): accretion and ejection, scaled down in proportion where a
    /// cell holds less than demanded.
    pub(super) fn solids_sinks(&mut self, dt: f64, forcing: &Forcing, taken: &mut Taken) {
        for (k, s) in forcing.solids.iter().enumerate() {
            let acc = s.accretion_rate.max(0.0) * M_SUN_G / YEAR_S * dt;
            let ej = s.ejection_rate.max(0.0) * M_SUN_G / YEAR_S * dt;
            for (i, w) in self.zone_weights(s.r, s.half_width) {
                let (da, de) = (acc * w, ej * w);
                let have = self.m_solid[i];
                let sc = if da + de <= have {
                    1.0
                } else {
                    have / (da + de)
                };
                let (ga, ge) = (da * sc, de * sc);
                self.m_solid[i] = if sc < 1.0 { 0.0 } else { have - (ga + ge) };
                self.solids_accreted.add(ga);
                self.solids_ejected.add(ge);
                taken.solids_accreted[k] += ga / M_SUN_G;
                taken.solids_ejected[k] += ge / M_SUN_G;
            }
        }
    }
}

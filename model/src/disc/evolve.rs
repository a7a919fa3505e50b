//! Time stepping: the viscous step, the sinks, dispersal and the thermal update.

use super::sum;
use super::thermal::ThermalTable;
use super::vertical;
use super::vertical_table::VerticalTable;
use super::{viscous, Disc, Forcing, Taken, ThermalMode, DISPERSAL_MASS};
use crate::units::{M_SUN_G, YEAR_S};

impl Disc {
    /// The next step the disc would take on its own, yr (ramp-up then `dt_max`).
    pub fn next_dt(&self) -> f64 {
        self.dt_next / YEAR_S
    }

    /// Advances by `dt` yr in sub-steps no longer than the internal step, applying
    /// `forcing` throughout; returns what each sink received.
    pub fn advance(&mut self, dt: f64, forcing: &Forcing) -> Taken {
        let mut taken = Taken {
            gas: vec![0.0; forcing.gas.len()],
            solids_accreted: vec![0.0; forcing.solids.len()],
            solids_ejected: vec![0.0; forcing.solids.len()],
        };
        let end = self.t + dt * YEAR_S;
        while self.t < end {
            let h = self.dt_next.min(end - self.t);
            let last = h >= end - self.t;
            self.step_seconds(h, forcing, &mut taken);
            if last {
                self.t = end;
            }
        }
        taken
    }

    /// One step of at most `dt_limit` yr (the disc's own step otherwise); returns the
    /// step taken in yr. Used by drivers that advance in bounded slices.
    pub fn step(&mut self, dt_limit: f64, forcing: &Forcing, taken: &mut Taken) -> f64 {
        taken.gas.resize(forcing.gas.len(), 0.0);
        taken.solids_accreted.resize(forcing.solids.len(), 0.0);
        taken.solids_ejected.resize(forcing.solids.len(), 0.0);
        let h = self.dt_next.min(dt_limit * YEAR_S);
        self.step_seconds(h, forcing, taken);
        h / YEAR_S
    }

    /// One step towards `target` (yr, absolute time), never past it; returns true when
    /// the disc time now equals `target` exactly.
    pub fn step_until(&mut self, target: f64, forcing: &Forcing, taken: &mut Taken) -> bool {
        taken.gas.resize(forcing.gas.len(), 0.0);
        taken.solids_accreted.resize(forcing.solids.len(), 0.0);
        taken.solids_ejected.resize(forcing.solids.len(), 0.0);
        let target_s = target * YEAR_S;
        let left = target_s - self.t;
        if left <= 0.0 {
            return true;
        }
        let h = self.dt_next.min(left);
        self.step_seconds(h, forcing, taken);
        if h >= left {
            self.t = target_s;
            return true;
        }
        false
    }

    fn step_seconds(&mut self, dt: f64, forcing: &Forcing, taken: &mut Taken) {
        if self.lifetime.is_none() {
            let m_before = sum::sum(&self.m_gas);
            let nu: Vec<f64> = (0..self.grid.len())
                .map(|i| {
                    let r = self.grid.r[i];
                    let om = self.thermal.omega(r);
                    self.thermal.alpha * crate::units::K_B_CGS * self.t_mid[i]
                        / (self.thermal.mu * crate::units::M_H_CGS)
                        / om
                })
                .collect();
            let loss = viscous::step(
                &self.grid,
                &nu,
                Some(&self.t_slope),
                &mut self.m_gas,
                dt,
                viscous::Scheme::TrBdf2,
                &mut self.ws,
            );
            self.star.add(loss.inner);
            self.outer.add(loss.outer);
            if loss.fallback {
                self.fallbacks += 1;
            }
            self.gas_sinks(dt, forcing, taken);
            self.update_thermal();
            let m_after = sum::sum(&self.m_gas);
            let thr = DISPERSAL_MASS * M_SUN_G;
            if m_after < thr {
                // Linear in mass within the step: deterministic and step-size consistent.
                let f = if m_before > m_after {
                    ((m_before - thr) / (m_before - m_after)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                self.lifetime = Some((self.t + f * dt) / YEAR_S);
            }
        }
        self.solids_sinks(dt, forcing, taken);
        self.update_random_velocities(dt, forcing);
        self.t += dt;
        self.steps += 1;
        self.dt_next = (self.dt_next * 1.25).min(self.params.dt_max * YEAR_S);
    }

    /// Recomputes the midplane temperature (and its Σ-slope) of every cell from its Σ.
    pub(super) fn update_thermal(&mut self) {
        let n = self.grid.len();
        match self.params.thermal {
            ThermalMode::OneZone => {
                if self.table.is_none() {
                    self.table = Some(ThermalTable::build(
                        &self.thermal,
                        &self.grid.r,
                        self.params.table_per_decade,
                    ));
                }
                let tab = self.table.as_ref().expect("built above");
                for i in 0..n {
                    let s = self.m_gas[i] / self.grid.area[i];
                    let (t, slope) = tab
                        .t(i, s)
                        .unwrap_or_else(|| self.thermal.solve_t_slope(self.grid.r[i], s));
                    self.t_mid[i] = t;
                    self.t_slope[i] = slope;
                }
            }
            ThermalMode::Table | ThermalMode::Direct => {
                if self.vtable.is_none() {
                    self.vtable =
                        Some(VerticalTable::for_params(&self.thermal).at_cells(&self.grid.r));
                }
                let tab = self.vtable.as_ref().expect("built above");
                let direct = self.params.thermal == ThermalMode::Direct;
                for i in 0..n {
                    let s = self.m_gas[i] / self.grid.area[i];
                    let (mut t, mut slope) = tab.t(i, s);
                    if direct && s > 0.0 {
                        // The table value stands in where the solve fails (at the thin
                        // limit and some regime jumps).
                        let r = self.grid.r[i];
                        let v = |x: f64| vertical::solve(&self.thermal, r, x).map(|v| v.t_c);
                        if let (Some(a), Some(b)) = (v(s), v(1.01 * s)) {
                            let ds = libm::log(b / a) / libm::log(1.01);
                            t = a;
                            slope = if ds.abs() < 5.0 { ds } else { 0.0 };
                        }
                    }
                    self.t_mid[i] = t;
                    self.t_slope[i] = slope;
                }
            }
        }
    }
}

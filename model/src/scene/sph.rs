//! SPH impact scene (`kind = "sph"`): a giant impact between two differentiated bodies,
//! read from and written to TOML, validated; its run is [`crate::impact::sph_run`]. SI inside;
//! masses in Earth masses and times in hours in the file.
//!
//! ```toml
//! kind = "sph"
//! n_particles = 2000        # split between the bodies by mass (equal particle mass)
//! v_over_vesc = 1.2         # impact speed over the mutual escape speed
//! angle_deg = 45.0          # 0 = head-on
//! duration_h = 6.0          # simulated hours after the start (after contact with after_contact)
//! output_every_h = 2.0      # analysis and escaping-particle removal cadence
//! [target]
//! mass_earth = 0.5
//! core_fraction = 0.3
//! envelope_fraction = 0.0   # H/He gas layer on top of the mantle
//! [impactor]
//! mass_earth = 0.1
//! core_fraction = 0.3
//! ```

use super::{Output, OutputData, RunKind, SceneError, SceneKind};
use crate::impact::sph_run::{SphResult, SphRun, SphScene};
use crate::run::{Progress, RunError};
use crate::units::YEAR_S;

impl SceneKind for SphScene {
    const KIND: &'static str = "sph";
    type Run = SphRun;

    fn t_end(&self) -> f64 {
        self.duration_h * 3600.0 / YEAR_S
    }

    fn start(&self) -> SphRun {
        SphRun::new(self.clone())
    }

    /// Parse and validate from a TOML table; errors name the field, value and allowed range.
    fn from_table(table: toml::Table) -> Result<SphScene, SceneError> {
        let s: SphScene = super::from_table(table)?;
        s.validate()?;
        Ok(s)
    }

    /// The scene as TOML; parsing it gives back an equal scene.
    fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("an sph scene always serialises")
    }
}

impl RunKind for SphRun {
    type Result = SphResult;

    fn advance(&mut self, max_steps: u64) -> Result<Progress, RunError> {
        SphRun::advance(self, max_steps)
    }

    fn result(&self) -> SphResult {
        SphRun::result(self)
    }

    fn outputs(&self) -> Vec<Output<'_>> {
        self.impact()
            .map(|s| Output {
                name: "snapshot",
                data: OutputData::SphSnapshot(s),
            })
            .into_iter()
            .collect()
    }

    fn summary(r: &SphResult, wall_seconds: f64) -> String {
        match r {
            SphResult::Setup { .. } => format!("bodies not built yet, wall time = {wall_seconds:.3} s"),
            SphResult::Impact(r) => format!(
                "t = {:.1} s, {} particles: largest {:.4} M_earth, second {:.4} M_earth, \
                 escaping {:.4} M_earth, disc {:.4} M_earth\n{} steps, wall time = {wall_seconds:.3} s",
                r.t_s,
                r.n_particles,
                r.largest_mass_earth,
                r.second_mass_earth,
                r.escaping_mass_earth,
                r.disc_mass_earth,
                r.work.steps
            ),
        }
    }
}

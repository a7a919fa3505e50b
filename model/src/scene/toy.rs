//! `kind = "toy"` (feature `toy-scene`, tests only): exponential decay x' = −λ x, stepped
//! exactly, to show that a scene kind is one file plus one registration line.
//!
//! ```toml
//! kind = "toy"
//! t_end = 10.0   # yr
//! rate = 0.1     # λ, 1/yr
//! x0 = 1.0
//! dt = 0.5       # yr, step
//! ```

use super::{from_table, RunKind, SceneError, SceneKind};
use crate::run::{Progress, RunError};
use crate::validation::check;
use serde::{Deserialize, Serialize};

/// The decay of one quantity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToyScene {
    /// Must be "toy".
    pub kind: String,
    /// End time, yr.
    pub t_end: f64,
    /// Decay rate λ, 1/yr.
    pub rate: f64,
    /// Initial value.
    pub x0: f64,
    /// Step, yr.
    pub dt: f64,
}

/// The run: time, value and steps taken.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ToyRun {
    scene: ToyScene,
    t: f64,
    x: f64,
    steps: u64,
}

/// The result: where the decay got to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ToyResult {
    /// Always "toy".
    pub kind: String,
    /// Time reached, yr.
    pub t: f64,
    /// Value then.
    pub x: f64,
    /// Steps taken.
    pub steps: u64,
}

impl SceneKind for ToyScene {
    const KIND: &'static str = "toy";
    type Run = ToyRun;

    fn from_table(table: toml::Table) -> Result<Self, SceneError> {
        let s: ToyScene = from_table(table)?;
        if s.kind != "toy" {
            return Err(SceneError::invalid(
                "kind",
                format!("{:?}", s.kind),
                "\"toy\"",
            ));
        }
        check("t_end", s.t_end, s.t_end > 0.0, "> 0 yr")?;
        check("rate", s.rate, s.rate >= 0.0, ">= 0 per yr")?;
        check("x0", s.x0, true, "a finite number")?;
        check("dt", s.dt, s.dt > 0.0, "> 0 yr")?;
        Ok(s)
    }

    fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a toy scene always serialises")
    }

    fn t_end(&self) -> f64 {
        self.t_end
    }

    fn start(&self) -> ToyRun {
        ToyRun {
            scene: self.clone(),
            t: 0.0,
            x: self.x0,
            steps: 0,
        }
    }
}

impl RunKind for ToyRun {
    type Result = ToyResult;

    fn advance(&mut self, max_steps: u64) -> Result<Progress, RunError> {
        let s = &self.scene;
        for _ in 0..max_steps {
            if self.t >= s.t_end {
                break;
            }
            let h = s.dt.min(s.t_end - self.t);
            self.x *= (-s.rate * h).exp();
            self.t += h;
            self.steps += 1;
        }
        Ok(Progress {
            t: self.t,
            t_end: s.t_end,
            done: self.t >= s.t_end,
        })
    }

    fn result(&self) -> ToyResult {
        ToyResult {
            kind: "toy".into(),
            t: self.t,
            x: self.x,
            steps: self.steps,
        }
    }

    fn summary(r: &ToyResult, wall_seconds: f64) -> String {
        format!(
            "t = {} yr, x = {}, {} steps, wall time = {wall_seconds:.3} s",
            r.t, r.x, r.steps
        )
    }
}

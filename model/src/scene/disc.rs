//! Disc-only scene: one gas + planetesimal disc, no N-body, no planets (issue 5).
//!
//! ```toml
//! t_end = 2.0e7            # yr; the run ends earlier when the disc disperses
//! [star]
//! mass = 1.0               # M_sun
//! [disc]
//! mass = 0.05              # M_sun, initial gas mass; Σ0 from (3.2)
//! r_cutoff = 50.0          # AU
//! beta = 0.9               # power-law index of (3.1)
//! r_in = 0.1               # AU
//! alpha = 2e-3
//! dust_to_gas = 0.01
//! wind_sigma_dot = 2.83e-7 # g cm^-2 yr^-1, external photo-evaporation per unit area
//!                          # beyond wind_radius (the removed `wind_rate` was M_sun/yr)
//! ```
//!
//! Optional keys (defaults in [`crate::disc::DiscParams::default`] and decisions DI1–DI23):
//! `kind = "disc"`; `[star]` `radius` (R_sun), `temperature` (K), `euv_photon_rate` (s⁻¹);
//! `[disc]` `r_out`, `n_cells`, `wind_radius`, `irradiation`, `mu`, `t_background`,
//! `t_ice`, `ice_factor_inside`, `ice_factor_outside`, `thermal` ("table" | "direct" | "one_zone"),
//! `table_per_decade`, `dt_max`, `dt_initial`, `planetesimal_radius` (m),
//! `planetesimal_density` (g cm⁻³); `[output]` `per_decade` (snapshots per decade of time
//! after 1e3 yr, besides t = 0 and the end) or `times` (yr, increasing).

use super::{from_table, opt, Output, OutputData, RunKind, SceneError, SceneKind};
use crate::disc::{
    Disc, DiscParams, Forcing, MassBudget, Profile, SolidsBudget, Taken, ThermalMode,
};
use crate::run::{Progress, RunError};
use crate::validation::check;
use serde::{Deserialize, Serialize};

/// The `[star]` table, shared with the planet scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StarToml {
    mass: f64,
    radius: Option<f64>,
    temperature: Option<f64>,
    euv_photon_rate: Option<f64>,
}

/// The `[disc]` table, shared with the planet scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DiscToml {
    mass: f64,
    r_cutoff: f64,
    beta: f64,
    r_in: f64,
    alpha: f64,
    dust_to_gas: f64,
    wind_sigma_dot: f64,
    /// Removed (it was a total in M_sun/yr); present only to name its replacement.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    wind_rate: Option<f64>,
    r_out: Option<f64>,
    n_cells: Option<usize>,
    wind_radius: Option<f64>,
    irradiation: Option<bool>,
    mu: Option<f64>,
    t_background: Option<f64>,
    t_ice: Option<f64>,
    ice_factor_inside: Option<f64>,
    ice_factor_outside: Option<f64>,
    thermal: Option<ThermalMode>,
    table_per_decade: Option<usize>,
    dt_max: Option<f64>,
    dt_initial: Option<f64>,
    pub(crate) planetesimal_radius: Option<f64>,
    pub(crate) planetesimal_density: Option<f64>,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputToml {
    per_decade: Option<usize>,
    times: Option<Vec<f64>>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneToml {
    kind: Option<String>,
    t_end: f64,
    star: StarToml,
    disc: DiscToml,
    output: Option<OutputToml>,
}

/// A validated disc scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DiscScene {
    /// End time, yr.
    pub t_end: f64,
    /// Disc parameters.
    pub params: DiscParams,
    /// Snapshot times, yr, increasing, within [0, t_end].
    pub output_times: Vec<f64>,
}

impl DiscScene {
    /// The same scene with other disc parameters, validated.
    pub fn with_params(&self, params: DiscParams) -> Result<DiscScene, SceneError> {
        params.validate()?;
        Ok(DiscScene {
            params,
            ..self.clone()
        })
    }
}

impl SceneKind for DiscScene {
    const KIND: &'static str = "disc";
    type Run = DiscRun;

    /// Parses and validates a disc scene from a TOML table.
    fn from_table(table: toml::Table) -> Result<DiscScene, SceneError> {
        let raw: SceneToml = from_table(table)?;
        from_raw(raw)
    }

    fn t_end(&self) -> f64 {
        self.t_end
    }

    /// Builds the initial run (the t = 0 snapshot is taken on the first advance).
    fn start(&self) -> DiscRun {
        // Parameters were validated by from_table / with_params.
        let disc = Disc::new(self.params.clone()).expect("DiscScene parameters are validated");
        DiscRun {
            scene: self.clone(),
            disc: Box::new(disc),
            next_output: 0,
            snapshots: Vec::new(),
            finished: false,
        }
    }

    /// The scene as TOML text; [`Scene::from_toml_str`] of it gives back an equal scene.
    fn to_toml_string(&self) -> String {
        let (star, disc) = tables(&self.params);
        let raw = SceneToml {
            kind: Some("disc".into()),
            t_end: self.t_end,
            star,
            disc,
            output: Some(OutputToml {
                per_decade: None,
                times: Some(self.output_times.clone()),
            }),
        };
        toml::to_string(&raw).expect("a disc scene always serialises")
    }
}

/// The `[star]` and `[disc]` tables of `p`; [`params_from_tables`] inverts it exactly.
pub(crate) fn tables(p: &DiscParams) -> (StarToml, DiscToml) {
    (
        StarToml {
            mass: p.m_star,
            radius: Some(p.r_star),
            temperature: Some(p.t_star),
            euv_photon_rate: Some(p.euv_photon_rate),
        },
        DiscToml {
            mass: p.mass,
            r_cutoff: p.r_cutoff,
            beta: p.beta,
            r_in: p.r_in,
            alpha: p.alpha,
            dust_to_gas: p.dust_to_gas,
            wind_sigma_dot: p.wind_sigma_dot,
            wind_rate: None,
            r_out: Some(p.r_out),
            n_cells: Some(p.n_cells),
            wind_radius: Some(p.wind_radius),
            irradiation: Some(p.irradiation),
            mu: Some(p.mu),
            t_background: Some(p.t_background),
            t_ice: Some(p.t_ice),
            ice_factor_inside: Some(p.ice_factor_inside),
            ice_factor_outside: Some(p.ice_factor_outside),
            thermal: Some(p.thermal),
            table_per_decade: Some(p.table_per_decade),
            dt_max: Some(p.dt_max),
            dt_initial: Some(p.dt_initial),
            planetesimal_radius: Some(p.planetesimal_radius),
            planetesimal_density: Some(p.planetesimal_density),
        },
    )
}

/// Validated disc parameters from the `[star]` and `[disc]` tables (defaults filled in).
pub(crate) fn params_from_tables(s: &StarToml, k: &DiscToml) -> Result<DiscParams, SceneError> {
    if let Some(w) = k.wind_rate {
        // A renamed key, not a reinterpreted one (decision DI28).
        check(
            "disc.wind_rate",
            w,
            false,
            "none: the key was removed; set disc.wind_sigma_dot, Σ̇_wind per unit area \
             beyond wind_radius in g cm^-2 yr^-1 (the old 1e-7 M_sun/yr over 5–1000 AU is \
             2.83e-7)",
        )?;
    }
    let d = DiscParams::default();
    let params = DiscParams {
        m_star: s.mass,
        mass: k.mass,
        r_cutoff: k.r_cutoff,
        beta: k.beta,
        r_in: k.r_in,
        r_out: k.r_out.unwrap_or(d.r_out),
        n_cells: k.n_cells.unwrap_or(d.n_cells),
        alpha: k.alpha,
        dust_to_gas: k.dust_to_gas,
        ice_factor_inside: k.ice_factor_inside.unwrap_or(d.ice_factor_inside),
        ice_factor_outside: k.ice_factor_outside.unwrap_or(d.ice_factor_outside),
        t_ice: k.t_ice.unwrap_or(d.t_ice),
        wind_sigma_dot: k.wind_sigma_dot,
        wind_radius: k.wind_radius.unwrap_or(d.wind_radius),
        euv_photon_rate: s.euv_photon_rate.unwrap_or(d.euv_photon_rate),
        irradiation: k.irradiation.unwrap_or(d.irradiation),
        t_star: s.temperature.unwrap_or(d.t_star),
        r_star: s.radius.unwrap_or(d.r_star),
        mu: k.mu.unwrap_or(d.mu),
        t_background: k.t_background.unwrap_or(d.t_background),
        thermal: k.thermal.unwrap_or(d.thermal),
        table_per_decade: k.table_per_decade.unwrap_or(d.table_per_decade),
        dt_max: k.dt_max.unwrap_or(d.dt_max),
        dt_initial: k.dt_initial.unwrap_or(d.dt_initial),
        planetesimal_radius: k.planetesimal_radius.unwrap_or(d.planetesimal_radius),
        planetesimal_density: k.planetesimal_density.unwrap_or(d.planetesimal_density),
    };
    params.validate()?;
    Ok(params)
}

/// Disc parameters of a scene of `kind` whose planetesimals are set in `[solids]` (radius in
/// km, density in g cm⁻³); its `[disc]` table may not set them itself.
pub(crate) fn params_with_solids(
    kind: &str,
    star: &StarToml,
    disc: &DiscToml,
    radius_km: f64,
    density: Option<f64>,
) -> Result<DiscParams, SceneError> {
    for (field, v) in [
        ("disc.planetesimal_radius", disc.planetesimal_radius),
        ("disc.planetesimal_density", disc.planetesimal_density),
    ] {
        if let Some(v) = v {
            return Err(SceneError::invalid(
                field,
                v,
                format!("not set in a {kind} scene: give it in [solids] (radius in km)"),
            ));
        }
    }
    super::check(
        "solids.planetesimal_radius",
        radius_km,
        (1e-3..=1e3).contains(&radius_km),
        "[1e-3, 1e3] km",
    )?;
    let mut with_solids = disc.clone();
    with_solids.planetesimal_radius = Some(radius_km * 1e3);
    with_solids.planetesimal_density = density;
    params_from_tables(star, &with_solids)
}

fn from_raw(raw: SceneToml) -> Result<DiscScene, SceneError> {
    if let Some(k) = &raw.kind {
        if k != "disc" {
            return Err(SceneError::invalid(
                "kind",
                format!("{k:?}"),
                "\"disc\" (or omit kind)",
            ));
        }
    }
    check(
        "t_end",
        raw.t_end,
        raw.t_end > 0.0 && raw.t_end <= 1e9,
        "(0, 1e9] yr",
    )?;
    let params = params_from_tables(&raw.star, &raw.disc)?;
    let out = raw.output.unwrap_or_default();
    let output_times = match (out.times, out.per_decade) {
        (Some(_), Some(_)) => {
            return Err(SceneError::Parse(
                "output: give either `times` or `per_decade`, not both".into(),
            ))
        }
        (Some(times), None) => {
            for (i, &t) in times.iter().enumerate() {
                check(
                    "output.times",
                    t,
                    t >= 0.0 && t <= raw.t_end,
                    "[0, t_end] yr",
                )?;
                if i > 0 && t <= times[i - 1] {
                    return Err(SceneError::invalid(
                        "output.times",
                        t,
                        "strictly increasing",
                    ));
                }
            }
            times
        }
        (None, per) => {
            let per = per.unwrap_or(4);
            check(
                "output.per_decade",
                per as f64,
                (1..=100).contains(&per),
                "[1, 100]",
            )?;
            let mut v = vec![0.0];
            let mut k = 0;
            loop {
                let t = libm::pow(10.0, 3.0 + k as f64 / per as f64);
                if t >= raw.t_end {
                    break;
                }
                v.push(t);
                k += 1;
            }
            v.push(raw.t_end);
            v
        }
    };
    Ok(DiscScene {
        t_end: raw.t_end,
        params,
        output_times,
    })
}

/// A resumable disc run: advance in bounded slices, serialise between them.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DiscRun {
    scene: DiscScene,
    // Boxed: the disc state is large and the run sits in the SceneRun enum.
    disc: Box<Disc>,
    next_output: usize,
    snapshots: Vec<Profile>,
    finished: bool,
}

impl DiscRun {
    /// True once the run has finished.
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// The disc state.
    pub fn disc(&self) -> &Disc {
        &self.disc
    }

    /// The scene being run.
    pub fn scene(&self) -> &DiscScene {
        &self.scene
    }

    /// Σ_g, Σ_s (and T_mid) snapshots taken so far.
    pub fn snapshots(&self) -> &[Profile] {
        &self.snapshots
    }
}

/// The result of a disc run: the disc's lifetime, both mass budgets and diagnostics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DiscResult {
    /// Always "disc".
    pub kind: String,
    /// Time of dispersal (M_gas < 1e-6 M_sun), yr; `None` if the disc outlived the run.
    pub lifetime: Option<f64>,
    /// Gas budget, M_sun.
    pub mass_budget: MassBudget,
    /// |disc + sinks − initial| / initial of the gas budget (`None` when not finite).
    pub budget_error: Option<f64>,
    /// Ice line at t = 0, AU (`None`: none inside the grid).
    pub ice_line: Option<f64>,
    /// Time reached, yr.
    pub t: f64,
    /// True once the run has finished.
    pub finished: bool,
    /// Disc steps taken.
    pub steps: u64,
    /// Steps that fell back to backward Euler.
    pub backward_euler_fallbacks: u64,
    /// Solids budget, M_sun.
    pub solids_budget: SolidsBudget,
    /// Number of Σ profiles taken.
    pub snapshots: usize,
}

impl RunKind for DiscRun {
    type Result = DiscResult;

    /// Advances by at most `max_steps` disc steps; `done` once t_end is reached or the
    /// disc has dispersed.
    fn advance(&mut self, max_steps: u64) -> Result<Progress, RunError> {
        let none = Forcing::default();
        let mut taken = Taken::default();
        let mut steps = 0;
        while !self.finished && steps < max_steps {
            let times = &self.scene.output_times;
            while self.next_output < times.len() && self.disc.time() >= times[self.next_output] {
                self.snapshots.push(self.disc.profile());
                self.next_output += 1;
            }
            if self.disc.dispersed() || self.disc.time() >= self.scene.t_end {
                if self.snapshots.last().map(|p| p.t) != Some(self.disc.time()) {
                    self.snapshots.push(self.disc.profile());
                }
                self.finished = true;
                break;
            }
            let target = times
                .get(self.next_output)
                .copied()
                .unwrap_or(self.scene.t_end)
                .min(self.scene.t_end);
            self.disc.step_until(target, &none, &mut taken);
            steps += 1;
        }
        if let Some(i) = self
            .disc
            .profile()
            .sigma_g
            .iter()
            .position(|s| !s.is_finite())
        {
            return Err(RunError::Numerical(format!(
                "non-finite Σ_g in cell {i} at t = {} yr",
                self.disc.time()
            )));
        }
        Ok(Progress {
            t: self.disc.time(),
            t_end: self.scene.t_end,
            done: self.finished,
        })
    }

    /// Lifetime (yr or null), mass budget (M_sun), budget error (relative), ice line (AU at
    /// t = 0 or null), plus diagnostics.
    fn result(&self) -> DiscResult {
        let (steps, fallbacks) = self.disc.step_counts();
        let budget = self.disc.budget();
        DiscResult {
            kind: "disc".into(),
            lifetime: self.disc.lifetime(),
            budget_error: Some(budget.relative_error()),
            mass_budget: budget,
            ice_line: self.disc.ice_line_initial(),
            t: self.disc.time(),
            finished: self.finished,
            steps,
            backward_euler_fallbacks: fallbacks,
            solids_budget: self.disc.solids_budget(),
            snapshots: self.snapshots.len(),
        }
    }

    fn outputs(&self) -> Vec<Output<'_>> {
        vec![Output {
            name: "profiles",
            data: OutputData::DiscProfiles(&self.snapshots),
        }]
    }

    fn summary(r: &DiscResult, wall_seconds: f64) -> String {
        let b = &r.mass_budget;
        let mut out = format!(
            "t = {} yr, lifetime = {} yr\nice line at t = 0: {} AU\n",
            r.t,
            opt(r.lifetime),
            opt(r.ice_line)
        );
        for (k, v) in [
            ("initial", b.initial),
            ("disc", b.disc),
            ("accreted_by_star", b.accreted_by_star),
            ("photoevaporated", b.photoevaporated),
            ("accreted_by_planets", b.accreted_by_planets),
            ("outflow_outer_edge", b.outflow_outer_edge),
        ] {
            out += &format!("{k:<20} {v:>14.6e} M_sun\n");
        }
        out += &format!(
            "budget error = {:.3e}, steps = {}\nwall time = {wall_seconds:.3} s",
            r.budget_error.unwrap_or(f64::NAN),
            r.steps
        );
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_toml_str(text: &str) -> Result<DiscScene, SceneError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| SceneError::Parse(e.message().to_string()))?;
        DiscScene::from_table(table)
    }

    const EXAMPLE: &str = r#"
t_end = 2.0e7
[star]
mass = 1.0
[disc]
mass = 0.05
r_cutoff = 50.0
beta = 0.9
r_in = 0.1
alpha = 2e-3
dust_to_gas = 0.01
wind_sigma_dot = 2.83e-7
"#;

    #[test]
    fn scene_dispatch_recognises_a_disc_without_kind() {
        use crate::scene::{Scene, SceneRun};
        let text = EXAMPLE.replace("t_end = 2.0e7", "t_end = 2.0e4");
        let scene = Scene::from_toml_str(&text).unwrap();
        assert_eq!(scene.kind(), "disc");
        let mut run = scene.start();
        while !run.advance(1000).unwrap().done {}
        let SceneRun::Disc(r) = &run else {
            panic!("not a disc run")
        };
        assert_eq!(r.disc().time(), 2.0e4);
        assert_eq!(
            Scene::from_toml_str(&scene.to_toml_string()).unwrap(),
            scene
        );
        let shipped = include_str!("../../../deploy/scenes/disc.toml");
        assert_eq!(Scene::from_toml_str(shipped).unwrap().kind(), "disc");
    }

    #[test]
    fn toml_round_trip_is_exact() {
        let s = from_toml_str(EXAMPLE).unwrap();
        assert_eq!(from_toml_str(&s.to_toml_string()).unwrap(), s);
    }

    #[test]
    fn example_parses_with_defaults() {
        let s = from_toml_str(EXAMPLE).unwrap();
        assert_eq!(s.params.mass, 0.05);
        assert_eq!(s.params.n_cells, 200);
        assert_eq!(s.output_times[0], 0.0);
        assert_eq!(*s.output_times.last().unwrap(), 2e7);
        let with_kind = format!("kind = \"disc\"\n{EXAMPLE}");
        assert!(from_toml_str(&with_kind).is_ok());
    }

    #[test]
    fn unknown_missing_and_out_of_range_fields_are_named() {
        let e =
            from_toml_str(&EXAMPLE.replace("alpha = 2e-3", "alpha = 2e-3\nalfa = 1")).unwrap_err();
        assert!(e.to_string().contains("alfa"), "{e}");
        let e = from_toml_str(&EXAMPLE.replace("beta = 0.9\n", "")).unwrap_err();
        assert!(e.to_string().contains("beta"), "{e}");
        let e = from_toml_str(&EXAMPLE.replace("beta = 0.9", "beta = 2.5")).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("disc.beta") && m.contains("2.5") && m.contains("[0, 2)"),
            "{m}"
        );
        let e = from_toml_str(&EXAMPLE.replace("t_end = 2.0e7", "t_end = -1")).unwrap_err();
        assert!(e.to_string().contains("t_end"), "{e}");
        let e = from_toml_str(&format!("kind = \"nbody\"\n{EXAMPLE}")).unwrap_err();
        assert!(e.to_string().contains("nbody"), "{e}");
        let e =
            from_toml_str(&format!("{EXAMPLE}[output]\ntimes = [0.0, 5.0, 3.0]\n")).unwrap_err();
        assert!(e.to_string().contains("output.times"), "{e}");
    }

    #[test]
    fn sliced_and_resumed_run_is_bit_identical_to_a_straight_run() {
        let text = EXAMPLE.replace("t_end = 2.0e7", "t_end = 3.0e5");
        let scene = from_toml_str(&text).unwrap();
        let mut straight = scene.start();
        while !straight.advance(u64::MAX).unwrap().done {}
        let mut sliced = scene.start();
        let mut k = 0;
        while !sliced.advance(37).unwrap().done {
            let json = serde_json::to_string(&sliced).unwrap();
            sliced = serde_json::from_str(&json).unwrap();
            k += 1;
        }
        assert!(k > 3);
        let strip = |r: &DiscRun| {
            (
                r.result(),
                serde_json::to_string(&r.disc).unwrap(),
                serde_json::to_string(&r.snapshots).unwrap(),
            )
        };
        assert_eq!(strip(&straight), strip(&sliced));
        let res = straight.result();
        assert_eq!(res.t, 3.0e5);
        assert!(res.budget_error.unwrap() < 1e-12);
        assert!(res.ice_line.unwrap() > 1.0);
        // Snapshots at 0, 1e3, … and exactly at t_end.
        let times: Vec<f64> = straight.snapshots().iter().map(|p| p.t).collect();
        assert_eq!(times[0], 0.0);
        assert_eq!(times[1], 1e3);
        assert_eq!(*times.last().unwrap(), 3.0e5);
    }
}

//! A submission spec resolved into validated systems, ready to store: what
//! `popsynth submit` queues and what the job-system benchmark times. Two kinds of spec: a
//! list of scenes, or a population spec (`model::population::PopulationSpec`, recognised by
//! its `n_systems` key) whose systems are sampled into formation scenes.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use jobs::checksum::Fnv128;
use jobs::{NewPopulation, NewSystem, SampledIc};
use model::population::{scene::formation_table, Population, PopulationSpec, SystemDraw};
use model::scene::Scene;
use rayon::prelude::*;
use serde::Deserialize;

/// The population spec file (this issue: a list of scenes).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Population name: 1..=100 of `A-Za-z0-9._-`.
    pub name: String,
    /// Scene files or globs (`*`, `?` within a path component), relative to the spec file.
    #[serde(default)]
    pub scenes: Vec<String>,
    /// Inline scenes, same content as a scene file.
    #[serde(default)]
    pub scene: Vec<toml::Table>,
    /// Population seed (recorded; per-system RNG streams derive from it), 0..=2^63-1.
    #[serde(default)]
    pub seed: i64,
    /// Attempts per job before it is marked failed, 1..=100.
    #[serde(default = "default_attempts")]
    pub max_attempts: i64,
}

fn default_attempts() -> i64 {
    3
}

/// A spec resolved into validated scenes, ready to store.
pub struct Resolved {
    pub population: NewPopulation,
    pub systems: Vec<NewSystem>,
}

/// Read, parse and validate a spec file and every scene it names.
pub fn resolve(path: &Path) -> Result<Resolved> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading spec {}", path.display()))?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    resolve_text(&text, &base).with_context(|| format!("in spec {}", path.display()))
}

/// As [`resolve`], from the spec text and the directory its relative paths refer to.
pub fn resolve_text(text: &str, base: &Path) -> Result<Resolved> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| anyhow::anyhow!("{}", e.to_string().trim_end()))?;
    if table.contains_key("n_systems") {
        return resolve_population(text, table);
    }
    let spec: Spec =
        toml::from_str(text).map_err(|e| anyhow::anyhow!("{}", e.to_string().trim_end()))?;
    if spec.name.is_empty()
        || spec.name.len() > 100
        || !spec
            .name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "._-".contains(c))
    {
        bail!(
            "invalid `name` = {:?} (allowed: 1 to 100 characters from A-Z a-z 0-9 . _ -)",
            spec.name
        );
    }
    if spec.seed < 0 {
        bail!(
            "invalid `seed` = {} (allowed: 0 ..= {})",
            spec.seed,
            i64::MAX
        );
    }
    check_attempts(spec.max_attempts)?;
    // Gather sources in spec order, then validate them in parallel (order kept).
    let mut sources: Vec<(String, Source)> = Vec::new();
    for pat in &spec.scenes {
        let files = glob(base, pat)?;
        if files.is_empty() {
            bail!(
                "invalid `scenes` entry {pat:?}: matches no file (relative to {})",
                base.display()
            );
        }
        for f in files {
            let t = std::fs::read_to_string(&f)
                .with_context(|| format!("reading scene {}", f.display()))?;
            sources.push((format!("scene {}", f.display()), Source::Text(t)));
        }
    }
    for (i, t) in spec.scene.into_iter().enumerate() {
        sources.push((format!("inline [[scene]] #{}", i + 1), Source::Table(t)));
    }
    if sources.is_empty() {
        bail!("invalid spec: no scenes (give `scenes = [\"...\"]` and/or [[scene]] tables)");
    }
    let results: Vec<Result<NewSystem>> = sources
        .into_par_iter()
        .map(|(origin, src)| canonical_system(src).with_context(|| format!("in {origin}")))
        .collect();
    let mut hash = Fnv128::default();
    hash.field(spec.name.as_bytes());
    hash.field(&spec.seed.to_le_bytes());
    hash.field(&spec.max_attempts.to_le_bytes());
    let mut systems = Vec::with_capacity(results.len());
    for r in results {
        let sys = r?;
        hash.field(sys.scene.as_bytes());
        systems.push(sys);
    }
    Ok(Resolved {
        population: NewPopulation {
            name: spec.name,
            spec: text.to_string(),
            spec_hash: hash.hex(),
            seed: spec.seed,
            max_attempts: spec.max_attempts,
            extend: false,
        },
        systems,
    })
}

fn check_attempts(n: i64) -> Result<()> {
    if !(1..=100).contains(&n) {
        bail!("invalid `max_attempts` = {n} (allowed: 1 ..= 100)");
    }
    Ok(())
}

/// A population spec: `max_attempts` (job setting, default 3) beside the
/// [`PopulationSpec`] keys. Systems 0..n_systems are sampled in parallel, each into a
/// formation scene. The hash leaves `n_systems` out, so a resubmission with a larger count
/// extends the population (system i depends only on the seed and i).
fn resolve_population(text: &str, mut table: toml::Table) -> Result<Resolved> {
    let max_attempts = match table.remove("max_attempts") {
        None => default_attempts(),
        Some(toml::Value::Integer(n)) => n,
        Some(v) => bail!("invalid `max_attempts` = {v} (allowed: an integer 1 ..= 100)"),
    };
    check_attempts(max_attempts)?;
    let spec = PopulationSpec::from_toml_str(&toml::to_string(&table)?)?;
    let seed = i64::try_from(spec.seed).map_err(|_| {
        anyhow::anyhow!(
            "invalid `seed` = {} (allowed: 0 ..= {})",
            spec.seed,
            i64::MAX
        )
    })?;
    let pop = Population::new(&spec)?;
    let systems: Vec<NewSystem> = (0..spec.n_systems)
        .into_par_iter()
        .map(|i| {
            let draw = pop.sample(i)?;
            let mut sys = canonical_system(Source::Table(formation_table(&spec, &draw)))?;
            sys.sampled = Some(sampled(&draw));
            Ok(sys)
        })
        .collect::<Result<_>>()
        .context("sampling the population")?;
    let mut hash = Fnv128::default();
    hash.field(b"population spec");
    hash.field(&max_attempts.to_le_bytes());
    hash.field(
        PopulationSpec {
            n_systems: 0,
            ..spec.clone()
        }
        .to_toml_string()
        .as_bytes(),
    );
    Ok(Resolved {
        population: NewPopulation {
            name: spec.name,
            spec: text.to_string(),
            spec_hash: hash.hex(),
            seed,
            max_attempts,
            extend: true,
        },
        systems,
    })
}

/// The `systems` columns of one draw.
fn sampled(d: &SystemDraw) -> SampledIc {
    SampledIc {
        feh: d.feh,
        dust_to_gas: d.dust_to_gas,
        disc_row: d.disc_row as i64,
        disc_name: d.disc_name.clone(),
        disc_mass: d.disc_mass,
        sigma0: d.sigma0,
        r_cutoff: d.r_cutoff,
        beta: d.beta,
        lifetime_target: d.lifetime,
        wind_rate: d.wind_sigma_dot,
        lifetime_expected: d.lifetime_expected,
        wind_clamp: serde_json::to_value(d.wind_clamp)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default(),
        n_embryos: d.embryos.len() as i64,
    }
}

enum Source {
    Text(String),
    Table(toml::Table),
}

/// Validate one scene and build its stored forms: canonical TOML (`Scene::to_toml_string`,
/// which the model guarantees to read back exactly) and the scene table as given, as JSON.
fn canonical_system(src: Source) -> Result<NewSystem> {
    let table = match src {
        Source::Text(t) => t
            .parse::<toml::Table>()
            .map_err(|e| anyhow::anyhow!("{}", e.to_string().trim_end()))?,
        Source::Table(t) => t,
    };
    let initial = serde_json::to_string(&table)?;
    let s = Scene::from_toml_value(table)?;
    Ok(NewSystem {
        kind: s.kind().to_string(),
        scene: s.to_toml_string(),
        initial,
        sampled: None,
    })
}

/// Files matching `pattern` (relative to `base` unless absolute), sorted. `*` and `?` match
/// within one path component; components without wildcards are taken literally.
pub fn glob(base: &Path, pattern: &str) -> Result<Vec<PathBuf>> {
    let p = Path::new(pattern);
    let mut current: Vec<PathBuf> = vec![if p.is_absolute() {
        PathBuf::from("/")
    } else {
        base.to_path_buf()
    }];
    for comp in p.components() {
        use std::path::Component;
        let part = match comp {
            Component::RootDir | Component::Prefix(_) => continue,
            Component::CurDir => continue,
            Component::ParentDir => "..".to_string(),
            Component::Normal(s) => s.to_string_lossy().into_owned(),
        };
        let mut next = Vec::new();
        for dir in &current {
            if part.contains(['*', '?']) {
                let Ok(rd) = std::fs::read_dir(if dir.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    dir
                }) else {
                    continue;
                };
                let mut names: Vec<String> = rd
                    .filter_map(|e| e.ok())
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .filter(|n| !n.starts_with('.') && wildcard(&part, n))
                    .collect();
                names.sort();
                next.extend(names.into_iter().map(|n| dir.join(n)));
            } else {
                let cand = dir.join(&part);
                if cand.exists() {
                    next.push(cand);
                }
            }
        }
        current = next;
    }
    current.retain(|f| f.is_file());
    Ok(current)
}

/// `*` (any run) and `?` (one character) matching.
fn wildcard(pat: &str, name: &str) -> bool {
    let (p, n): (Vec<char>, Vec<char>) = (pat.chars().collect(), name.chars().collect());
    let (mut pi, mut ni, mut star, mut mark) = (0, 0, None, 0);
    while ni < n.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == n[ni]) {
            pi += 1;
            ni += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some(pi);
            mark = ni;
            pi += 1;
        } else if let Some(s) = star {
            pi = s + 1;
            mark += 1;
            ni = mark;
        } else {
            return false;
        }
    }
    while pi < p.len() && p[pi] == '*' {
        pi += 1;
    }
    pi == p.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wildcards() {
        assert!(wildcard("*.toml", "a.toml"));
        assert!(wildcard("s?-*.toml", "s1-x.toml"));
        assert!(!wildcard("*.toml", "a.tom"));
        assert!(wildcard("*", ""));
        assert!(!wildcard("a*b", "acbd"));
    }

    #[test]
    fn spec_errors_name_the_field() {
        let base = Path::new(".");
        let e = |t: &str| {
            resolve_text(t, base)
                .err()
                .map(|e| format!("{e:#}"))
                .unwrap_or_default()
        };
        assert!(e("name = \"x\"\nscenes = []\nbogus = 1").contains("bogus"));
        assert!(e("name = 3").contains("name"));
        assert!(e("name = \"a b\"\nscenes = [\"x\"]").contains("`name`"));
        assert!(e("name = \"a\"\nmax_attempts = 0\nscenes = [\"x\"]").contains("max_attempts"));
        assert!(e("name = \"a\"\nscenes = [\"no-such-*.toml\"]").contains("matches no file"));
        assert!(e("name = \"a\"").contains("no scenes"));
    }
}

//! The model's layers, bottom to top: units (with the run and validation types every layer
//! shares) → engines (nbody, disc, planet, migration, collision, sph) → impact → system →
//! scene → population. A module may use its own layer and the layers below; engines may use
//! each other as long as no two modules depend on each other. This test reads every
//! `crate::…` path in model/src and fails on an import that goes up a layer or closes a cycle.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

fn layer(module: &str) -> Option<usize> {
    Some(match module {
        "units" | "run" | "validation" | "vec3" => 0,
        "nbody" | "disc" | "planet" | "migration" | "collision" | "sph" => 1,
        "impact" => 2,
        "system" => 3,
        "scene" => 4,
        "population" => 5,
        _ => return None,
    })
}

/// Top-level module → the top-level modules its code names through `crate::`.
fn imports() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut stack = vec![src.clone()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            if p.extension().is_none_or(|x| x != "rs") {
                continue;
            }
            let rel = p.strip_prefix(&src).unwrap();
            let top = rel
                .components()
                .next()
                .unwrap()
                .as_os_str()
                .to_str()
                .unwrap()
                .trim_end_matches(".rs")
                .to_string();
            if top == "lib" {
                continue;
            }
            let text = std::fs::read_to_string(&p).unwrap();
            for line in text.lines() {
                let code = line.split("//").next().unwrap();
                for (i, _) in code.match_indices("crate::") {
                    let used: String = code[i + 7..]
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    if !used.is_empty() && used != top {
                        out.entry(top.clone()).or_default().insert(used);
                    }
                }
            }
        }
    }
    out
}

#[test]
fn every_module_has_a_layer() {
    for (m, used) in imports() {
        assert!(layer(&m).is_some(), "model::{m} has no layer in this test");
        for u in used {
            assert!(
                layer(&u).is_some(),
                "model::{m} uses model::{u}, which has no layer"
            );
        }
    }
}

#[test]
fn no_import_goes_up_a_layer() {
    let mut up = Vec::new();
    for (m, used) in imports() {
        for u in used {
            if layer(&u) > layer(&m) {
                up.push(format!("model::{m} uses model::{u}"));
            }
        }
    }
    assert!(up.is_empty(), "imports up a layer:\n{}", up.join("\n"));
}

#[test]
fn no_two_modules_depend_on_each_other() {
    let g = imports();
    // Depth-first search for a cycle among top-level modules.
    fn visit(
        g: &BTreeMap<String, BTreeSet<String>>,
        m: &str,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| p == m) {
            return Some(path[i..].to_vec());
        }
        if done.contains(m) {
            return None;
        }
        path.push(m.to_string());
        for u in g.get(m).into_iter().flatten() {
            if let Some(c) = visit(g, u, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(m.to_string());
        None
    }
    let mut done = BTreeSet::new();
    for m in g.keys() {
        if let Some(c) = visit(&g, m, &mut Vec::new(), &mut done) {
            panic!("module cycle: {}", c.join(" → "));
        }
    }
}

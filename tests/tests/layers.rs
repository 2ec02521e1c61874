//! The modules of each crate form layers: no module reaches, through
//! `crate::…` paths, a module that reaches it back. Doc comments and test
//! modules are left out (a link in prose or a test's oracle is not a
//! dependency). A circle found is printed with the modules in it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Module name → the modules its code names through `crate::`.
fn graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    // Every file under a folder belongs to the folder's module.
    fn under(dir: &Path, top: &str, files: &mut Vec<(String, std::path::PathBuf)>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                under(&p, top, files);
            } else if p.extension().is_some_and(|x| x == "rs") {
                files.push((top.to_string(), p));
            }
        }
    }
    let mut files = Vec::new();
    for e in std::fs::read_dir(src).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            let top = p.file_name().unwrap().to_string_lossy().into_owned();
            under(&p, &top, &mut files);
        } else if p.extension().is_some_and(|x| x == "rs") {
            files.push((p.file_stem().unwrap().to_string_lossy().into_owned(), p));
        }
    }
    let names: BTreeSet<String> = files.iter().map(|(m, _)| m.clone()).collect();
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (module, path) in &files {
        let text = std::fs::read_to_string(path).unwrap();
        let code = text.split("#[cfg(test)]").next().unwrap();
        let deps = g.entry(module.clone()).or_default();
        for line in code.lines().filter(|l| !l.trim_start().starts_with("//")) {
            let mut rest = line;
            while let Some(k) = rest.find("crate::") {
                rest = &rest[k + 7..];
                // `crate::name` or `crate::{a, b::c}`.
                let group = if let Some(inner) = rest.strip_prefix('{') {
                    inner.split('}').next().unwrap_or("")
                } else {
                    rest
                };
                for item in group.split(',') {
                    let name: String = item
                        .trim()
                        .chars()
                        .take_while(|c| c.is_ascii_lowercase() || *c == '_' || c.is_ascii_digit())
                        .collect();
                    if names.contains(&name) && &name != module {
                        deps.insert(name);
                    }
                    if !rest.starts_with('{') {
                        break;
                    }
                }
            }
        }
    }
    g
}

/// A module that reaches itself through the graph, with the path.
fn circle(g: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        g: &BTreeMap<String, BTreeSet<String>>,
        m: &str,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(k) = path.iter().position(|p| p == m) {
            let mut c = path[k..].to_vec();
            c.push(m.to_string());
            return Some(c);
        }
        if done.contains(m) {
            return None;
        }
        path.push(m.to_string());
        for d in g.get(m).into_iter().flatten() {
            if let Some(c) = visit(g, d, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(m.to_string());
        None
    }
    let mut done = BTreeSet::new();
    g.keys()
        .find_map(|m| visit(g, m, &mut Vec::new(), &mut done))
}

#[test]
fn no_module_reaches_itself() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    for krate in ["sph-neighbors", "sph-core", "sph-boundary", "sph-run"] {
        let g = graph(&root.join("crates").join(krate).join("src"));
        assert!(g.len() > 3, "{krate}: the source was not found");
        if let Some(c) = circle(&g) {
            panic!("{krate}: import circle {}", c.join(" → "));
        }
    }
    let g = graph(&root.join("xtask").join("src"));
    assert!(circle(&g).is_none(), "xtask: {:?}", circle(&g));
}

#[test]
fn a_circle_is_found() {
    let mut g = BTreeMap::new();
    g.insert("a".to_string(), BTreeSet::from(["b".to_string()]));
    g.insert("b".to_string(), BTreeSet::from(["c".to_string()]));
    g.insert("c".to_string(), BTreeSet::from(["a".to_string()]));
    g.insert("d".to_string(), BTreeSet::from(["a".to_string()]));
    assert_eq!(circle(&g).unwrap().len(), 4);
    g.get_mut("c").unwrap().clear();
    assert!(circle(&g).is_none());
}

/// The registries of methods a scene chooses from, each with the one file
/// that registers its entries: adding a viscosity, a wall model or an
/// equation of state is a file of its own plus its arms in that file
/// (`docs/design.md`, "Adding a method"), and the compiler then names every
/// arm still missing. A `match` on a registry anywhere else would be a
/// place the list in the docs does not name, so this test refuses one: a
/// line that names a variant of a registry and then `=>`, outside its
/// registration file and outside tests.
#[test]
fn every_match_on_a_registry_is_in_its_registration_file() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let registries: [(&str, &str); 6] = [
        ("ViscositySpec", "crates/sph-run/src/viscosity.rs"),
        ("Viscous", "crates/sph-run/src/viscosity.rs"),
        ("WallModelKind", "crates/sph-core/src/walls/model.rs"),
        ("AnyWallModel", "crates/sph-core/src/walls/model.rs"),
        ("Eos", "crates/sph-core/src/eos/mod.rs"),
        ("EosKind", "crates/sph-run/src/scene/parts.rs"),
    ];
    fn sources(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                sources(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    for dir in ["crates", "xtask/src"] {
        sources(&root.join(dir), &mut files);
    }
    files.retain(|p| {
        let rel = p.strip_prefix(&root).unwrap();
        !rel.components()
            .any(|c| c.as_os_str() == "tests" || c.as_os_str() == "benches")
    });
    assert!(files.len() > 50, "{} source files", files.len());
    let mut strays = Vec::new();
    let mut seen = BTreeSet::new();
    for path in &files {
        let rel = path
            .strip_prefix(&root)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let text = std::fs::read_to_string(path).unwrap();
        let code = text.split("#[cfg(test)]").next().unwrap();
        for (n, line) in code.lines().enumerate() {
            if line.trim_start().starts_with("//") {
                continue;
            }
            for (ty, home) in registries {
                let pat = format!("{ty}::");
                let arm = line.match_indices(&pat).any(|(k, _)| {
                    let before = line[..k].chars().next_back();
                    let after = line[k + pat.len()..].chars().next();
                    !before.is_some_and(|c| c.is_alphanumeric() || c == '_')
                        && after.is_some_and(|c| c.is_ascii_uppercase())
                        && line[k..].contains("=>")
                });
                if arm {
                    if rel == home {
                        seen.insert(ty);
                    } else {
                        strays.push(format!(
                            "{rel}:{}: a match on {ty} ({home} registers it)",
                            n + 1
                        ));
                    }
                }
            }
        }
    }
    assert!(strays.is_empty(), "{}", strays.join("\n"));
    // Each registration file does hold its registry's arms.
    for (ty, _) in registries {
        assert!(
            seen.contains(ty),
            "no arm of {ty} found in its registration file"
        );
    }
}

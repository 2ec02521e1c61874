//! `--set key=value` overrides on a parsed scene.
//!
//! The scene is turned into a JSON tree, each override replaces the value at
//! its dotted path (`viscosity.alpha`, `walls.0.friction`, `time.end`), and
//! the tree is read back as a scene, so a misspelt key or a value of the
//! wrong type is refused with the key named.
//!
//! Paths go through enum variants transparently: `viscosity.alpha` reaches
//! the `alpha` of whichever variant is there, and naming another variant
//! switches to it (`viscosity.laminar.nu=1e-6`, `resolution.spacing=1e-4`).
//! A `*` step reaches every item of a list (`walls.*.friction=0.3`).
//! Values are JSON (`0.1`, `true`, `[1e-4, 0]`, `"text"`); a bare word is a
//! string, which is how unit variants are given (`density=summation`), and
//! `( … )` may stand for `[ … ]`.

use crate::scene::FieldError;
use crate::scene::Scene;
use serde_json::{Map, Value};

/// Applies every override in order; errors name the key and the reason.
/// Where the overridden scene does not read back as a scene, the key
/// named is the first override whose addition makes it so.
pub fn apply(scene: &Scene, overrides: &[String]) -> Result<Scene, FieldError> {
    let base = serde_json::to_value(scene).map_err(|e| {
        FieldError::new(
            "<scene>",
            format!("cannot apply overrides to a scene with non-finite values: {e}"),
        )
    })?;
    let mut tree = base.clone();
    for item in overrides {
        set_one(&mut tree, item)?;
    }
    serde_json::from_value::<Scene>(tree).map_err(|e| {
        // Which override broke it: the first prefix of them that gives no
        // scene (only reached on failure, so the replay costs nothing in
        // a good run).
        let mut tree = base;
        let culprit = overrides
            .iter()
            .find(|item| {
                set_one(&mut tree, item).is_ok()
                    && serde_json::from_value::<Scene>(tree.clone()).is_err()
            })
            .map_or_else(|| overrides.join(", "), |item| key_of(item).to_string());
        FieldError::new(culprit, format!("override gives an invalid scene: {e}"))
    })
}

/// The key of an override `key=value`.
fn key_of(item: &str) -> &str {
    item.split_once('=').map_or(item, |(k, _)| k).trim()
}

/// Sets one override `key=value` in the scene's tree.
fn set_one(tree: &mut Value, item: &str) -> Result<(), FieldError> {
    let (key, raw) = item
        .split_once('=')
        .ok_or_else(|| FieldError::new(item.to_string(), "an override must read key=value"))?;
    let key = key.trim();
    if key.is_empty() {
        return Err(FieldError::new(item.to_string(), "empty key"));
    }
    let value = parse_value(raw.trim());
    let path: Vec<&str> = key.split('.').collect();
    set(tree, &path, value).map_err(|m| FieldError::new(key.to_string(), m))
}

/// JSON if it parses, with `(…)` read as `[…]`; otherwise a string.
fn parse_value(raw: &str) -> Value {
    if let Ok(v) = serde_json::from_str::<Value>(raw) {
        return v;
    }
    if raw.starts_with('(') && raw.ends_with(')') {
        let inner = format!("[{}]", &raw[1..raw.len() - 1]);
        if let Ok(v) = serde_json::from_str::<Value>(&inner) {
            return v;
        }
    }
    Value::String(raw.to_string())
}

fn set(node: &mut Value, path: &[&str], value: Value) -> Result<(), String> {
    set_in(node, path, value, false)
}

/// Sets the value at `path`; `create` allows new keys (inside a variant
/// that the path has just switched to).
fn set_in(node: &mut Value, path: &[&str], value: Value, create: bool) -> Result<(), String> {
    let Some((head, rest)) = path.split_first() else {
        *node = value;
        return Ok(());
    };
    match node {
        Value::Array(items) if *head == "*" => {
            if items.is_empty() {
                return Err("`*` reaches into an empty list".into());
            }
            for item in items.iter_mut() {
                set_in(item, rest, value.clone(), create)?;
            }
            Ok(())
        }
        Value::Array(items) => {
            let idx: usize = head
                .parse()
                .map_err(|_| format!("`{head}` is not an index into a list"))?;
            let len = items.len();
            let item = items
                .get_mut(idx)
                .ok_or_else(|| format!("index {idx} is out of range (the list has {len})"))?;
            set_in(item, rest, value, create)
        }
        Value::Object(map) => {
            if let Some(child) = map.get_mut(*head) {
                return set_in(child, rest, value, create);
            }
            if create {
                let child = map.entry(head.to_string()).or_insert(Value::Null);
                return set_in(child, rest, value, true);
            }
            // An enum variant (a single-key object): look inside it, or
            // switch to the variant the path names.
            if map.len() == 1 {
                let inner = map.values_mut().next().expect("one entry");
                if let Value::Object(fields) = inner
                    && fields.contains_key(*head)
                {
                    return set_in(inner, path, value, false);
                }
                map.clear();
                let child = map.entry(head.to_string()).or_insert(Value::Null);
                return set_in(child, rest, value, true);
            }
            let known: Vec<&str> = map.keys().map(|k| k.as_str()).collect();
            Err(format!(
                "unknown key `{head}` (expected one of: {})",
                known.join(", ")
            ))
        }
        // A unit variant (or nothing yet) replaced by a variant with fields.
        Value::String(_) | Value::Null => {
            *node = Value::Object(Map::new());
            set_in(node, path, value, true)
        }
        _ => Err(format!("`{head}` reaches into a value that has no fields")),
    }
}

/// The number at a dotted path of the scene (the same paths as [`apply`],
/// through enum variants; a `*` step must find the same number in every
/// item). Errors name the key and the reason.
pub fn get_number(scene: &Scene, key: &str) -> Result<f64, FieldError> {
    let tree = serde_json::to_value(scene)
        .map_err(|e| FieldError::new(key, format!("the scene has non-finite values: {e}")))?;
    let path: Vec<&str> = key.split('.').collect();
    let mut found = Vec::new();
    get_in(&tree, &path, &mut found).map_err(|m| FieldError::new(key.to_string(), m))?;
    let first = *found
        .first()
        .ok_or_else(|| FieldError::new(key, "the path reaches no value"))?;
    if found.iter().any(|v| v.to_bits() != first.to_bits()) {
        return Err(FieldError::new(
            key,
            format!("`*` reaches different values ({found:?}); name one item"),
        ));
    }
    Ok(first)
}

fn get_in(node: &Value, path: &[&str], found: &mut Vec<f64>) -> Result<(), String> {
    let Some((head, rest)) = path.split_first() else {
        return match node.as_f64() {
            Some(v) => {
                found.push(v);
                Ok(())
            }
            None => Err(format!("the value there is not a number: {node}")),
        };
    };
    match node {
        Value::Array(items) if *head == "*" => {
            for item in items {
                get_in(item, rest, found)?;
            }
            Ok(())
        }
        Value::Array(items) => {
            let idx: usize = head
                .parse()
                .map_err(|_| format!("`{head}` is not an index into a list"))?;
            let item = items.get(idx).ok_or_else(|| {
                format!("index {idx} is out of range (the list has {})", items.len())
            })?;
            get_in(item, rest, found)
        }
        Value::Object(map) => {
            if let Some(child) = map.get(*head) {
                return get_in(child, rest, found);
            }
            // Through an enum variant (a single-key object).
            if map.len() == 1
                && let Some(Value::Object(fields)) = map.values().next()
                && fields.contains_key(*head)
            {
                return get_in(map.values().next().expect("one entry"), path, found);
            }
            let known: Vec<&str> = map.keys().map(|k| k.as_str()).collect();
            Err(format!(
                "unknown key `{head}` (expected one of: {})",
                known.join(", ")
            ))
        }
        _ => Err(format!("`{head}` reaches into a value that has no fields")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{DensityMode, Resolution, ViscositySpec};

    fn over(s: &[&str]) -> Result<Scene, FieldError> {
        let o: Vec<String> = s.iter().map(|x| x.to_string()).collect();
        apply(&Scene::default(), &o)
    }

    #[test]
    fn paths_values_and_variants() {
        let s = over(&["viscosity.alpha=0.3", "time.end=2", "density=summation"]).unwrap();
        assert_eq!(
            s.viscosity,
            ViscositySpec::Artificial {
                alpha: 0.3,
                beta: 0.0
            }
        );
        assert_eq!(s.time.end, 2.0);
        assert_eq!(s.density, DensityMode::Summation);
        let s = over(&["viscosity.laminar.nu=1e-6", "resolution.spacing=1e-4"]).unwrap();
        assert_eq!(s.viscosity, ViscositySpec::Laminar { nu: 1e-6 });
        assert_eq!(s.resolution, Resolution::Spacing(1e-4));
        let s = over(&["body_force=(1e-4, 0)", "probes.bins=12"]).unwrap();
        assert_eq!(s.body_force, [1e-4, 0.0]);
        assert_eq!(s.probes.bins, Some(12));
        let s = over(&["fluid.0.max=[0.01, 0.01]"]).unwrap();
        assert_eq!(s.fluid[0].bounds().1, [0.01, 0.01]);
    }

    #[test]
    fn wildcards_and_reading_numbers_back() {
        let base = Scene::parse(crate::cases::get("tube").unwrap(), "tube").unwrap();
        let s = apply(&base, &["walls.*.friction=0.25".to_string()]).unwrap();
        assert!(s.walls.iter().all(|w| w.friction == 0.25));
        assert_eq!(get_number(&s, "walls.*.friction").unwrap(), 0.25);
        assert_eq!(get_number(&s, "viscosity.alpha").unwrap(), 0.1);
        assert_eq!(get_number(&s, "walls.1.friction").unwrap(), 0.25);
        // A wall the scene leaves at rest is set turning, and a turning one
        // stopped.
        let tc = Scene::parse(crate::cases::get("taylor_couette").unwrap(), "tc").unwrap();
        let turned = apply(
            &tc,
            &[
                "walls.1.motion.angular_velocity.constant=0.05".to_string(),
                "walls.0.motion.angular_velocity.constant=0".to_string(),
            ],
        )
        .unwrap();
        assert!(turned.walls[0].motion.is_rest() && !turned.walls[1].motion.is_rest());
        let s = apply(&s, &["walls.0.friction=0.5".to_string()]).unwrap();
        let e = get_number(&s, "walls.*.friction").unwrap_err();
        assert!(e.message.contains("different values"), "{}", e.message);
        assert!(
            get_number(&s, "viscosity.nu")
                .unwrap_err()
                .message
                .contains("unknown key")
        );
        assert!(
            get_number(&s, "name")
                .unwrap_err()
                .message
                .contains("not a number")
        );
    }

    #[test]
    fn bad_overrides_name_the_key() {
        let e = over(&["time.ned=2"]).unwrap_err();
        assert_eq!(e.field, "time.ned");
        assert!(e.message.contains("unknown key"), "{}", e.message);
        let e = over(&["time.end=soon"]).unwrap_err();
        assert!(e.message.contains("invalid"), "{}", e.message);
        // Among several, the one that breaks the scene is named.
        let e = over(&[
            "time.end=2",
            "particle_shifting=sideways",
            "density=summation",
        ])
        .unwrap_err();
        assert_eq!(e.field, "particle_shifting");
        assert!(e.message.contains("unknown variant"), "{}", e.message);
        let e = over(&["fluid.3.max=[0,0]"]).unwrap_err();
        assert!(e.message.contains("out of range"));
        assert!(over(&["novalue"]).is_err());
    }
}

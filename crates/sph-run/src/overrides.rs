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
use std::collections::HashSet;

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
    let tree = apply_all(&base, overrides, Reading::Variants)?;
    let first = serde_json::from_value::<Scene>(tree);
    let e = match first {
        Ok(scene) => return Ok(scene),
        Err(e) => e,
    };
    // A one-field struct reads like an enum variant; if taking it as one
    // gives no scene, take a new key there as a new field instead.
    if let Ok(tree) = apply_all(&base, overrides, Reading::Fields)
        && let Ok(scene) = serde_json::from_value::<Scene>(tree)
    {
        return Ok(scene);
    }
    // Which override broke it: the first prefix of them that gives no
    // scene (only reached on failure, so the replay costs nothing in a good
    // run).
    let culprit = (1..=overrides.len())
        .find(|&n| {
            apply_all(&base, &overrides[..n], Reading::Variants)
                .is_ok_and(|tree| serde_json::from_value::<Scene>(tree).is_err())
        })
        .map_or_else(
            || overrides.join(", "),
            |n| key_of(&overrides[n - 1]).to_string(),
        );
    Err(FieldError::new(
        culprit,
        format!("override gives an invalid scene: {e}"),
    ))
}

/// How a single-key object that lacks a path's next key is read: as an
/// enum variant (the key names another variant to switch to) or as a struct
/// with one field (the key is a field to add). An object an earlier
/// override of the same call created is always a struct being filled.
#[derive(Clone, Copy, PartialEq)]
enum Reading {
    Variants,
    Fields,
}

/// Every override applied in order to a copy of `base`.
fn apply_all(base: &Value, overrides: &[String], reading: Reading) -> Result<Value, FieldError> {
    let mut tree = base.clone();
    let mut created = HashSet::new();
    for item in overrides {
        set_one(&mut tree, item, reading, &mut created)?;
    }
    Ok(tree)
}

/// The key of an override `key=value`.
fn key_of(item: &str) -> &str {
    item.split_once('=').map_or(item, |(k, _)| k).trim()
}

/// Sets one override `key=value` in the scene's tree.
fn set_one(
    tree: &mut Value,
    item: &str,
    reading: Reading,
    created: &mut HashSet<String>,
) -> Result<(), FieldError> {
    let (key, raw) = item
        .split_once('=')
        .ok_or_else(|| FieldError::new(item.to_string(), "an override must read key=value"))?;
    let key = key.trim();
    if key.is_empty() {
        return Err(FieldError::new(item.to_string(), "empty key"));
    }
    let value = parse_value(raw.trim());
    let path: Vec<&str> = key.split('.').collect();
    let mut at = Walk {
        here: String::new(),
        reading,
        created,
    };
    at.set_in(tree, &path, value, false)
        .map_err(|m| FieldError::new(key.to_string(), m))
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

/// Where a path has reached in the tree, and the objects this call's
/// overrides created (by their dotted paths).
struct Walk<'a> {
    here: String,
    reading: Reading,
    created: &'a mut HashSet<String>,
}

impl Walk<'_> {
    /// `here` extended by `key` for the walk below it, restored after.
    fn into<T>(&mut self, key: &str, f: impl FnOnce(&mut Self) -> T) -> T {
        let len = self.here.len();
        if !self.here.is_empty() {
            self.here.push('.');
        }
        self.here.push_str(key);
        let out = f(self);
        self.here.truncate(len);
        out
    }

    /// Sets the value at `path`; `create` allows new keys (inside a variant
    /// that the path has just switched to).
    fn set_in(
        &mut self,
        node: &mut Value,
        path: &[&str],
        value: Value,
        create: bool,
    ) -> Result<(), String> {
        let Some((head, rest)) = path.split_first() else {
            *node = value;
            return Ok(());
        };
        match node {
            Value::Array(items) if *head == "*" => {
                if items.is_empty() {
                    return Err("`*` reaches into an empty list".into());
                }
                for (k, item) in items.iter_mut().enumerate() {
                    self.into(&k.to_string(), |w| {
                        w.set_in(item, rest, value.clone(), create)
                    })?;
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
                self.into(head, |w| w.set_in(item, rest, value, create))
            }
            Value::Object(map) => {
                if let Some(child) = map.get_mut(*head) {
                    return self.into(head, |w| w.set_in(child, rest, value, create));
                }
                let filling =
                    create || self.reading == Reading::Fields || self.created.contains(&self.here);
                if filling || map.len() != 1 {
                    if !filling {
                        let known: Vec<&str> = map.keys().map(|k| k.as_str()).collect();
                        return Err(format!(
                            "unknown key `{head}` (expected one of: {})",
                            known.join(", ")
                        ));
                    }
                    let child = map.entry(head.to_string()).or_insert(Value::Null);
                    return self.into(head, |w| w.set_in(child, rest, value, true));
                }
                // An enum variant (a single-key object): look inside it, or
                // switch to the variant the path names.
                let (name, inner) = map.iter_mut().next().expect("one entry");
                if let Value::Object(fields) = inner
                    && fields.contains_key(*head)
                {
                    let name = name.clone();
                    return self.into(&name, |w| w.set_in(inner, path, value, false));
                }
                map.clear();
                let child = map.entry(head.to_string()).or_insert(Value::Null);
                self.into(head, |w| w.set_in(child, rest, value, true))
            }
            // A unit variant replaced by a variant with fields, or the
            // body of a new variant or field (nothing yet), which later
            // overrides fill key by key.
            Value::String(_) | Value::Null => {
                if node.is_null() {
                    self.created.insert(self.here.clone());
                }
                *node = Value::Object(Map::new());
                self.set_in(node, path, value, true)
            }
            _ => Err(format!("`{head}` reaches into a value that has no fields")),
        }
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
    use crate::scene::{DensityMode, Resolution, ShiftingSpec, ViscositySpec};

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
        assert_eq!(
            s.viscosity,
            ViscositySpec::Laminar {
                nu: 1e-6,
                normalisation: Default::default()
            }
        );
        assert_eq!(s.resolution, Resolution::Spacing(1e-4));
        let s = over(&["body_force=(1e-4, 0)", "probes.bins=12"]).unwrap();
        assert_eq!(s.body_force, [1e-4, 0.0]);
        assert_eq!(s.probes.bins, Some(12));
        let s = over(&["fluid.0.max=[0.01, 0.01]"]).unwrap();
        assert_eq!(s.fluid[0].bounds().1, [0.01, 0.01]);
    }

    /// A variant switched to by one override is filled field by field by
    /// the next ones (its body has one key after the first of them, which
    /// must not read as a variant of its own), and switching again still
    /// replaces it.
    #[test]
    fn a_new_variant_is_filled_one_field_at_a_time() {
        let s = over(&[
            "particle_shifting.fickian.coefficient=30",
            "particle_shifting.fickian.max_shift=0.2",
            "particle_shifting.fickian.taylor=true",
        ])
        .unwrap();
        assert_eq!(
            s.particle_shifting,
            ShiftingSpec::Fickian {
                coefficient: 30.0,
                max_shift: 0.2,
                taylor: true
            }
        );
        let s = over(&[
            "particle_shifting.fickian.coefficient=30",
            "particle_shifting.background.pressure=0.5",
            "particle_shifting.background.max_shift=0.1",
        ])
        .unwrap();
        assert_eq!(
            s.particle_shifting,
            ShiftingSpec::Background {
                pressure: 0.5,
                max_shift: 0.1,
                taylor: false,
                stress: false
            }
        );
        let e = over(&["particle_shifting.fickian.coefficient=30"]).unwrap_err();
        assert_eq!(e.field, "particle_shifting.fickian.coefficient");
        assert!(e.message.contains("max_shift"), "{}", e.message);
        let e = over(&[
            "particle_shifting.fickian.coefficient=30",
            "particle_shifting.fickian.max_shfit=0.2",
        ])
        .unwrap_err();
        assert!(e.message.contains("max_shfit"), "{}", e.message);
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

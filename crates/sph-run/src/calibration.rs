//! Calibration tables: the scene parameters fitted per particle count so
//! that a coarse run reproduces a fine reference run (written by `cargo
//! xtask calibrate`, read by `sph run --calibration DIR`).
//!
//! A table names its scene, the parameters (scene paths, as `--set` takes
//! them) and, per requested particle count, the fitted values. A run picks
//! the entry of its own count; a count the table does not hold is refused
//! rather than guessed.

use crate::scene::{Resolution, Scene, SceneError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// File name of the table inside a calibration folder.
pub const FILE: &str = "calibration.json";

/// Format version of [`Calibration`].
pub const VERSION: u32 = 1;

/// The fitted parameters of one scene, per particle count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// Format version ([`VERSION`]).
    pub version: u32,
    /// The scene's `name`.
    pub scene: String,
    /// The parameters fitted, as scene paths (`viscosity.alpha`).
    pub params: Vec<String>,
    /// The requested particle count of the reference run.
    pub reference_particles: usize,
    /// What was matched (`profile`, `peak`, `settling`, `all`).
    pub matching: String,
    /// One entry per calibrated count.
    pub entries: Vec<CalibrationEntry>,
}

/// The fitted values at one particle count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationEntry {
    /// Requested particle count (`resolution: particles(N)`).
    pub particles: usize,
    /// The fitted value of each parameter, in the order of `params`.
    pub values: Vec<f64>,
    /// The mismatch left at those values (a fraction).
    pub mismatch: f64,
}

impl Calibration {
    /// Reads `dir/calibration.json`; errors name the file and what is wrong.
    pub fn load(dir: &Path) -> Result<Calibration, SceneError> {
        let path = dir.join(FILE);
        let file = path.display().to_string();
        let text = std::fs::read_to_string(&path).map_err(|e| SceneError::Io {
            file: file.clone(),
            message: e.to_string(),
        })?;
        let field = |field: &str, message: String| SceneError::Field {
            file: file.clone(),
            field: field.to_string(),
            message,
        };
        let table: Calibration = serde_json::from_str(&text)
            .map_err(|e| field("<table>", format!("not a calibration table: {e}")))?;
        if table.version != VERSION {
            return Err(field(
                "version",
                format!("format {} (this code reads {VERSION})", table.version),
            ));
        }
        for (k, e) in table.entries.iter().enumerate() {
            if e.values.len() != table.params.len() {
                return Err(field(
                    &format!("entries[{k}].values"),
                    format!(
                        "{} values for {} parameters",
                        e.values.len(),
                        table.params.len()
                    ),
                ));
            }
            if let Some(v) = e.values.iter().find(|v| !v.is_finite()) {
                return Err(field(
                    &format!("entries[{k}].values"),
                    format!("{v} is not a finite number"),
                ));
            }
        }
        Ok(table)
    }

    /// The `key=value` overrides that apply this table's values to `scene`
    /// (a scene of the table's name, resolved by particle count). `file`
    /// names the table in errors.
    pub fn overrides_for(&self, scene: &Scene, file: &str) -> Result<Vec<String>, SceneError> {
        let field = |field: &str, message: String| SceneError::Field {
            file: file.to_string(),
            field: field.to_string(),
            message,
        };
        if scene.name != self.scene {
            return Err(field(
                "scene",
                format!(
                    "the table calibrates scene `{}`, not `{}`",
                    self.scene, scene.name
                ),
            ));
        }
        let Resolution::Particles(n) = scene.resolution else {
            return Err(field(
                "entries",
                "a calibration applies to a run given by particle count (resolution: particles(N))"
                    .into(),
            ));
        };
        let entry = self
            .entries
            .iter()
            .find(|e| e.particles == n)
            .ok_or_else(|| {
                let have: Vec<String> = self
                    .entries
                    .iter()
                    .map(|e| e.particles.to_string())
                    .collect();
                field(
                    "entries",
                    format!(
                        "no entry for {n} particles (the table holds {})",
                        if have.is_empty() {
                            "none".to_string()
                        } else {
                            have.join(", ")
                        }
                    ),
                )
            })?;
        Ok(self
            .params
            .iter()
            .zip(&entry.values)
            .map(|(p, v)| format!("{p}={v:?}"))
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Calibration {
        Calibration {
            version: VERSION,
            scene: "tube".into(),
            params: vec!["viscosity.alpha".into()],
            reference_particles: 3000,
            matching: "profile".into(),
            entries: vec![CalibrationEntry {
                particles: 300,
                values: vec![0.0421],
                mismatch: 0.01,
            }],
        }
    }

    #[test]
    fn picks_the_entry_of_the_count_and_refuses_others() {
        let mut s = Scene::parse(crate::cases::get("tube").unwrap(), "tube").unwrap();
        s.resolution = Resolution::Particles(300);
        let o = table().overrides_for(&s, "t.json").unwrap();
        assert_eq!(o, vec!["viscosity.alpha=0.0421".to_string()]);
        let applied = crate::overrides::apply(&s, &o).unwrap();
        assert_eq!(
            crate::overrides::get_number(&applied, "viscosity.alpha").unwrap(),
            0.0421
        );
        s.resolution = Resolution::Particles(600);
        let e = table().overrides_for(&s, "t.json").unwrap_err().to_string();
        assert!(e.contains("no entry for 600") && e.contains("300"), "{e}");
        s.name = "other".into();
        let e = table().overrides_for(&s, "t.json").unwrap_err().to_string();
        assert!(e.contains("calibrates scene `tube`"), "{e}");
    }

    #[test]
    fn a_bad_table_names_the_file_and_field() {
        let dir = std::env::temp_dir().join(format!("sph-calib-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut t = table();
        t.entries[0].values.push(1.0);
        std::fs::write(dir.join(FILE), serde_json::to_string(&t).unwrap()).unwrap();
        let e = Calibration::load(&dir).unwrap_err().to_string();
        assert!(
            e.contains("calibration.json") && e.contains("entries[0].values"),
            "{e}"
        );
        std::fs::write(dir.join(FILE), "{").unwrap();
        let e = Calibration::load(&dir).unwrap_err().to_string();
        assert!(e.contains("not a calibration table"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
        let e = Calibration::load(&dir).unwrap_err().to_string();
        assert!(e.contains("calibration.json"), "{e}");
    }
}

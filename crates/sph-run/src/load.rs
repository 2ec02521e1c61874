//! Reading a scene: a file or a built-in case, parsed, its `--set`
//! overrides applied, every value checked.

use crate::scene::{FieldError, Scene, SceneError};

/// The largest scene file read (bytes).
pub const MAX_SCENE_BYTES: u64 = 16 << 20;

/// Reads a scene given on the command line: a file path, or the name of a
/// built-in case; `None` is the default case. Returns the text and the name
/// errors should use.
pub fn read_scene_source(arg: Option<&str>) -> Result<(String, String), SceneError> {
    let Some(arg) = arg else {
        let text = crate::cases::get(crate::cases::DEFAULT).expect("default case exists");
        return Ok((
            text.to_string(),
            format!("<built-in {}>", crate::cases::DEFAULT),
        ));
    };
    let path = std::path::Path::new(arg);
    if path.exists() {
        let err = |message: String| SceneError::Io {
            file: arg.to_string(),
            message,
        };
        let meta = std::fs::metadata(path).map_err(|e| err(e.to_string()))?;
        if !meta.is_file() {
            return Err(err(
                "not a regular file (a scene is read from a file)".into()
            ));
        }
        if meta.len() > MAX_SCENE_BYTES {
            return Err(err(format!(
                "{} bytes is more than the {MAX_SCENE_BYTES} a scene file may hold",
                meta.len()
            )));
        }
        use std::io::Read;
        let mut text = String::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_SCENE_BYTES + 1).read_to_string(&mut text))
            .map_err(|e| err(e.to_string()))?;
        if text.len() as u64 > MAX_SCENE_BYTES {
            return Err(err(format!(
                "more than the {MAX_SCENE_BYTES} bytes a scene file may hold"
            )));
        }
        return Ok((text, arg.to_string()));
    }
    if let Some(text) = crate::cases::get(arg) {
        return Ok((text.to_string(), format!("<built-in {arg}>")));
    }
    let names: Vec<&str> = crate::cases::CASES.iter().map(|c| c.0).collect();
    Err(SceneError::Io {
        file: arg.to_string(),
        message: format!(
            "no such file, and not a built-in case ({})",
            names.join(", ")
        ),
    })
}

impl Scene {
    /// Parses, applies `key=value` overrides and validates.
    pub fn load(text: &str, file: &str, overrides: &[String]) -> Result<Scene, SceneError> {
        let scene = Scene::parse(text, file)?;
        scene.validate(file)?;
        if overrides.is_empty() {
            return Ok(scene);
        }
        let scene = crate::overrides::apply(&scene, overrides).map_err(
            |FieldError { field, message }| SceneError::Field {
                file: file.to_string(),
                field,
                message,
            },
        )?;
        scene.validate(file)?;
        Ok(scene)
    }

    /// Checks every value; the first problem found is returned.
    pub fn validate(&self, file: &str) -> Result<(), SceneError> {
        crate::validate::validate(self).map_err(|FieldError { field, message }| SceneError::Field {
            file: file.to_string(),
            field,
            message,
        })
    }
}

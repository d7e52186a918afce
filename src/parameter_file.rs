//! Parameter files: a TOML table `\[parameters\]` whose keys are Real
//! parameter names of the model description and whose values are
//! `{ value = <number>, unit = "<the parameter's unit>" }`.
//!
//! ```toml
//! \[parameters\]
//! X_uu = { value = -26.1, unit = "kg/m" }
//! t1_k_fwd = { value = 0.43, unit = "N/V" }
//! ```
//!
//! A file may hold any subset of the parameters. Unknown keys, missing or
//! wrong units and non-finite values are refused with a message naming the
//! key; physical validity is checked afterwards with all other parameters.

use crate::variables::table::variable;
use crate::variables::Param;
use fmi_export::VarType;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    parameters: BTreeMap<String, Entry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    value: f64,
    unit: Option<String>,
}

/// Resolves a `parameter_file` value: absolute, or relative to the FMU's
/// resources directory.
pub fn resolve(name: &str, resources: Option<&Path>) -> Result<PathBuf, String> {
    fmi_export::resource_file("parameter_file", name, resources)
}

/// Parses a parameter file's text into (parameter, value) pairs.
pub fn parse(text: &str, origin: &str) -> Result<Vec<(Param, f64)>, String> {
    let file: File = toml::from_str(text).map_err(|e| format!("{origin}: {}", e.message()))?;
    let mut out = Vec::with_capacity(file.parameters.len());
    for (key, entry) in file.parameters {
        let param = Param::ALL.into_iter().find(|p| p.name() == key).ok_or_else(|| {
            format!("{origin}: unknown parameter \"{key}\" (not a Real parameter of the model description)")
        })?;
        match entry.unit.as_deref() {
            None => {
                return Err(format!(
                "{origin}: parameter \"{key}\" has no unit; write {{ value = {}, unit = \"{}\" }}",
                entry.value,
                param.unit()
            ))
            }
            Some(unit) if unit != param.unit() => {
                return Err(format!(
                    "{origin}: parameter \"{key}\" is given in \"{unit}\", the model uses \"{}\"",
                    param.unit()
                ))
            }
            Some(_) => {}
        }
        if !entry.value.is_finite() {
            return Err(format!(
                "{origin}: parameter \"{key}\" = {} is not a finite number",
                entry.value
            ));
        }
        if let Some(var) = variable(VarType::Real, param.value_reference()) {
            if !(var.min..=var.max).contains(&entry.value) {
                return Err(format!(
                    "{origin}: parameter \"{key}\" = {} is outside its range [{}, {}] (min and max of the model description)",
                    entry.value, var.min, var.max
                ));
            }
        }
        out.push((param, entry.value));
    }
    Ok(out)
}

/// Reads and parses a parameter file.
pub fn load(path: &Path) -> Result<Vec<(Param, f64)>, String> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read parameter_file {origin}: {e}"))?;
    parse(&text, &origin)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn reads_values_with_their_units() {
        let v = parse(
            "[parameters]\nX_uu = { value = -30.5, unit = \"kg/m\" }\nm = { value = 3.1, unit = \"kg\" }\n",
            "t",
        )
        .unwrap();
        assert_eq!(v, vec![(Param::X_uu, -30.5), (Param::m, 3.1)]);
    }

    #[test]
    fn refuses_unknown_keys_missing_or_wrong_units_and_bad_values() {
        for (text, names) in [
            (
                "[parameters]\nX_uuu = { value = 1.0, unit = \"kg/m\" }",
                "X_uuu",
            ),
            ("[parameters]\nm = { value = 3.0 }", "no unit"),
            ("[parameters]\nm = { value = 3.0, unit = \"g\" }", "\"g\""),
            (
                "[parameters]\nm = { value = nan, unit = \"kg\" }",
                "not a finite",
            ),
            ("[parameters]\nm = 3.0", "t"),
            ("[params]\n", "t"),
        ] {
            let err = parse(text, "t").unwrap_err();
            assert!(err.contains(names), "{text}: {err}");
        }
    }

    #[test]
    fn relative_names_need_a_resource_directory() {
        assert_eq!(
            resolve("a.toml", Some(Path::new("/r"))).unwrap(),
            PathBuf::from("/r/a.toml")
        );
        assert_eq!(
            resolve("/abs/a.toml", None).unwrap(),
            PathBuf::from("/abs/a.toml")
        );
        assert!(resolve("a.toml", None).is_err());
    }
}

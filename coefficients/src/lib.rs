//! Hydrodynamic coefficients the way the paper gets them (issue 5): an
//! analytical first estimate from the vehicle's geometry, identification
//! from pool tests, and how much each coefficient group matters.
//!
//! A crate of its own beside the plant (`amc_rov_iv`), whose physics and
//! parameter types it uses: the `rov` command and the tests link it, the
//! FMU's shared library does not.
//!
//! - [`vehicle`]: the vehicle description file (components, thrusters, water).
//! - [`estimate`]: every model parameter from a description, with the
//!   contributions of each component; writes parameter files and keeps the
//!   model description's start values and `docs/parameters.md` in step.
//! - [`identify`]: least-squares identification from logged pool tests.
//! - [`sensitivity`]: steady surge, turn, sink rate and roll period with each
//!   coefficient group changed by ±20 %, and the report `docs/coefficients.md`.
//!
//! Parameter files (read by the FMU's `parameter_file`, see
//! [`amc_rov_iv::parameter_file`]) are TOML with one table `\[parameters\]`:
//! `X_uu = { value = -26.1, unit = "kg/m" }`.

pub mod estimate;
pub mod identify;
pub mod sensitivity;
pub mod vehicle;

use amc_rov_iv::variables::Param;
use std::fmt::Write as _;

/// A parameter file: a header comment (each line prefixed with `# `), then
/// `\[parameters\]` with one `name = { value = …, unit = "…" }` line per value,
/// the value in Rust's shortest round-trip form (read back exactly).
pub fn parameter_file_text(header: &str, values: &[(Param, f64)]) -> String {
    let mut out = String::new();
    for line in header.lines() {
        let _ = writeln!(out, "# {line}");
    }
    let _ = writeln!(
        out,
        "# Format: one table [parameters]; each key a Real parameter of the model description,\n# each value {{ value = <number>, unit = \"<the parameter's unit>\" }}."
    );
    let _ = writeln!(out, "\n[parameters]");
    for (param, value) in values {
        let _ = writeln!(
            out,
            "{} = {{ value = {}, unit = \"{}\" }}",
            param.name(),
            estimate::format_start(*value),
            param.unit()
        );
    }
    out
}

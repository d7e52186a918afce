//! `rov sensitivity`.

use amc_rov_coefficients::estimate::estimate;
use amc_rov_coefficients::sensitivity::{report, sensitivity};
use amc_rov_coefficients::vehicle::VehicleDescription;
use std::path::PathBuf;

/// Arguments of `rov sensitivity`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The vehicle description (TOML) [default: ROOT/resources/amc_rov_iv.toml].
    file: Option<PathBuf>,
    /// Write the full report (estimate, margins, sensitivity, BlueROV2 comparison) as Markdown.
    #[arg(long, value_name = "PATH")]
    out: Option<PathBuf>,
}

/// Runs `rov sensitivity`.
pub fn run(args: &Args) -> Result<(), String> {
    let path = args.file.clone().unwrap_or_else(super::default_description);
    let description = VehicleDescription::load(&path).map_err(|e| e.to_string())?;
    let est = estimate(&description).map_err(|e| e.to_string())?;
    let s = sensitivity(&est.parameters()).map_err(|e| e.to_string())?;
    print!("{}", s.markdown());
    if let Some(out) = &args.out {
        let text =
            report(&description, &est, &super::display_path(&path)).map_err(|e| e.to_string())?;
        std::fs::write(out, text).map_err(|e| format!("cannot write {}: {e}", out.display()))?;
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}

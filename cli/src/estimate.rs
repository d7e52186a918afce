//! `rov estimate`.

use amc_rov_coefficients::estimate::{
    estimate, parameters_markdown, update_model_description, StabilityMargins,
};
use amc_rov_coefficients::vehicle::VehicleDescription;
use std::path::PathBuf;

/// Arguments of `rov estimate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The vehicle description (TOML), e.g. resources/amc_rov_iv.toml.
    file: PathBuf,
    /// Write the estimate as a parameter file for the FMU's `parameter_file`.
    #[arg(long, value_name = "PATH")]
    out: Option<PathBuf>,
    /// Write the estimate into the start values of ROOT/modelDescription/modelDescription.xml
    /// and regenerate ROOT/docs/parameters.md (the FMU's defaults).
    #[arg(long)]
    update_model_description: bool,
    /// How many contributions to show per coefficient.
    #[arg(long, default_value_t = 3)]
    top: usize,
}

/// Runs `rov estimate`.
pub fn run(args: &Args) -> Result<(), String> {
    let description = VehicleDescription::load(&args.file).map_err(|e| e.to_string())?;
    let est = estimate(&description).map_err(|e| e.to_string())?;
    print!("{}", est.table(args.top));
    let m = StabilityMargins::of(&est.parameters());
    println!(
        "\nStraight-line stability at the full-voltage surge speed u0 = {:.4} m/s:",
        m.surge_speed
    );
    println!(
        "  yaw:   Y_v N_r = {:.4} vs Munk (m - X_udot)(X_udot - Y_vdot) u0^2 = {:.4} (ratio {:.2}, need > 1.5)",
        m.yaw_damping,
        m.yaw_munk,
        m.yaw_damping / m.yaw_munk
    );
    println!(
        "  pitch: z_g W - z_b B = {:.4} N.m/rad vs Munk (X_udot - Z_wdot) u0^2 = {:.4} N.m/rad (ratio {:.2})",
        m.pitch_restoring,
        m.pitch_munk,
        m.pitch_restoring / m.pitch_munk
    );
    let name = super::display_path(&args.file);
    if let Some(out) = &args.out {
        std::fs::write(out, est.parameter_file(&name))
            .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
        eprintln!("wrote {}", out.display());
    }
    if args.update_model_description {
        let root = super::root();
        let xml_path = root.join("modelDescription").join("modelDescription.xml");
        let xml = std::fs::read_to_string(&xml_path)
            .map_err(|e| format!("cannot read {}: {e}", xml_path.display()))?;
        let updated = update_model_description(&xml, &est)?;
        std::fs::write(&xml_path, updated)
            .map_err(|e| format!("cannot write {}: {e}", xml_path.display()))?;
        let md_path = root.join("docs").join("parameters.md");
        std::fs::write(&md_path, parameters_markdown(&est, &name))
            .map_err(|e| format!("cannot write {}: {e}", md_path.display()))?;
        eprintln!("updated {} and {}", xml_path.display(), md_path.display());
    }
    Ok(())
}

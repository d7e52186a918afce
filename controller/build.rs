//! Generates the controller's variable table (`$OUT_DIR/variables.rs`) from
//! `modelDescription/modelDescription.xml` with the workspace's one generator,
//! `fmi_model_description::table`.

fn main() {
    if let Err(message) = fmi_model_description::table::write_for_build_script() {
        println!("cargo:warning=modelDescription check failed: {message}");
        std::process::exit(1);
    }
}

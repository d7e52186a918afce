//! The model description as the tasks read it: the workspace's one reader
//! (crate `fmi_model_description`, also used by the FMUs' build scripts), so
//! the packaged XML, the documentation and the variable tables can never read
//! it differently.

pub use fmi_model_description::{ModelDescription, ScalarVariable};

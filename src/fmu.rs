//! The plant as an FMU: [`Plant`] implements the shared layer's
//! [`fmi_export::Model`], mapping value references to the generated
//! variable table and the plant's errors to the messages the importer sees.
//! The C exports themselves are generated in [`crate::fmi`].

use crate::physics::integrator::{SubstepError, MAX_SUBSTEPS};
use crate::physics::vehicle::StepError;
use crate::plant::{Plant, Snapshot, DEFAULT_TOLERANCE, SNAPSHOT_VALUES};
use crate::variables::{IntParam, RealVar, StrParam, GUID, MODEL_IDENTIFIER};
use fmi_export::{Access, Model, StepFailure, VarType, Variable};
use std::path::Path;

impl Model for Plant {
    const MODEL_IDENTIFIER: &'static str = MODEL_IDENTIFIER;
    const GUID: &'static str = GUID;
    const STATE_MAGIC: [u8; 8] = *b"AMCROViv";
    const VARIABLES_SUMMARY: &'static str =
        "its variables are Real, plus the Integer `solver` and the String `parameter_file`";

    type Snapshot = Snapshot;

    fn new() -> Plant {
        Plant::new()
    }

    fn variable(kind: VarType, vr: u32) -> Option<Variable> {
        match kind {
            VarType::Real => RealVar::from_value_reference(vr).map(|var| Variable {
                name: var.name(),
                access: match var {
                    RealVar::Input(_) => Access::Input,
                    RealVar::Output(_) => Access::OutputWithStart,
                    RealVar::Param(p) if p.is_tunable() => Access::TunableParameter,
                    RealVar::Param(_) => Access::FixedParameter,
                },
            }),
            VarType::Integer => IntParam::from_value_reference(vr).map(|p| Variable {
                name: p.name(),
                access: if p.is_tunable() {
                    Access::TunableParameter
                } else {
                    Access::FixedParameter
                },
            }),
            VarType::String => StrParam::from_value_reference(vr).map(|p| Variable {
                name: p.name(),
                access: Access::FixedParameter,
            }),
        }
    }

    fn get_real(&self, vr: u32) -> f64 {
        RealVar::from_value_reference(vr).map_or(0.0, |var| self.get(var))
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<Vec<String>, String> {
        match RealVar::from_value_reference(vr) {
            Some(var) => self.set(var, value).map_err(|e| e.to_string()),
            None => Ok(Vec::new()),
        }
    }

    fn get_integer(&self, vr: u32) -> i32 {
        IntParam::from_value_reference(vr).map_or(0, |p| self.get_int(p))
    }

    fn set_integer(&mut self, vr: u32, value: i32) {
        if let Some(p) = IntParam::from_value_reference(vr) {
            self.set_int(p, value);
        }
    }

    fn get_string(&self, vr: u32) -> String {
        match StrParam::from_value_reference(vr) {
            Some(StrParam::parameter_file) => self.parameter_file().to_string(),
            None => String::new(),
        }
    }

    fn set_string(&mut self, vr: u32, value: &str) {
        if let Some(StrParam::parameter_file) = StrParam::from_value_reference(vr) {
            self.set_parameter_file(value);
        }
    }

    fn time(&self) -> f64 {
        Plant::time(self)
    }

    fn setup_experiment(&mut self, start: f64, tolerance: Option<f64>) {
        self.set_time(start);
        self.set_tolerance(tolerance.unwrap_or(DEFAULT_TOLERANCE));
    }

    fn initialize(&mut self, resources: Option<&Path>) -> Result<Vec<String>, String> {
        Plant::initialize(self, resources)
    }

    fn step(&mut self, from: f64, dt: f64) -> Result<(), StepFailure> {
        Plant::step(self, from, dt).map_err(|e| step_failure(self, e, from, dt))
    }

    fn snapshot(&self) -> Snapshot {
        Plant::snapshot(self)
    }

    fn restore(&mut self, snapshot: &Snapshot, initialized: bool) -> Result<(), String> {
        Plant::restore(self, snapshot, initialized).map_err(|e| e.to_string())
    }

    /// The number of values (`u32` LE) and the values (`f64` LE) in
    /// [`Snapshot::to_values`] order.
    fn encode(snapshot: &Snapshot, out: &mut Vec<u8>) {
        out.extend_from_slice(&(SNAPSHOT_VALUES as u32).to_le_bytes());
        for v in snapshot.to_values() {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }

    fn encoded_len(_: &Snapshot) -> usize {
        4 + 8 * SNAPSHOT_VALUES
    }

    fn decode(bytes: &[u8]) -> Result<Snapshot, String> {
        if bytes.len() != 4 + 8 * SNAPSHOT_VALUES {
            return Err(format!(
                "the serialized state has a body of {} bytes, expected {}",
                bytes.len(),
                4 + 8 * SNAPSHOT_VALUES
            ));
        }
        if bytes.get(..4) != Some((SNAPSHOT_VALUES as u32).to_le_bytes().as_slice()) {
            return Err("the serialized state has the wrong number of values".to_string());
        }
        let mut values = [0.0; SNAPSHOT_VALUES];
        for (v, chunk) in values
            .iter_mut()
            .zip(bytes.get(4..).unwrap_or(&[]).chunks_exact(8))
        {
            let b: [u8; 8] = chunk
                .try_into()
                .map_err(|_| "the serialized state is truncated".to_string())?;
            *v = f64::from_le_bytes(b);
        }
        if values.iter().any(|v| !v.is_finite()) {
            return Err("the serialized state holds a non-finite value".to_string());
        }
        Ok(Snapshot::from_values(&values))
    }
}

/// The importer's view of a step the plant could not make.
fn step_failure(plant: &Plant, error: StepError, from: f64, step: f64) -> StepFailure {
    match error {
        StepError::Substeps(SubstepError::TooMany { needed }) => StepFailure::Refused(format!(
            "a step of {step} s with h_max = {} s needs {needed} substeps, more than the limit of {MAX_SUBSTEPS}; take shorter communication steps or raise h_max",
            plant.parameters().h_max
        )),
        StepError::Substeps(SubstepError::NotPositive) => StepFailure::Refused(format!(
            "h_max = {} must be positive",
            plant.parameters().h_max
        )),
        StepError::ToleranceNotMet => StepFailure::Refused(format!(
            "the adaptive solver (solver = 2) cannot meet its tolerance {} over the step of {step} s (its error control kept rejecting until the step fell below 1e-12 of it or {MAX_SUBSTEPS} attempts were used: stiff parameters or a tolerance below round-off); the state before the step is kept; loosen the tolerance, lower h_max or use solver = 1",
            plant.tolerance()
        )),
        StepError::NonFinite { after } => StepFailure::Failed(format!(
            "the state became non-finite {after} s into the step from t = {from} (check the parameters); the state before the step is kept"
        )),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::variables::LOG_CATEGORIES;

    fn sample() -> Snapshot {
        let mut plant = Plant::new();
        plant.initialize(None).unwrap();
        let t = plant.time();
        Plant::step(&mut plant, t, 0.37).unwrap();
        plant.snapshot()
    }

    #[test]
    fn the_model_description_declares_the_layers_log_categories() {
        assert_eq!(LOG_CATEGORIES, fmi_export::LOG_CATEGORIES);
    }

    #[test]
    fn encoding_round_trip_is_exact() {
        let s = sample();
        let mut bytes = Vec::new();
        <Plant as Model>::encode(&s, &mut bytes);
        assert_eq!(bytes.len(), 4 + 8 * SNAPSHOT_VALUES);
        assert_eq!(<Plant as Model>::encoded_len(&s), bytes.len());
        assert_eq!(<Plant as Model>::decode(&bytes).unwrap(), s);
    }

    #[test]
    fn malformed_encodings_are_refused() {
        let mut bytes = Vec::new();
        <Plant as Model>::encode(&sample(), &mut bytes);
        for n in 0..bytes.len() {
            assert!(<Plant as Model>::decode(&bytes[..n]).is_err(), "length {n}");
        }
        let mut bad = bytes.clone();
        bad[0] ^= 1;
        assert!(<Plant as Model>::decode(&bad).is_err());
        let mut nan = bytes;
        nan[4..12].copy_from_slice(&f64::NAN.to_le_bytes());
        assert!(<Plant as Model>::decode(&nan).is_err());
    }
}

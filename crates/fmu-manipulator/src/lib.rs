//! The manipulator FMU's shared library: exactly one model, so that the binary refuses the GUID /
//! instantiation token of any other FMU. Everything else lives in `prrr-model-manipulator` (the model)
//! and `prrr-fmi-export` (the ABI).

prrr_fmi_export::export_fmu!(&[prrr_model_manipulator::ENTRY]);

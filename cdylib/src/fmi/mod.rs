//! The FMI 2.0 co-simulation interface of the plate: the 34 common and co-simulation functions
//! (`fmi2GetTypesPlatform` .. `fmi2GetStringStatus`, unprefixed, as a shared-library FMU exports
//! them), and the model description and resources that `towsteer export-fmu` packs next to this
//! library in the `.fmu` archive.
//!
//! An instance wraps one [`TsModel`](crate::TsModel) (the same model, exact zero-order-hold
//! time response and stability analysis as the `ts_*` API). It follows the FMI 2.0
//! co-simulation state machine:
//!
//! ```text
//! fmi2Instantiate -> instantiated --fmi2EnterInitializationMode--> initialisation mode
//!   --fmi2ExitInitializationMode--> step mode (fmi2DoStep) --fmi2Terminate--> terminated
//! any fmi2Error -> error;  fmi2Reset -> instantiated;  fmi2SetFMUstate -> the saved state
//! ```
//!
//! The parameters (design, air density, initial tip deflection) are `fixed`: they are set
//! before fmi2ExitInitializationMode, which builds the model and puts the plate at rest in the
//! static shape of a tip point load with the given tip deflection. The inputs (airspeed, gust
//! velocity) are held over each communication step, and the step is the exact discretisation
//! of the linear system over that step; a new airspeed or step size is discretised anew.
//!
//! Every export runs inside a panic boundary. A failure returns fmi2Error, logs its reason
//! through the host's `fmi2CallbackFunctions.logger` (category `logStatusError`, always, as
//! the "%s" format with the message as its one argument) and puts the instance in the error
//! state, from which fmi2Reset or fmi2SetFMUstate recover. The functions this FMU does not
//! provide (directional and input/output derivatives, asynchronous steps) return fmi2Error and
//! log why, without changing the state.
//!
//! When the first instability of the design is in a mode not converged in M, the calculated
//! parameter `unconverged_modes_unstable_below` is its speed (0 otherwise; `flutter_speed`
//! still reports the model's speed at M), and the first read of a stability variable logs the
//! warning with status fmi2Warning, category `logStatusWarning`, when logging is on (the
//! `loggingOn` of fmi2Instantiate, or fmi2SetDebugLogging for that category); the call itself
//! returns fmi2OK.
//!
//! The GUID of an FMU is a hash of its `resources/model.json` (the design and settings) and
//! of this library's version, so fmi2Instantiate rejects a model description, resources or
//! binary that do not belong together.
//!
//! The module by concern: [`types`] (the C types of the FMI 2.0 headers), `instance` (one
//! instance and its state machine), `snapshot` (FMU states: saving, validating, restoring,
//! serialising, and their six exports) and `exports` (the panic boundary and the other
//! exports). What the FMU declares (variables, resources, GUID, `modelDescription.xml`) is the
//! crate `towsteer-fmi`, which `towsteer export-fmu` uses too; its main items are re-exported
//! here.

// The FMI standard names its functions in camel case (fmi2GetReal, ...).
#![allow(non_snake_case)]

mod exports;
mod instance;
mod snapshot;
pub mod types;

pub use exports::*;
pub use snapshot::{
    fmi2DeSerializeFMUstate, fmi2FreeFMUstate, fmi2GetFMUstate, fmi2SerializeFMUstate,
    fmi2SerializedFMUstateSize, fmi2SetFMUstate,
};
pub use towsteer_fmi::{
    guid, model_description, variables, Causality, FmuResources, Variable, EXPORTS, LOG_CATEGORIES,
    MODEL_IDENTIFIER, RESOURCE_FILE, RESOURCE_FORMAT, UNITS,
};
pub use types::*;

#[cfg(test)]
mod tests;

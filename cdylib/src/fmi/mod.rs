//! The FMU interfaces of the plate: FMI 2.0 (44 functions: common, Co-Simulation and Model
//! Exchange, unprefixed as a shared-library FMU exports them) and FMI 3.0 (all 75 functions of
//! `fmi3Functions.h`), and the model description and resources that `towsteer export-fmu`
//! packs next to this library in the `.fmu` archive.
//!
//! Every interface is a thin layer over one instance (`instance::Instance`): one
//! [`TsModel`](crate::TsModel) (the same model, exact zero-order-hold time response and
//! stability analysis as the `ts_*` API), one set of variables (`towsteer_fmi::variables`), their
//! values (`values`), FMU states (`snapshot`) and one state machine (`instance::Mode`):
//!
//! ```text
//! Instantiate -> instantiated --EnterInitializationMode--> initialisation mode
//!   --ExitInitializationMode--> Co-Simulation: step mode (DoStep)
//!                               Model Exchange: event mode <-> continuous-time mode
//!   --Terminate--> terminated
//! any error -> error (FMI 3.0: terminated after an error);  Reset -> instantiated;
//! SetFMUstate -> the saved state
//! ```
//!
//! - Co-Simulation (`exports`, `fmi3`): the inputs (airspeed, gust velocity) are held over each
//!   communication step, and the step is the exact discretisation of the linear system over
//!   that step; a new airspeed or step size is discretised anew.
//! - Model Exchange (`me`, `fmi2_me`, `fmi3`): the continuous states are the generalised
//!   coordinates and velocities x = [q; q'] of the Ritz basis, their derivatives those of the
//!   exact linear system (`linear`), with nominal values; no events. Directional derivatives
//!   (`derivatives`) come from the same system, exactly.
//!
//! The parameters (design, air density, initial tip deflection) are `fixed`: they are set
//! before the end of the initialisation, which builds the model and puts the plate at rest in
//! the static shape of a tip point load with the given tip deflection.
//!
//! Every export runs inside a panic boundary. A failure returns an error status (fmi2Error,
//! fmi3Error), logs its reason through the host's logger (category `logStatusError`, always;
//! FMI 2.0: the "%s" format with the message as its one argument) and puts the instance in the
//! error state, from which Reset or SetFMUstate recover. The functions this FMU does not provide
//! return the error status and log why, without changing the state.
//!
//! When the first instability of the design is in a mode not converged in M, the calculated
//! parameter `unconverged_modes_unstable_below` is its speed (0 otherwise; `flutter_speed`
//! still reports the model's speed at M), and the first read of a stability variable logs the
//! warning with status Warning, category `logStatusWarning`, when logging is on (the
//! `loggingOn` of the instantiation, or SetDebugLogging for that category); the call itself
//! returns OK.
//!
//! The GUID (FMI 3.0: instantiation token) of an FMU is a hash of its `resources/model.json`
//! (the design, settings and interfaces) and of this library's version, so instantiation
//! rejects a model description, resources or binary that do not belong together, and an
//! interface the FMU was not exported for.
//!
//! The module by concern: [`types`] (the C types of the FMI headers), `instance` (one instance
//! and its state machine), `values` (reading and setting the variables), `linear` (the linear
//! system in the generalised coordinates), `me` (Model Exchange), `derivatives` (directional
//! derivatives), `snapshot` (FMU states), `exports` and `fmi2_me` (the FMI 2.0 functions) and
//! [`fmi3`] (the FMI 3.0 functions). What the FMU declares (variables, resources, GUID,
//! `modelDescription.xml`) is the crate `towsteer-fmi`, which `towsteer export-fmu` uses too;
//! its main items are re-exported here.

// The FMI standard names its functions in camel case (fmi2GetReal, ...).
#![allow(non_snake_case)]

mod derivatives;
mod exports;
mod fmi2_me;
pub mod fmi3;
mod instance;
pub(crate) mod linear;
mod me;
mod snapshot;
pub mod types;
mod values;

pub use exports::*;
pub use fmi2_me::*;
pub use snapshot::{
    fmi2DeSerializeFMUstate, fmi2FreeFMUstate, fmi2GetFMUstate, fmi2SerializeFMUstate,
    fmi2SerializedFMUstateSize, fmi2SetFMUstate,
};
pub use towsteer_fmi::{
    guid, model_description, variables, Causality, FmiVersion, FmuResources, Interfaces, Variable,
    FMI2_EXPORTS, FMI3_EXPORTS, LOG_CATEGORIES, MODEL_IDENTIFIER, RESOURCE_FILE, RESOURCE_FORMAT,
    UNITS,
};
pub use types::*;

#[cfg(test)]
mod tests;

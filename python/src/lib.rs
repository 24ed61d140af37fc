//! The extension module `towsteer._towsteer` of the Python package `towsteer` (python/towsteer):
//! a thin shell over the library, with no model logic of its own. Types are converted once at
//! the boundary (settings and reports through their JSON form, arrays through NumPy), long
//! computations release the GIL, and every error of the library is a Python exception
//! (ValueError or TypeError for bad input, naming the parameter, the value and the accepted
//! range; `towsteer.NumericalError` for a numerical failure).

mod convert;
mod design;
mod gradients;
mod plate;
mod report;
mod settings;
mod strategies;
mod studies;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _towsteer(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<settings::PySettings>()?;
    m.add_class::<design::PyDesign>()?;
    m.add_class::<plate::PyPlate>()?;
    m.add_class::<report::PyReport>()?;
    m.add_function(wrap_pyfunction!(settings::_settings_from_dict, m)?)?;
    m.add("NumericalError", py.get_type::<convert::NumericalError>())?;
    m.add("InfeasibleError", py.get_type::<convert::InfeasibleError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("OUTPUTS", towsteer_core::sensitivity::OUTPUTS.to_vec())?;
    m.add("TRUST_RADIUS", towsteer_core::sensitivity::TRUST_RADIUS)?;
    m.add(
        "MARGIN_DAMPING_RATIOS",
        towsteer_core::stability::MARGIN_DAMPING_RATIOS.to_vec(),
    )?;
    Ok(())
}

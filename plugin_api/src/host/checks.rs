//! The checks of what a strategy returns, made on this side of every plugin boundary: buffer
//! sizes, coordinates in [0, 1), finite objective values.

use super::strategy_error;
use crate::{PluginError, Sense};

/// `out` holds `n * dims` coordinates.
pub(crate) fn check_sample_buffer(
    name: &str,
    n: usize,
    dims: usize,
    len: usize,
) -> Result<(), PluginError> {
    if n.checked_mul(dims) != Some(len) {
        return Err(strategy_error(
            name,
            format!("output buffer holds {len} values, expected n * dims = {n} * {dims}"),
        ));
    }
    Ok(())
}

/// Every coordinate a sampler returned lies in [0, 1) (NaN, the fill of unwritten entries,
/// does not).
pub(crate) fn check_coordinates(name: &str, out: &[f64], dims: usize) -> Result<(), PluginError> {
    if let Some(k) = out.iter().position(|x| !(0.0..1.0).contains(x)) {
        let what = if out[k].is_nan() {
            "NaN (unwritten or not a number)".to_string()
        } else {
            out[k].to_string()
        };
        return Err(strategy_error(
            name,
            format!(
                "returned coordinate {what} (point {}, dimension {}) outside [0, 1)",
                k / dims.max(1),
                k % dims.max(1)
            ),
        ));
    }
    Ok(())
}

/// `out` holds one entry per declared value.
pub(crate) fn check_value_buffer(
    name: &str,
    declared: usize,
    len: usize,
) -> Result<(), PluginError> {
    if len != declared {
        return Err(strategy_error(
            name,
            format!("output buffer holds {len} values, expected {declared}"),
        ));
    }
    Ok(())
}

/// Every value an objective returned is finite (NaN, the fill of unwritten entries, is not).
pub(crate) fn check_values(
    name: &str,
    out: &[f64],
    values: &[(String, Sense)],
) -> Result<(), PluginError> {
    if let Some(k) = out.iter().position(|v| !v.is_finite()) {
        let what = if out[k].is_nan() {
            "NaN (unwritten or not a number)".to_string()
        } else {
            out[k].to_string()
        };
        return Err(strategy_error(
            name,
            format!(
                "returned {what} for value '{}', expected a finite number",
                values[k].0
            ),
        ));
    }
    Ok(())
}

//! The strategies a library loaded in process makes: an [`Instance`] of a strategy table, and
//! the [`PluginSampler`] and [`PluginObjective`] that call it and check what it returns.

use std::ffi::{c_char, c_void, CStr, CString};

use super::checks::{check_coordinates, check_sample_buffer, check_value_buffer, check_values};
use super::library::{table_string, LibraryStrategy};
use super::{strategy_error, TSP_MAX_OBJECTIVE_VALUES};
use crate::abi::{TspKeyValue, TSP_ERROR_BUFFER_SIZE, TSP_MAXIMISE, TSP_MINIMISE, TSP_OK};
use crate::{Objective, PluginError, Sampler, Sense, StabilitySample};

/// The message a table function left in `buf`.
fn buffer_message(buf: &[u8], status: i32) -> String {
    let text = CStr::from_bytes_until_nul(buf)
        .map(|c| c.to_string_lossy().into_owned())
        .unwrap_or_else(|_| String::from_utf8_lossy(buf).into_owned());
    if text.trim().is_empty() {
        format!("failed with status {status} and no message")
    } else {
        text
    }
}

/// A strategy instance made by a library; destroyed (and the library released) on drop.
pub(super) struct Instance {
    strategy: LibraryStrategy,
    name: String,
    ptr: *mut c_void,
}

// SAFETY: the ABI requires instances to be usable from any thread, concurrently for the
// non-mutating calls the host makes through `&self`.
unsafe impl Send for Instance {}
// SAFETY: as for Send.
unsafe impl Sync for Instance {}

impl Instance {
    pub(super) fn create(
        strategy: LibraryStrategy,
        name: &str,
        params: &[(String, String)],
    ) -> Result<Self, PluginError> {
        let texts: Vec<(CString, CString)> = params
            .iter()
            .map(|(k, v)| {
                let c = |s: &str| {
                    CString::new(s).map_err(|_| {
                        strategy_error(name, format!("parameter {k}: value contains a NUL byte"))
                    })
                };
                Ok((c(k)?, c(v)?))
            })
            .collect::<Result<_, PluginError>>()?;
        let kv: Vec<TspKeyValue> = texts
            .iter()
            .map(|(k, v)| TspKeyValue {
                key: k.as_ptr(),
                value: v.as_ptr(),
            })
            .collect();
        let mut err = vec![0u8; TSP_ERROR_BUFFER_SIZE];
        let create = strategy
            .table
            .create
            .ok_or_else(|| strategy_error(name, "create is NULL"))?;
        // SAFETY: the arguments follow TspCreateFn's contract; checked non-NULL at load.
        let ptr = unsafe {
            create(
                strategy.table.user_data,
                kv.as_ptr(),
                kv.len(),
                err.as_mut_ptr().cast(),
                err.len(),
            )
        };
        if ptr.is_null() {
            return Err(strategy_error(name, buffer_message(&err, -1)));
        }
        Ok(Self {
            strategy,
            name: name.to_string(),
            ptr,
        })
    }

    /// Runs a table function that reports into an error buffer.
    fn call(&self, f: impl FnOnce(*mut c_char, usize) -> i32) -> Result<(), PluginError> {
        let mut err = vec![0u8; TSP_ERROR_BUFFER_SIZE];
        let status = f(err.as_mut_ptr().cast(), err.len());
        if status == TSP_OK {
            Ok(())
        } else {
            Err(strategy_error(&self.name, buffer_message(&err, status)))
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if let Some(destroy) = self.strategy.table.destroy {
            // SAFETY: ptr was made by this table's create and is destroyed once.
            unsafe { destroy(self.ptr) };
        }
    }
}

/// A sampler from a plugin library. Its output is checked: every coordinate must lie in
/// [0, 1).
pub struct PluginSampler {
    pub(super) instance: Instance,
}

impl std::fmt::Debug for PluginSampler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PluginSampler")
            .field("name", &self.instance.name)
            .finish()
    }
}

impl Sampler for PluginSampler {
    fn sample(&self, n: usize, dims: usize, seed: u64, out: &mut [f64]) -> Result<(), PluginError> {
        let name = &self.instance.name;
        check_sample_buffer(name, n, dims, out.len())?;
        let Some(sample) = self.instance.strategy.table.sample else {
            return Err(strategy_error(name, "sample is NULL"));
        };
        // A coordinate the plugin does not write stays NaN and fails the range check below.
        out.fill(f64::NAN);
        self.instance.call(|err, len| {
            // SAFETY: out holds n * dims doubles; the instance is live.
            unsafe { sample(self.instance.ptr, n, dims, seed, out.as_mut_ptr(), err, len) }
        })?;
        check_coordinates(name, out, dims)
    }
}

/// An objective from a plugin library. Its value names and senses are read once, when it is
/// made.
pub struct PluginObjective {
    instance: Instance,
    values: Vec<(String, Sense)>,
}

impl std::fmt::Debug for PluginObjective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PluginObjective")
            .field("name", &self.instance.name)
            .field("values", &self.values)
            .finish()
    }
}

impl PluginObjective {
    pub(super) fn new(instance: Instance) -> Result<Self, PluginError> {
        let name = instance.name.clone();
        let t = instance.strategy.table;
        let (Some(count), Some(vname), Some(vsense)) = (t.value_count, t.value_name, t.value_sense)
        else {
            return Err(strategy_error(&name, "value functions are NULL"));
        };
        // SAFETY: the instance is live.
        let n = unsafe { count(instance.ptr) };
        if n == 0 {
            return Err(strategy_error(&name, "declares no objective values"));
        }
        if n > TSP_MAX_OBJECTIVE_VALUES {
            return Err(strategy_error(
                &name,
                format!(
                    "declares {n} objective values, more than the {TSP_MAX_OBJECTIVE_VALUES} allowed"
                ),
            ));
        }
        let mut values = Vec::with_capacity(n);
        for i in 0..n {
            // SAFETY: the instance is live; names are NUL-terminated or NULL.
            let (vn, vs) = unsafe {
                (
                    table_string(vname(instance.ptr, i)),
                    vsense(instance.ptr, i),
                )
            };
            let vn = vn.ok_or_else(|| {
                strategy_error(&name, format!("value {i}: name is NULL or not UTF-8"))
            })?;
            let sense = match vs {
                TSP_MAXIMISE => Sense::Maximise,
                TSP_MINIMISE => Sense::Minimise,
                other => {
                    return Err(strategy_error(
                        &name,
                        format!("value '{vn}': sense {other}, expected {TSP_MAXIMISE} (maximise) or {TSP_MINIMISE} (minimise)"),
                    ))
                }
            };
            values.push((vn, sense));
        }
        Ok(Self { instance, values })
    }
}

impl Objective for PluginObjective {
    fn values(&self) -> Vec<(String, Sense)> {
        self.values.clone()
    }

    fn evaluate(
        &self,
        nominal: &StabilitySample,
        samples: &[StabilitySample],
        out: &mut [f64],
    ) -> Result<(), PluginError> {
        check_value_buffer(&self.instance.name, self.values.len(), out.len())?;
        let Some(evaluate) = self.instance.strategy.table.evaluate else {
            return Err(strategy_error(&self.instance.name, "evaluate is NULL"));
        };
        // A value the plugin does not write stays NaN and is refused below.
        out.fill(f64::NAN);
        self.instance.call(|err, len| {
            // SAFETY: the pointers are valid for the lengths passed; the instance is live.
            unsafe {
                evaluate(
                    self.instance.ptr,
                    nominal,
                    samples.as_ptr(),
                    samples.len(),
                    out.as_mut_ptr(),
                    out.len(),
                    err,
                    len,
                )
            }
        })?;
        check_values(&self.instance.name, out, &self.values)
    }
}

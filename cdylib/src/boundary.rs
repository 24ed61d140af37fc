//! Errors and the panic boundary of the `ts_*` exports: a [`Failure`] is a status code and a
//! message, kept per thread for `ts_last_error_message`; and the checks of the pointers and
//! values a caller passes.

use std::cell::RefCell;
use std::ffi::{c_char, c_int, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::{TsModel, TsStatus};

pub(crate) struct Failure {
    pub(crate) status: TsStatus,
    pub(crate) message: String,
}

impl Failure {
    pub(crate) fn new(status: TsStatus, message: impl Into<String>) -> Self {
        Self {
            status,
            message: message.into(),
        }
    }
    pub(crate) fn invalid(message: impl Into<String>) -> Self {
        Self::new(TsStatus::TS_ERR_INVALID_VALUE, message)
    }
}

impl From<towsteer_core::Error> for Failure {
    fn from(e: towsteer_core::Error) -> Self {
        let status = match e {
            towsteer_core::Error::Numerical(_) => TsStatus::TS_ERR_NUMERICAL,
            _ => TsStatus::TS_ERR_INVALID_VALUE,
        };
        Self::new(status, e.to_string())
    }
}

thread_local! {
    pub(crate) static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

pub(crate) fn set_last_error(func: &str, message: &str) {
    let text = format!("{func}: {message}").replace('\0', " ");
    let c = CString::new(text).unwrap_or_default();
    let _ = LAST_ERROR.try_with(|e| {
        if let Ok(mut slot) = e.try_borrow_mut() {
            *slot = c;
        }
    });
}

pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// Runs `f` inside the panic boundary; returns its value, or `fallback` after recording the
/// error.
pub(crate) fn boundary<T>(
    func: &str,
    fallback: T,
    f: impl FnOnce() -> Result<T, Failure>,
) -> (T, c_int) {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => (v, TsStatus::TS_OK as c_int),
        Ok(Err(e)) => {
            set_last_error(func, &e.message);
            (fallback, e.status as c_int)
        }
        Err(payload) => {
            set_last_error(
                func,
                &format!("internal error (panic): {}", panic_message(&*payload)),
            );
            (fallback, TsStatus::TS_ERR_PANIC as c_int)
        }
    }
}

pub(crate) fn status(func: &str, f: impl FnOnce() -> Result<(), Failure>) -> c_int {
    boundary(func, (), f).1
}

pub(crate) fn null(what: &str) -> Failure {
    Failure::new(
        TsStatus::TS_ERR_NULL_POINTER,
        format!("{what} must not be NULL"),
    )
}

/// # Safety
/// `p` is NULL or a pointer from [`ts_model_new`] not yet freed.
pub(crate) unsafe fn model_ref<'a>(p: *const TsModel) -> Result<&'a TsModel, Failure> {
    p.as_ref().ok_or_else(|| null("model"))
}

/// # Safety
/// As [`model_ref`], with no other reference to the model alive.
pub(crate) unsafe fn model_mut<'a>(p: *mut TsModel) -> Result<&'a mut TsModel, Failure> {
    p.as_mut().ok_or_else(|| null("model"))
}

/// # Safety
/// `p` is NULL or a NUL-terminated string.
pub(crate) unsafe fn name_str<'a>(p: *const c_char) -> Result<&'a str, Failure> {
    if p.is_null() {
        return Err(null("name"));
    }
    CStr::from_ptr(p)
        .to_str()
        .map_err(|_| Failure::new(TsStatus::TS_ERR_UNKNOWN_NAME, "name is not valid UTF-8"))
}

/// # Safety
/// `out` is NULL or valid for `len` writes of f64.
pub(crate) unsafe fn out_slice<'a>(
    out: *mut f64,
    len: usize,
    need: usize,
) -> Result<&'a mut [f64], Failure> {
    if out.is_null() {
        return Err(null("out"));
    }
    if len < need {
        return Err(Failure::new(
            TsStatus::TS_ERR_BUFFER_TOO_SMALL,
            format!("out holds {len} doubles but {need} are needed"),
        ));
    }
    Ok(std::slice::from_raw_parts_mut(out, need))
}

pub(crate) fn finite(name: &str, v: f64) -> Result<f64, Failure> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Failure::invalid(format!(
            "{name} must be a finite number, got {v}"
        )))
    }
}

pub(crate) fn non_negative(name: &str, v: f64) -> Result<f64, Failure> {
    finite(name, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(Failure::invalid(format!(
            "{name} must be zero or positive, got {v}"
        )))
    }
}

pub(crate) fn count(name: &str, v: f64) -> Result<usize, Failure> {
    finite(name, v)?;
    if v.fract() != 0.0 || !(0.0..=1e6).contains(&v) {
        return Err(Failure::invalid(format!(
            "{name} must be a whole number in [0, 1000000], got {v}"
        )));
    }
    Ok(v as usize)
}

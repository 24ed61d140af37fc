//! FMU states: what a state saves ([`Snapshot`]), how a saved state is checked and restored,
//! its serialised form (versioned, with a digest), and the six exports that handle states.

use std::ffi::{c_char, c_void};

use towsteer_core::Design;

use super::exports::{guarded, in_slice, out_slice};
use super::instance::{checked, fail, Failure, Instance, Kind, Mode, Params};
use super::types::*;
use towsteer_fmi::*;

/// Everything an FMU state saves: enough to continue bit for bit.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Snapshot {
    pub(super) mode: Mode,
    pub(super) time: f64,
    pub(super) start_time: f64,
    pub(super) stop_time: Option<f64>,
    pub(super) airspeed: f64,
    pub(super) gust: f64,
    pub(super) params: Params,
    /// Whether it is the state of a Model Exchange instance.
    pub(super) model_exchange: bool,
    /// The model state: in Co-Simulation the balanced modal coordinates of the model built
    /// from `params`, in Model Exchange the continuous state [q; q'] the host set.
    pub(super) z: Vec<f64>,
}

impl Instance {
    pub(super) fn snapshot(&self) -> Snapshot {
        Snapshot {
            mode: self.mode,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            airspeed: self.model.airspeed,
            gust: self.model.gust_velocity,
            params: self.params.clone(),
            model_exchange: self.kind == Kind::ModelExchange,
            z: match self.kind {
                Kind::CoSimulation => self.model.z.clone(),
                Kind::ModelExchange => self.x.clone(),
            },
        }
    }

    /// Checks a saved state against this FMU before anything is restored: the mode, the times,
    /// every parameter and input within the range the model description declares, the ply
    /// count and the state length of this FMU, and a finite state.
    pub(super) fn check_snapshot(&self, s: &Snapshot) -> Result<(), Failure> {
        let bad = |what: String| fail(format!("the FMU state cannot be restored: {what}"));
        if s.mode == Mode::Error {
            return Err(bad(format!(
                "it was saved in the error state (recover with {}Reset instead)",
                self.prefix()
            )));
        }
        if s.model_exchange != (self.kind == Kind::ModelExchange) {
            return Err(bad(format!(
                "it is the state of a {} instance, this one is {}",
                if s.model_exchange {
                    "Model Exchange"
                } else {
                    "Co-Simulation"
                },
                if s.model_exchange {
                    "Co-Simulation"
                } else {
                    "Model Exchange"
                }
            )));
        }
        let me_modes = [Mode::Event, Mode::ContinuousTime];
        let cs_modes = [Mode::Step];
        let foreign = if s.model_exchange {
            &cs_modes[..]
        } else {
            &me_modes[..]
        };
        if foreign.contains(&s.mode) {
            return Err(bad(format!(
                "its state {} is not one of this interface",
                s.mode.name()
            )));
        }
        if !(s.start_time.is_finite() && s.time.is_finite() && s.time >= s.start_time) {
            return Err(bad(format!(
                "time {} and start time {} must be finite with time >= start time",
                s.time, s.start_time
            )));
        }
        if let Some(stop) = s.stop_time {
            if stop.is_nan() || stop < s.start_time || s.time > stop + 1e-9 * stop.abs().max(1.0) {
                return Err(bad(format!(
                    "stop time {stop} must not be before the start time {} or the time {}",
                    s.start_time, s.time
                )));
            }
        }
        let plies = self.resources.design.layup.len();
        if s.params.design.layup.len() != plies {
            return Err(bad(format!(
                "it has {} plies but this FMU has {plies}",
                s.params.design.layup.len()
            )));
        }
        if s.params.design.ply_tow.is_some() {
            return Err(bad(
                "it has per-ply tow angles, which this FMU does not".into()
            ));
        }
        let p = &s.params;
        let mut values = vec![
            (VR_T0, p.design.t0),
            (VR_T1, p.design.t1),
            (VR_AIR_DENSITY, p.air_density),
            (VR_W0, p.initial_tip_deflection),
            (VR_AIRSPEED, s.airspeed),
        ];
        // An FMU of the unsteady model has no gust input: its states hold a gust of 0.
        if self.resources.aero() == towsteer_core::Aerodynamics::QuasiSteady {
            values.push((VR_GUST, s.gust));
        } else if s.gust != 0.0 {
            return Err(bad(format!(
                "it has the gust velocity {} but this FMU (unsteady model) has no gust input",
                s.gust
            )));
        }
        values.extend((0..).zip(&p.design.layup).map(|(k, a)| (VR_PLY0 + k, *a)));
        for (vr, value) in values {
            checked(self.variable(vr)?, value).map_err(|e| bad(e.message))?;
        }
        let n = self
            .resources
            .aero()
            .state_dim(self.resources.settings.dofs());
        if s.z.len() != n {
            return Err(bad(format!(
                "it has {} state entries but the model has {n}",
                s.z.len()
            )));
        }
        if let Some(v) = s.z.iter().find(|v| !v.is_finite()) {
            return Err(bad(format!("its state has the non-finite entry {v}")));
        }
        Ok(())
    }

    pub(super) fn restore(&mut self, s: &Snapshot) -> Result<(), Failure> {
        self.check_snapshot(s)?;
        self.params = s.params.clone();
        // Build the model of the saved parameters, without the initialisation-mode reset.
        self.mode = Mode::Terminated;
        self.prepare()?;
        match self.kind {
            Kind::CoSimulation => self.model.z.copy_from_slice(&s.z),
            Kind::ModelExchange => self.x.clone_from(&s.z),
        }
        self.model.airspeed = s.airspeed;
        self.model.gust_velocity = s.gust;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.mode = s.mode;
        Ok(())
    }
}

/// The first 8 bytes of a serialised state.
const STATE_MAGIC: &[u8; 8] = b"TSFMUSTE";

/// The version of the serialised layout (1: the unversioned layout of towsteer 0.1.0 before
/// issue 18, with magic "TSFMUST1", no stop time and no digest, is not read).
const STATE_VERSION: u64 = 2;

/// 64-bit FNV-1a of `bytes`: the digest of a serialised state. It detects corruption (any
/// single-byte change, truncation, splicing by mistake), not deliberate forgery.
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl Snapshot {
    /// Little-endian 8-byte words: magic, version, mode, stop time defined (0 or 1), then time,
    /// start time, stop time, airspeed, gust, T0, T1, air density, initial tip deflection, the
    /// ply count and angles, the state length and entries, and last the FNV-1a digest of all
    /// the bytes before it.
    pub(super) fn serialise(&self) -> Vec<u8> {
        let mut b = STATE_MAGIC.to_vec();
        b.extend_from_slice(&STATE_VERSION.to_le_bytes());
        // A Model Exchange state adds 8 to the mode's code, so that the layout of a
        // Co-Simulation state is that of before Model Exchange.
        let code = self.mode.code() + if self.model_exchange { 8 } else { 0 };
        b.extend_from_slice(&code.to_le_bytes());
        b.extend_from_slice(&u64::from(self.stop_time.is_some()).to_le_bytes());
        let p = &self.params;
        for v in [
            self.time,
            self.start_time,
            self.stop_time.unwrap_or(0.0),
            self.airspeed,
            self.gust,
            p.design.t0,
            p.design.t1,
            p.air_density,
            p.initial_tip_deflection,
        ] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        for list in [&p.design.layup, &self.z] {
            b.extend_from_slice(&(list.len() as u64).to_le_bytes());
            for v in list.iter() {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        let digest = fnv1a64(&b);
        b.extend_from_slice(&digest.to_le_bytes());
        b
    }

    /// The state of `bytes`, checked for its form (magic, version, digest, lengths); the
    /// values are checked against the FMU by [`Instance::check_snapshot`].
    pub(super) fn deserialise(bytes: &[u8]) -> Result<Self, Failure> {
        let bad = |what: String| fail(format!("not a serialised towsteer FMU state: {what}"));
        let body = bytes
            .strip_prefix(STATE_MAGIC.as_slice())
            .ok_or_else(|| bad("wrong header (expected \"TSFMUSTE\")".into()))?;
        let (body, digest) = body
            .split_last_chunk::<8>()
            .ok_or_else(|| bad(format!("truncated ({} bytes)", bytes.len())))?;
        let expected = fnv1a64(&bytes[..bytes.len() - 8]);
        if u64::from_le_bytes(*digest) != expected {
            return Err(bad(format!(
                "the digest {:016x} does not match the content ({expected:016x}): the state \
                 is corrupted",
                u64::from_le_bytes(*digest)
            )));
        }
        let mut rest = body;
        let mut word = || -> Result<[u8; 8], Failure> {
            let (w, r) = rest
                .split_first_chunk::<8>()
                .ok_or_else(|| bad("truncated".into()))?;
            rest = r;
            Ok(*w)
        };
        let version = u64::from_le_bytes(word()?);
        if version != STATE_VERSION {
            return Err(bad(format!(
                "layout version {version}, this FMU reads version {STATE_VERSION}"
            )));
        }
        let code = u64::from_le_bytes(word()?);
        let model_exchange = code >= 8;
        let mode = Mode::from_code(code % 8)
            .filter(|_| code < 16)
            .ok_or_else(|| bad(format!("bad mode {code}")))?;
        let stop_defined = match u64::from_le_bytes(word()?) {
            0 => false,
            1 => true,
            other => return Err(bad(format!("bad stop-time flag {other}"))),
        };
        let mut f = [0.0; 9];
        for v in &mut f {
            *v = f64::from_le_bytes(word()?);
        }
        let mut lists = [Vec::new(), Vec::new()];
        for list in &mut lists {
            let n = u64::from_le_bytes(word()?);
            if n > 100_000 {
                return Err(bad(format!("implausible length {n}")));
            }
            for _ in 0..n {
                list.push(f64::from_le_bytes(word()?));
            }
        }
        if !rest.is_empty() {
            return Err(bad("trailing bytes".into()));
        }
        let [layup, z] = lists;
        Ok(Self {
            mode,
            time: f[0],
            start_time: f[1],
            stop_time: stop_defined.then_some(f[2]),
            airspeed: f[3],
            gust: f[4],
            params: Params {
                design: Design::new(layup, f[5], f[6]),
                air_density: f[7],
                initial_tip_deflection: f[8],
            },
            model_exchange,
            z,
        })
    }
}

/// Saves the instance state into `*slot` (which already holds one, or NULL for a new one).
///
/// # Safety
/// `slot` is NULL or valid for one read and write, `*slot` NULL or a state of this FMU.
pub(super) unsafe fn save(inst: &Instance, slot: *mut *mut c_void) -> Result<(), Failure> {
    let slot = slot.as_mut().ok_or_else(|| fail("FMUstate is NULL"))?;
    let snap = inst.snapshot();
    match (*slot).cast::<Snapshot>().as_mut() {
        Some(existing) => *existing = snap,
        None => *slot = Box::into_raw(Box::new(snap)).cast(),
    }
    Ok(())
}

/// The state behind `state`.
///
/// # Safety
/// `state` is NULL or a live state of this FMU.
pub(super) unsafe fn saved<'a>(state: *mut c_void) -> Result<&'a Snapshot, Failure> {
    state
        .cast::<Snapshot>()
        .as_ref()
        .ok_or_else(|| fail("FMUstate is NULL"))
}

/// Frees `*slot` and sets it to NULL; NULL is a no-op.
///
/// # Safety
/// `slot` is NULL or valid for one read and write, `*slot` NULL or a live state of this FMU.
pub(super) unsafe fn free(slot: *mut *mut c_void) -> Result<(), Failure> {
    let slot = slot.as_mut().ok_or_else(|| fail("FMUstate is NULL"))?;
    if !slot.is_null() {
        drop(Box::from_raw(slot.cast::<Snapshot>()));
        *slot = std::ptr::null_mut();
    }
    Ok(())
}

/// Writes the serialised form of `state` into `out` (exactly `size` bytes).
///
/// # Safety
/// `state` is NULL or a live state; `out` holds `size` bytes.
pub(super) unsafe fn serialise_into(
    state: *mut c_void,
    out: *mut u8,
    size: usize,
) -> Result<(), Failure> {
    let bytes = saved(state)?.serialise();
    if size != bytes.len() {
        return Err(fail(format!(
            "size is {size} but the serialised state has {} bytes",
            bytes.len()
        )));
    }
    out_slice(out, size, "serializedState")?.copy_from_slice(&bytes);
    Ok(())
}

/// A state from its serialised form, checked against `inst`, into `*slot`.
///
/// # Safety
/// `bytes` holds `size` bytes; `slot` is NULL or valid for one read and write, `*slot` NULL or
/// a live state of this FMU.
pub(super) unsafe fn deserialise_into(
    inst: &Instance,
    bytes: *const u8,
    size: usize,
    slot: *mut *mut c_void,
) -> Result<(), Failure> {
    let bytes = in_slice(bytes, size, "serializedState")?;
    let slot = slot.as_mut().ok_or_else(|| fail("FMUstate is NULL"))?;
    let snap = Snapshot::deserialise(bytes)?;
    inst.check_snapshot(&snap)?;
    match (*slot).cast::<Snapshot>().as_mut() {
        Some(existing) => *existing = snap,
        None => *slot = Box::into_raw(Box::new(snap)).cast(),
    }
    Ok(())
}

/// Saves the instance state (into `*state` if it already holds one, else a new one).
///
/// # Safety
/// `c` is an instance; `state` is valid for one read and write, `*state` NULL or a state of
/// this instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    guarded(c, "fmi2GetFMUstate", |inst| {
        save(inst, state)?;
        Ok(FMI2_OK)
    })
}

/// Restores a state saved by fmi2GetFMUstate or fmi2DeSerializeFMUstate.
///
/// # Safety
/// `c` is an instance; `state` is NULL or a state of this FMU not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    guarded(c, "fmi2SetFMUstate", |inst| {
        inst.restore(&saved(state)?.clone())?;
        Ok(FMI2_OK)
    })
}

/// Frees a saved state and sets `*state` to NULL; a NULL `*state` is a no-op.
///
/// # Safety
/// `c` is an instance; `state` is valid for one read and write, `*state` NULL or a state of
/// this FMU not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    guarded(c, "fmi2FreeFMUstate", |_| {
        free(state)?;
        Ok(FMI2_OK)
    })
}

/// The size in bytes of the serialised form of `state`.
///
/// # Safety
/// `c` is an instance; `state` is NULL or a live state; `size` is valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    guarded(c, "fmi2SerializedFMUstateSize", |_| {
        let snap = saved(state)?;
        *size.as_mut().ok_or_else(|| fail("size is NULL"))? = snap.serialise().len();
        Ok(FMI2_OK)
    })
}

/// Writes the serialised form of `state` into `serialized` (exactly `size` bytes, the value of
/// fmi2SerializedFMUstateSize).
///
/// # Safety
/// `c` is an instance; `state` is NULL or a live state; `serialized` holds `size` bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    serialized: *mut c_char,
    size: usize,
) -> Fmi2Status {
    guarded(c, "fmi2SerializeFMUstate", |_| {
        serialise_into(state, serialized.cast(), size)?;
        Ok(FMI2_OK)
    })
}

/// A state from its serialised form (into `*state` if it already holds one, else a new one);
/// free it with fmi2FreeFMUstate.
///
/// # Safety
/// `c` is an instance; `serialized` holds `size` bytes; `state` is valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    serialized: *const c_char,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    guarded(c, "fmi2DeSerializeFMUstate", |inst| {
        deserialise_into(inst, serialized.cast(), size, state)?;
        Ok(FMI2_OK)
    })
}

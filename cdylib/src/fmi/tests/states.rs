//! FMU states through the exports: saved states continue bit for bit, directly and through
//! their serialised form, and restored or deserialised states are validated.

use super::*;

/// The serialised form of `state`, by fmi2SerializedFMUstateSize and fmi2SerializeFMUstate.
fn serialised(c: Fmi2Component, state: Fmi2FmuState) -> Vec<c_char> {
    let mut size = 0;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(c, state, &mut size) },
        FMI2_OK
    );
    let mut bytes = vec![0 as c_char; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size) },
        FMI2_OK
    );
    bytes
}

/// Saves the state of `c`, changes it with `edit`, and returns the status of restoring it
/// directly and of restoring it through its serialised form (the instance is reset to step
/// mode between the two).
fn restore_edited(c: Fmi2Component, edit: impl Fn(&mut Snapshot)) -> (Fmi2Status, Fmi2Status) {
    unsafe {
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), FMI2_OK);
        let good = (*state.cast::<Snapshot>()).clone();
        edit(&mut *state.cast::<Snapshot>());
        let direct = fmi2SetFMUstate(c, state);
        let bytes = serialised(c, state);
        let size = bytes.len();
        // Back to the good state for the second route.
        *state.cast::<Snapshot>() = good;
        assert_eq!(fmi2SetFMUstate(c, state), FMI2_OK);
        let mut restored: Fmi2FmuState = std::ptr::null_mut();
        let mut via_bytes = fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut restored);
        if via_bytes == FMI2_OK {
            via_bytes = fmi2SetFMUstate(c, restored);
            fmi2FreeFMUstate(c, &mut restored);
        }
        // Recover for the next case.
        assert_eq!(fmi2SetFMUstate(c, state), FMI2_OK);
        fmi2FreeFMUstate(c, &mut state);
        (direct, via_bytes)
    }
}

/// Issue 18: restored FMU states were not validated (airspeed -1, NaN gust, mode = Error,
/// time = inf were accepted).
#[test]
fn restored_states_are_validated() {
    let c = stepping(None);
    unsafe { assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), FMI2_OK) };
    type Edit = Box<dyn Fn(&mut Snapshot)>;
    let cases: Vec<(&str, Edit)> = vec![
        ("airspeed -1", Box::new(|s| s.airspeed = -1.0)),
        ("NaN gust", Box::new(|s| s.gust = f64::NAN)),
        ("mode = Error", Box::new(|s| s.mode = Mode::Error)),
        ("time = inf", Box::new(|s| s.time = f64::INFINITY)),
        ("time before the start", Box::new(|s| s.time = -1.0)),
        ("T0 = 500 deg", Box::new(|s| s.params.design.t0 = 500.0)),
        (
            "ply 2 = NaN",
            Box::new(|s| s.params.design.layup[1] = f64::NAN),
        ),
        ("air density 0", Box::new(|s| s.params.air_density = 0.0)),
        ("infinite state", Box::new(|s| s.z[3] = f64::INFINITY)),
        ("short state", Box::new(|s| s.z.truncate(8))),
        ("extra ply", Box::new(|s| s.params.design.layup.push(0.0))),
    ];
    for (what, edit) in cases {
        let (direct, via_bytes) = restore_edited(c, edit);
        assert_eq!(direct, FMI2_ERROR, "fmi2SetFMUstate accepted {what}");
        assert_eq!(
            via_bytes, FMI2_ERROR,
            "fmi2DeSerializeFMUstate accepted {what}"
        );
    }
    // An unedited state still restores, through both routes.
    assert_eq!(restore_edited(c, |_| {}), (FMI2_OK, FMI2_OK));
    unsafe { fmi2FreeInstance(c) };
}

/// Issue 18: 466 of 504 single-byte flips of a serialised state were accepted. Every
/// single-byte change is now rejected (a changed byte always changes the FNV-1a digest:
/// each step of it is a bijection of the 64-bit state).
#[test]
fn every_single_byte_flip_of_a_serialised_state_is_rejected() {
    let c = stepping(None);
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), FMI2_OK);
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), FMI2_OK);
        let bytes = serialised(c, state);
        let size = bytes.len();
        let mut accepted = Vec::new();
        for k in 0..size {
            for flip in [0x01u8, 0x80, 0xff] {
                let mut b = bytes.clone();
                b[k] = (b[k] as u8 ^ flip) as c_char;
                let mut s: Fmi2FmuState = std::ptr::null_mut();
                if fmi2DeSerializeFMUstate(c, b.as_ptr(), size, &mut s) == FMI2_OK {
                    accepted.push((k, flip));
                    fmi2FreeFMUstate(c, &mut s);
                }
                // A rejected state puts the instance in the error state: recover.
                assert_eq!(fmi2SetFMUstate(c, state), FMI2_OK);
            }
        }
        assert!(
            accepted.is_empty(),
            "{} of {} flips accepted: {accepted:?}",
            accepted.len(),
            3 * size
        );
        // The unchanged bytes still deserialise.
        let mut s: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut s),
            FMI2_OK
        );
        assert_eq!(fmi2SetFMUstate(c, s), FMI2_OK);
        fmi2FreeFMUstate(c, &mut s);
        fmi2FreeFMUstate(c, &mut state);
        fmi2FreeInstance(c);
    }
}

/// A saved state restores the instance exactly: the steps after it give the same bits, by
/// fmi2SetFMUstate and by its serialised form; fmi2SerializeFMUstate needs the exact size.
#[test]
fn a_saved_state_continues_bit_for_bit() {
    let c = stepping(None);
    unsafe {
        assert_eq!(fmi2SetReal(c, &VR_AIRSPEED, 1, &28.0), FMI2_OK);
        for k in 0..5 {
            assert_eq!(fmi2DoStep(c, f64::from(k) * 1e-3, 1e-3, 1), FMI2_OK);
        }
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), FMI2_OK);
        let run = |c: Fmi2Component| -> Vec<f64> {
            (5..25)
                .map(|k| {
                    assert_eq!(fmi2DoStep(c, f64::from(k) * 1e-3, 1e-3, 1), FMI2_OK);
                    real(c, VR_TIP_TWIST)
                })
                .collect()
        };
        let first = run(c);
        assert_eq!(fmi2SetFMUstate(c, state), FMI2_OK);
        assert_eq!(run(c), first);
        let bytes = serialised(c, state);
        let size = bytes.len();
        let mut longer = vec![0 as c_char; size + 1];
        assert_eq!(
            fmi2SerializeFMUstate(c, state, longer.as_mut_ptr(), size + 1),
            FMI2_ERROR
        );
        assert_logged_error(c, "but the serialised state has");
        let mut other: Fmi2FmuState = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut other),
            FMI2_OK
        );
        // A state restores into another instance of the same FMU too, and recovers from error.
        let c2 = stepping(None);
        assert_eq!(fmi2DoStep(c2, 5.0, 1e-3, 1), FMI2_ERROR);
        assert_eq!(mode(c2), Mode::Error);
        assert_eq!(fmi2SetFMUstate(c2, other), FMI2_OK);
        assert_eq!(mode(c2), Mode::Step);
        assert_eq!(run(c2), first);
        // fmi2GetFMUstate into an existing state overwrites it.
        assert_eq!(fmi2GetFMUstate(c2, &mut state), FMI2_OK);
        assert_eq!((*state.cast::<Snapshot>()).time, 0.025);
        fmi2FreeFMUstate(c, &mut state);
        fmi2FreeFMUstate(c, &mut other);
        fmi2FreeInstance(c);
        fmi2FreeInstance(c2);
    }
}

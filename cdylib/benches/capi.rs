//! Speed of the C ABI: `ts_model_step` at a fixed airspeed (the cached discretisation, one
//! dense 48 x 48 mat-vec), `ts_model_evaluate` against the core doing the same work on the same
//! design (C1 steered, T0 = -13.84, T1 = 62.83): `PlateModel::analyse` and `stability::margin`
//! at the current airspeed; and the one-off discretisation. Also the C loop of a design search
//! (set T0, set T1, evaluate: one deferred rebuild per design) against the CLI batch's work per
//! design (`PlateModel::analyse` on a model shared by the designs of one setting), and a step
//! of a state that has decayed for 200 s beside the step of a state of physical size.

use criterion::{criterion_group, criterion_main, Criterion};
use std::ffi::CString;
use std::hint::black_box;
use towsteer::*;
use towsteer_core::response::TimeResponse;
use towsteer_core::{stability, Design, PlateModel, Settings};

fn set(m: *mut TsModel, name: &str, v: f64) {
    let name = CString::new(name).unwrap();
    assert_eq!(unsafe { ts_model_set_parameter(m, name.as_ptr(), v) }, 0);
}

fn capi(c: &mut Criterion) {
    let m = ts_model_new();
    set(m, "T0_deg", -13.84);
    set(m, "T1_deg", 62.83);
    set(m, "airspeed", 30.0);
    let mut g = c.benchmark_group("capi");
    g.bench_function("ts_model_step", |b| {
        unsafe { ts_model_reset_tip_deflection(m, 1e-3) };
        b.iter(|| unsafe {
            // Stable at 30 m/s, so the state never overflows however long criterion runs.
            assert_eq!(ts_model_step(m, black_box(1e-4)), 0);
        })
    });
    g.bench_function(
        "discretisation (first step after an airspeed change)",
        |b| {
            let mut v = 30.0;
            b.iter(|| {
                v = if v == 30.0 { 30.5 } else { 30.0 };
                set(m, "airspeed", v);
                unsafe { assert_eq!(ts_model_step(m, 1e-4), 0) };
            })
        },
    );
    // One step from a fixed input state, so that criterion's millions of iterations do not
    // decay it further: a state of a free decay at 25 m/s (dt = 1 ms; subnormal numbers without
    // the flush of response::FLUSH_BELOW, zero with it) beside the 1 mm state.
    let model = PlateModel::new(Settings::default()).unwrap();
    let d = Design::c1();
    let resp =
        TimeResponse::new(&model, &model.system(&d).unwrap(), model.modal(&d).unwrap()).unwrap();
    let disc = resp.discretise(25.0, 1e-2).unwrap();
    let fresh = resp.static_tip_state(1e-3);
    // The decayed state: of the 400 s of free decay, the state with the most subnormal entries
    // (the state at 200 s when there is none, as with the flush).
    let subnormals = |z: &[f64]| {
        z.iter()
            .filter(|v| **v != 0.0 && v.abs() < f64::MIN_POSITIVE)
            .count()
    };
    let mut z = fresh.clone();
    let mut next = vec![0.0; resp.state_dim()];
    let (mut decayed, mut most) = (fresh.clone(), 0);
    for k in 1..=40_000 {
        disc.step(&z, 0.0, &mut next);
        std::mem::swap(&mut z, &mut next);
        let count = subnormals(&z);
        if count > most || (most == 0 && k == 20_000) {
            (decayed, most) = (z.clone(), count);
        }
    }
    eprintln!("decayed state: {most} subnormal entries of {}", z.len());
    g.bench_function("step of a state of a long free decay", |b| {
        b.iter(|| disc.step(black_box(&decayed), 0.0, &mut next))
    });
    g.bench_function("step of the 1 mm state (same V, dt)", |b| {
        b.iter(|| disc.step(black_box(&fresh), 0.0, &mut next))
    });
    set(m, "airspeed", 30.0);
    g.bench_function("C loop: set T0, set T1, ts_model_evaluate", |b| {
        let mut s = unsafe { std::mem::zeroed::<TsStability>() };
        let mut k = 0u32;
        b.iter(|| {
            // A new design each time, as in a search.
            k += 1;
            let dt = f64::from(k % 2) * 1e-3;
            set(m, "T0_deg", -13.84 + dt);
            set(m, "T1_deg", 62.83 - dt);
            unsafe { assert_eq!(ts_model_evaluate(m, &mut s), 0) }
        })
    });
    g.bench_function("ts_model_evaluate", |b| {
        let mut s = unsafe { std::mem::zeroed::<TsStability>() };
        b.iter(|| unsafe { assert_eq!(ts_model_evaluate(m, &mut s), 0) })
    });
    let model = PlateModel::new(Settings::default()).unwrap();
    let d = Design::new(vec![0.0, -45.0, 45.0], -13.84, 62.83);
    let modal = model.modal(&d).unwrap();
    g.bench_function("core PlateModel::analyse + margin (same work)", |b| {
        b.iter(|| {
            let r = model.analyse(black_box(&d)).unwrap();
            let m = stability::margin(&modal, 30.0).unwrap();
            black_box((r, m))
        })
    });
    g.bench_function(
        "CLI batch per design: PlateModel::analyse (incl. assembly)",
        |b| b.iter(|| black_box(model.analyse(black_box(&d)).unwrap())),
    );
    g.finish();
    unsafe { ts_model_free(m) };
}

criterion_group!(benches, capi);
criterion_main!(benches);

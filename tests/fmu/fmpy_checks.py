"""FMPy checks of the towsteer FMU, driven by tests/fmu.rs.

    python fmpy_checks.py validate FMU   -> JSON list of the problems validate_fmu reports
    python fmpy_checks.py simulate FMU   -> JSON of the measured responses (simulate_fmu)
    python fmpy_checks.py misuse FMU     -> JSON of wrong call sequences (FMU2Slave API)
    python fmpy_checks.py unsteady FMU V:STOP:STEP...  -> JSON of free responses of an unsteady FMU
    python fmpy_checks.py kinds FMU KIND:FMU...  -> validation and a short simulation of each FMU
                                                    (KIND CoSimulation or ModelExchange)
    python fmpy_checks.py me_vs_cs CS_FMU ME_FMU  -> the ME FMU by CVode and by an explicit
                                                    Dormand-Prince 5(4) against the CS FMU
    python fmpy_checks.py fmi3 FMU               -> the arrays and illegal calls of an FMI 3.0 FMU

The numbers are measured here; the references and tolerances are in tests/fmu.rs.
"""

import ctypes
import json
import math
import sys

import numpy as np


def peaks(t, y):
    """Local maxima of |y| (time, value), each refined by a parabola through three samples."""
    a = np.abs(y)
    out = []
    for i in range(1, len(a) - 1):
        if a[i] >= a[i - 1] and a[i] > a[i + 1]:
            y0, y1, y2 = a[i - 1], a[i], a[i + 1]
            den = y0 - 2 * y1 + y2
            d = 0.5 * (y0 - y2) / den if den != 0 else 0.0
            dt = t[i + 1] - t[i]
            out.append((t[i] + d * dt, y1 - 0.25 * (y0 - y2) * d))
    return np.array(out)


def validate(path):
    from fmpy.validation import validate_fmu

    return {"problems": validate_fmu(path)}


def simulate(path):
    from fmpy import simulate_fmu

    outputs = ["tip_deflection", "tip_twist", "flutter_speed", "divergence_speed",
               "min_damping_ratio", "max_growth_rate", "airspeed",
               "unconverged_modes_unstable_below"]
    report = {}

    def run(airspeed, stop, step, **kw):
        return simulate_fmu(path, start_time=0.0, stop_time=stop, step_size=step,
                            output_interval=step, output=outputs,
                            start_values={"airspeed": airspeed,
                                          "initial_tip_deflection": 1e-3}, **kw)

    # Below flutter: a decaying response.
    r = run(25.0, 2.0, 1e-3)
    t, y = r["time"], r["tip_deflection"]
    p = peaks(t, y)
    late = p[p[:, 0] > 1.5]
    report["decay25"] = {
        "initial": float(y[0]),
        "peak_first_0_1s": float(np.max(np.abs(y[t < 0.1]))),
        "peak_last_0_5s": float(np.max(np.abs(y[t > 1.5]))),
        "log_slope": float(np.polyfit(late[:, 0], np.log(late[:, 1]), 1)[0]) if len(late) > 2 else None,
        "flutter_speed": float(r["flutter_speed"][-1]),
        "divergence_speed": float(r["divergence_speed"][-1]),
        "max_growth_rate": float(r["max_growth_rate"][-1]),
        "unconverged_modes_unstable_below": float(r["unconverged_modes_unstable_below"][-1]),
    }

    # Above flutter: growth at the rate of the unstable root; fit the log of the envelope
    # once the stable modes have died out.
    r = run(35.0, 2.0, 1e-3)
    t, y = r["time"], r["tip_deflection"]
    p = peaks(t, y)
    window = p[p[:, 0] > 0.8]
    slope, _ = np.polyfit(window[:, 0], np.log(window[:, 1]), 1)
    freq = 1.0 / (2.0 * np.mean(np.diff(window[:, 0])))
    report["grow35"] = {
        "log_slope": float(slope),
        "frequency_hz": float(freq),
        "peaks_fitted": int(len(window)),
        "final": float(np.max(np.abs(y[t > 1.9]))),
        "max_growth_rate": float(r["max_growth_rate"][-1]),
    }

    # Airspeed ramp 20 -> 40 m/s. Below the flutter speed the flutter branch decays faster
    # than the slowest stable mode (sigma about -18 against -10 1/s at 25 m/s), so the
    # envelope keeps falling until the growing flutter mode overtakes it, past the onset.
    # From there on the response is the flutter mode alone and the log of its envelope has the
    # slope sigma(V(t)): a quadratic fit over the next 3 m/s, whose vertex is where the
    # measured growth rate, extrapolated linearly, is zero, locates the onset.
    T = 20.0
    signal = np.array([(0.0, 20.0, 0.0), (T, 40.0, 0.0)],
                      dtype=[("time", np.float64), ("airspeed", np.float64),
                             ("gust_velocity", np.float64)])
    r = simulate_fmu(path, start_time=0.0, stop_time=T, step_size=2e-3, output_interval=2e-3,
                     output=outputs, input=signal,
                     start_values={"initial_tip_deflection": 1e-3})
    t, y, v = r["time"], r["tip_deflection"], r["airspeed"]
    p = peaks(t, y)
    pv = np.interp(p[:, 0], t, v)
    i = int(np.argmin(p[:, 1]))
    after = (pv > pv[i] + 0.5) & (pv < pv[i] + 3.5)
    c = np.polyfit(p[after, 0], np.log(p[after, 1]), 2)
    zeta = r["min_damping_ratio"]
    k = int(np.argmax(zeta < 0))
    report["ramp"] = {
        "envelope_min_speed": float(pv[i]),
        "onset_speed": float(np.interp(-c[1] / (2 * c[0]), t, v)),
        "peaks_fitted": int(np.count_nonzero(after)),
        "damping_zero_speed": float(v[k - 1] + (v[k] - v[k - 1]) * zeta[k - 1] / (zeta[k - 1] - zeta[k])),
        "airspeed_first": float(v[0]),
        "airspeed_last": float(v[-1]),
        "envelope_start": float(p[0, 1]),
        "envelope_min": float(p[i, 1]),
        "envelope_end": float(p[-1, 1]),
    }
    return report


def recording_callbacks(messages):
    """fmi2CallbackFunctions whose logger appends each message to `messages`."""
    from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                           fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
    from fmpy.logging import addLoggerProxy

    def logger(env, name, status, category, message):
        messages.append({"status": status, "category": category.decode(), "message": message.decode()})

    libc = ctypes.CDLL(None)
    libc.calloc.restype = ctypes.c_void_p
    libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
    libc.free.argtypes = [ctypes.c_void_p]
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(lambda n, s: libc.calloc(n, s))
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(lambda p: libc.free(p))
    # The native proxy formats the variadic message ("%s", message) before calling logger.
    addLoggerProxy(ctypes.byref(callbacks))
    # Keep the Python callables alive as long as the structure.
    callbacks._keep = (logger, libc)
    return callbacks


def misuse(path):
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(path)
    unzipdir = extract(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    messages = []
    callbacks = recording_callbacks(messages)

    def slave(guid=md.guid):
        return FMU2Slave(guid=guid, unzipDirectory=unzipdir,
                         modelIdentifier=md.coSimulation.modelIdentifier, instanceName="misuse")

    def started(airspeed=35.0):
        fmu = slave()
        fmu.instantiate(callbacks=callbacks)
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([vr["airspeed"], vr["initial_tip_deflection"]], [airspeed, 1e-3])
        fmu.exitInitializationMode()
        return fmu

    def attempt(call):
        del messages[:]
        try:
            call()
            status = 0
        except FMICallException as e:
            status = e.status
        return {"status": status, "messages": list(messages)}

    cases = {}

    fmu = slave()
    fmu.instantiate(callbacks=callbacks)
    cases["doStep_before_initialisation"] = attempt(lambda: fmu.doStep(0.0, 1e-3))
    # After an error only fmi2Reset (or fmi2SetFMUstate) recovers; then a normal run works.
    cases["enter_initialisation_in_error_state"] = attempt(lambda: fmu.enterInitializationMode())
    cases["reset_after_error"] = attempt(lambda: fmu.reset())
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    cases["doStep_after_reset"] = attempt(lambda: fmu.doStep(0.0, 1e-3))
    fmu.terminate()
    fmu.freeInstance()

    fmu = started()
    cases["unknown_value_reference"] = attempt(lambda: fmu.getReal([999]))
    fmu.freeInstance()

    fmu = started()
    cases["nan_input"] = attempt(lambda: fmu.setReal([vr["airspeed"]], [float("nan")]))
    fmu.freeInstance()

    fmu = started()
    fmu.doStep(0.0, 1e-3)
    cases["negative_step"] = attempt(lambda: fmu.doStep(1e-3, -1e-3))
    fmu.freeInstance()

    fmu = started()
    cases["wrong_communication_point"] = attempt(lambda: fmu.doStep(0.5, 1e-3))
    fmu.freeInstance()

    fmu = started()
    cases["fixed_parameter_in_step_mode"] = attempt(lambda: fmu.setReal([vr["T0_deg"]], [5.0]))
    fmu.freeInstance()

    fmu = started()
    cases["negative_airspeed"] = attempt(lambda: fmu.setReal([vr["airspeed"]], [-1.0]))
    fmu.freeInstance()

    fmu = started()
    cases["unsupported_directional_derivative"] = attempt(
        lambda: fmu.getDirectionalDerivative([vr["tip_deflection"]], [vr["airspeed"]], [1.0]))
    # An unsupported function leaves the instance usable.
    cases["doStep_after_unsupported"] = attempt(lambda: fmu.doStep(0.0, 1e-3))
    fmu.freeInstance()

    del messages[:]
    fmu = slave(guid="{00000000-0000-0000-0000-000000000000}")
    try:
        fmu.instantiate(callbacks=callbacks)
        wrong = {"instantiated": True}
    except Exception:
        wrong = {"instantiated": False}
    wrong["messages"] = list(messages)
    cases["wrong_guid"] = wrong

    # FMU state: save at 0.5 s, run to 1 s, restore, run again: the same values bit for bit;
    # and the same through serialisation. Steps of varying size land on the same values as
    # uniform ones (every step is exact).
    fmu = started()
    t, h = 0.0, 1e-3
    for _ in range(500):
        fmu.doStep(t, h)
        t += h
    state = fmu.getFMUstate()
    serial = fmu.serializeFMUstate(state)
    t_saved = t

    def run_to_one(t):
        while t < 1.0 - 1e-12:
            fmu.doStep(t, h)
            t += h
        return fmu.getReal([vr["tip_deflection"], vr["tip_twist"]])

    first = run_to_one(t)
    fmu.setFMUstate(state)
    again = run_to_one(t_saved)
    restored = fmu.deSerializeFMUstate(serial)
    fmu.setFMUstate(restored)
    via_serial = run_to_one(t_saved)
    fmu.freeFMUstate(state)
    fmu.freeFMUstate(restored)
    fmu.freeInstance()

    fmu = started()
    t = 0.0
    for h2 in [1e-3, 3e-3, 2e-3, 4e-3] * 25:
        fmu.doStep(t, h2)
        t += h2
    variable = fmu.getReal([vr["tip_deflection"]])[0]
    fmu.freeInstance()
    fmu = started()
    t = 0.0
    for _ in range(250):
        fmu.doStep(t, 1e-3)
        t += 1e-3
    uniform = fmu.getReal([vr["tip_deflection"]])[0]
    fmu.freeInstance()

    return {
        "cases": cases,
        "state": {"first": first, "again": again, "via_serial": via_serial,
                  "serialised_bytes": len(serial)},
        "variable_step": {"variable": variable, "uniform": uniform},
    }


def flagged(path):
    """An FMU whose first instability is in a mode not converged in M: the calculated parameter
    and the warning its logger receives, with logging on."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    messages = []
    callbacks = recording_callbacks(messages)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="flagged")
    fmu.instantiate(callbacks=callbacks, loggingOn=True)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    values = fmu.getReal([vr["unconverged_modes_unstable_below"], vr["flutter_speed"]])
    fmu.exitInitializationMode()
    fmu.doStep(0.0, 1e-3)
    fmu.terminate()
    fmu.freeInstance()
    return {"unconverged_modes_unstable_below": values[0], "flutter_speed": values[1],
            "warnings": [m for m in messages if m["status"] == 1]}


def unsteady(path):
    """An FMU of the unsteady model: its aero_model and flutter_speed, and the free response
    from the initial tip deflection for each AIRSPEED:STOP:STEP of sys.argv[3:] (m/s, s, s): the slope
    of the log of the tip-deflection envelope (peaks of |w|) over the second half of the run,
    when only the least-damped root is left."""
    from fmpy import read_model_description, simulate_fmu

    md = read_model_description(path)
    names = {v.name for v in md.modelVariables}
    report = {"description": md.description, "has_gust_velocity": "gust_velocity" in names,
              "has_hump_margin": "hump_margin" in names, "runs": []}
    for arg in sys.argv[3:]:
        airspeed, stop, step = (float(x) for x in arg.split(":"))
        r = simulate_fmu(path, start_time=0.0, stop_time=stop, step_size=step,
                         output_interval=step,
                         output=["tip_deflection", "aero_model", "flutter_speed",
                                 "max_growth_rate", "all_roots_max_growth_rate"],
                         start_values={"airspeed": airspeed, "initial_tip_deflection": 1e-3})
        t, y = r["time"], r["tip_deflection"]
        p = peaks(t, y)
        window = p[p[:, 0] > stop / 2]
        slope, _ = np.polyfit(window[:, 0], np.log(window[:, 1]), 1)
        report["runs"].append({
            "airspeed": airspeed,
            "log_slope": float(slope),
            "peaks_fitted": int(len(window)),
            "initial": float(y[0]),
            "final": float(np.max(np.abs(y[t > stop - 0.1]))),
            "aero_model": float(r["aero_model"][-1]),
            "flutter_speed": float(r["flutter_speed"][-1]),
            "max_growth_rate": float(r["max_growth_rate"][-1]),
            "all_roots_max_growth_rate": float(r["all_roots_max_growth_rate"][-1]),
        })
    return report


LOADS = ["tip_deflection", "tip_twist", "root_shear", "root_bending_moment", "root_torque"]


def kinds(path):
    """Each KIND:FMU of sys.argv[3:]: validate_fmu's problems, and 0.1 s at 25 m/s from the
    1 mm initial tip deflection with a 0.5 m/s gust, by simulate_fmu in that interface
    (Model Exchange by CVode at 1e-8)."""
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    report = {}
    for arg in sys.argv[3:]:
        kind, fmu = arg.split(":", 1)
        r = simulate_fmu(fmu, fmi_type=kind, start_time=0.0, stop_time=0.1, step_size=1e-3,
                         output_interval=1e-3, relative_tolerance=1e-8, output=LOADS,
                         start_values={"airspeed": 25.0, "gust_velocity": 0.5})
        report[arg] = {"problems": validate_fmu(fmu),
                       "samples": int(len(r["time"])),
                       "final": {name: float(r[name][-1]) for name in LOADS},
                       "peak": {name: float(np.max(np.abs(r[name]))) for name in LOADS}}
    return report


def model_exchange(path, md):
    """A Model Exchange instance of `path` (FMI 2.0 or 3.0) in continuous-time mode at 25 m/s
    in a 0.5 m/s gust, and its number of states."""
    from fmpy import extract

    unzipdir = extract(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    if md.fmiVersion == "2.0":
        from fmpy.fmi2 import FMU2Model
        fmu = FMU2Model(guid=md.guid, unzipDirectory=unzipdir,
                        modelIdentifier=md.modelExchange.modelIdentifier, instanceName="dp5")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([vr["airspeed"], vr["gust_velocity"]], [25.0, 0.5])
        fmu.exitInitializationMode()
        while fmu.newDiscreteStates()[0]:
            pass
        derivatives = fmu.getDerivatives
        real = fmu.getReal
    else:
        from fmpy.fmi3 import FMU3Model
        fmu = FMU3Model(guid=md.guid, unzipDirectory=unzipdir,
                        modelIdentifier=md.modelExchange.modelIdentifier, instanceName="dp5")
        fmu.instantiate()
        fmu.enterInitializationMode(startTime=0.0)
        fmu.setFloat64([vr["airspeed"], vr["gust_velocity"]], [25.0, 0.5])
        fmu.exitInitializationMode()
        while fmu.updateDiscreteStates()[0]:
            pass
        derivatives = fmu.getContinuousStateDerivatives
        real = fmu.getFloat64
    fmu.enterContinuousTimeMode()
    return fmu, vr, derivatives, real, md.numberOfContinuousStates


def dormand_prince(path, times, rtol):
    """The Model Exchange FMU `path` integrated by the explicit Dormand-Prince 5(4) pair with
    step control (relative tolerance `rtol`, absolute rtol times the states' nominal values),
    landing on each of `times`; returns the LOADS there and the number of steps."""
    from fmpy import read_model_description

    md = read_model_description(path)
    fmu, vr, derivatives, real, n = model_exchange(path, md)
    x = np.zeros(n)
    dx = np.zeros(n)
    px = x.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
    pdx = dx.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
    fmu.getContinuousStates(px, n)
    nominal = np.zeros(n)
    fmu.getNominalsOfContinuousStates(nominal.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), n)
    atol = rtol * nominal
    state = x.copy()

    def f(t, y):
        fmu.setTime(t)
        x[:] = y
        fmu.setContinuousStates(px, n)
        derivatives(pdx, n)
        return dx.copy()

    a = [[],
         [1 / 5],
         [3 / 40, 9 / 40],
         [44 / 45, -56 / 15, 32 / 9],
         [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729],
         [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
         [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]]
    c = [0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1, 1]
    b5 = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0])
    b4 = np.array([5179 / 57600, 0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40])
    t, h, steps, rejected = 0.0, 1e-6, 0, 0
    out = {name: [] for name in LOADS}
    k1 = f(t, state)
    for target in times:
        while target - t > 1e-14:
            h = min(h, target - t)
            k = [k1]
            for i in range(1, 7):
                k.append(f(t + c[i] * h, state + h * sum(a[i][j] * k[j] for j in range(i))))
            new = state + h * sum(b5[j] * k[j] for j in range(7))
            err = h * sum((b5[j] - b4[j]) * k[j] for j in range(7))
            scale = atol + rtol * np.maximum(np.abs(state), np.abs(new))
            e = np.sqrt(np.mean((err / scale) ** 2))
            if e <= 1.0:
                t, state, k1 = t + h, new, k[6]
                steps += 1
            else:
                rejected += 1
            h *= min(5.0, max(0.2, 0.9 * e ** -0.2 if e > 0 else 5.0))
        x[:] = state
        fmu.setTime(t)
        fmu.setContinuousStates(px, n)
        values = real([vr[name] for name in LOADS])
        for name, value in zip(LOADS, values):
            out[name].append(value)
    fmu.terminate()
    fmu.freeInstance()
    return out, steps, rejected


def me_vs_cs(path):
    """The CS FMU `path` (exact steps of 1 ms) against the ME FMU sys.argv[3] by CVode and by
    Dormand-Prince 5(4), both at relative tolerance 1e-10, over 0.1 s at 25 m/s in a 0.5 m/s
    gust from the 1 mm initial tip deflection: the largest difference over the samples, relative
    to the largest magnitude of the CS output."""
    from fmpy import simulate_fmu

    me_path = sys.argv[3]
    stop, step = 0.1, 1e-3
    common = dict(start_time=0.0, stop_time=stop, output_interval=step, output=LOADS,
                  start_values={"airspeed": 25.0, "gust_velocity": 0.5})
    cs = simulate_fmu(path, fmi_type="CoSimulation", step_size=step, **common)
    cvode = simulate_fmu(me_path, fmi_type="ModelExchange", solver="CVode",
                         relative_tolerance=1e-10, record_events=False, **common)
    times = cs["time"][1:]
    dp5, steps, rejected = dormand_prince(me_path, times, 1e-10)
    report = {"samples": int(len(times)), "dp5_steps": steps, "dp5_rejected": rejected}
    for name in LOADS:
        ref = cs[name][1:]
        peak = float(np.max(np.abs(ref)))
        cv = np.interp(times, cvode["time"], cvode[name])
        report[name] = {
            "peak": peak,
            "cvode": float(np.max(np.abs(cv - ref)) / peak),
            "dormand_prince": float(np.max(np.abs(np.array(dp5[name]) - ref)) / peak),
        }
    return report


def fmi3(path):
    """An FMI 3.0 Co-Simulation FMU through FMU3Slave: the arrays with their declared shapes
    (FMPy's reading of the Dimension elements), after 10 steps at 30 m/s; and illegal calls,
    which must return fmi3Error and log the reason."""
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi3 import FMU3Slave

    md = read_model_description(path)
    var = {v.name: v for v in md.modelVariables}
    shapes = {name: [int(d.start) for d in var[name].dimensions]
              for name in ["state_matrix", "input_matrix", "natural_frequencies_hz", "mode_shapes",
                           "grid_x", "grid_y"]}
    messages = []

    def log(env, status, category, message):
        messages.append({"status": status, "category": category.decode(), "message": message.decode()})

    fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="arrays")
    fmu.instantiate(logMessage=log)

    def attempt(call):
        del messages[:]
        try:
            call()
            status = 0
        except FMICallException as e:
            status = e.status
        return {"status": status, "messages": list(messages)}

    cases = {"doStep_before_initialisation": attempt(lambda: fmu.doStep(0.0, 1e-3))}
    cases["reset"] = attempt(lambda: fmu.reset())
    fmu.enterInitializationMode(startTime=0.0)
    fmu.setFloat64([var["airspeed"].valueReference], [30.0])
    fmu.exitInitializationMode()
    t = 0.0
    for _ in range(10):
        fmu.doStep(t, 1e-3)
        t += 1e-3
    arrays = {}
    for name, shape in shapes.items():
        values = fmu.getFloat64([var[name].valueReference], int(np.prod(shape)))
        arrays[name] = np.array(values).reshape(shape).tolist()
    cases["wrong_nValues"] = attempt(lambda: fmu.getFloat64([var["state_matrix"].valueReference], 3))
    cases["enterEventMode"] = attempt(lambda: fmu.enterEventMode())
    fmu.freeInstance()
    return {"shapes": shapes, "arrays": arrays, "cases": cases}


if __name__ == "__main__":
    command, path = sys.argv[1], sys.argv[2]
    result = {"validate": validate, "simulate": simulate, "misuse": misuse,
              "flagged": flagged, "unsteady": unsteady, "kinds": kinds, "me_vs_cs": me_vs_cs,
              "fmi3": fmi3}[command](path)
    print("RESULT " + json.dumps(result, allow_nan=True))

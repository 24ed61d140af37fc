"""FMPy checks of the towsteer FMU, driven by tests/fmu.rs.

    python fmpy_checks.py validate FMU   -> JSON list of the problems validate_fmu reports
    python fmpy_checks.py simulate FMU   -> JSON of the measured responses (simulate_fmu)
    python fmpy_checks.py misuse FMU     -> JSON of wrong call sequences (FMU2Slave API)
    python fmpy_checks.py unsteady FMU V:STOP:STEP...  -> JSON of free responses of an unsteady FMU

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


if __name__ == "__main__":
    command, path = sys.argv[1], sys.argv[2]
    result = {"validate": validate, "simulate": simulate, "misuse": misuse,
              "flagged": flagged, "unsteady": unsteady}[command](path)
    print("RESULT " + json.dumps(result, allow_nan=True))

"""An OpenMDAO component of the plate: ``PlateAeroelastic``, with analytic partials.

Needs OpenMDAO (``pip install openmdao``). The component wraps :meth:`towsteer.Plate.gradients`
(one call per new design gives every output and its gradient; ``compute_partials`` at the
same design reuses it).

Inputs (degrees): ``t0`` and ``t1``, shape 1 (one pair shared by every ply) or, with
``per_ply=True``, shape ``plies`` (a pair per ply).

Outputs, named as the JSON keys of ``towsteer analyse --json``:

* ``flutter_speed``, ``divergence_speed``, ``instability_speed`` (m/s, at the settings'
  ``damping_required``) and ``speed_at_damping`` (m/s, the instability speed at the option
  ``damping_ratio``): a speed with none below ``v_max`` is ``v_max``, and its flag output
  ``<key>_found`` is 0 (1 otherwise);
* ``hump_margin`` (the least damping ratio of a branch dip below the instability speed; 1 with
  ``hump_margin_found`` = 0 when no branch dips);
* ``min_steering_radius`` (m; 1e6 with ``min_steering_radius_found`` = 0 for straight fibres)
  and ``max_steering_curvature`` (1/m, its reciprocal, 0 for straight fibres: the smooth form
  of a ``--min-radius`` constraint, curvature <= 1 / R_min).

Every output has a flag ``<key>_differentiable``: 1 where the library reports the output
differentiable (no point where it is not differentiable within ``towsteer.TRUST_RADIUS``
degrees of the design), else 0. The partials are the analytic gradients; where an output is
flagged, they are its derivative at the design itself when it has one there (a kink or jump
lies near the design, not at it; option ``partials="local"``, the default), or NaN with
``partials="strict"``; where it has none (no value, or on the kink) they are 0 under
``"local"``.
"""

import numpy as np
import openmdao.api as om

from . import Design, Plate, Settings

SPEEDS = ("flutter_speed", "divergence_speed", "instability_speed", "speed_at_damping")
_NO_RADIUS = 1e6


class PlateAeroelastic(om.ExplicitComponent):
    """The plate's flutter, divergence and instability speeds, speed at a required damping
    ratio, hump margin and steering radius as functions of its tow angles, with analytic
    partials (see the module's documentation).

    Options: ``layup`` (degrees, the half stack, outer ply first), ``settings`` (a
    ``towsteer.Settings``; quasi-steady aerodynamics), ``per_ply`` (bool), ``damping_ratio``
    (of ``speed_at_damping``, default 0.01), ``partials`` ("local" or "strict").

    ``analyses`` counts the plate analyses the component ran (one per new design).
    """

    def initialize(self):
        self.options.declare("layup", types=(list, tuple, np.ndarray), desc="half stack (deg)")
        self.options.declare("settings", default=None, allow_none=True, desc="towsteer.Settings")
        self.options.declare("per_ply", default=False, types=bool, desc="a T0/T1 pair per ply")
        self.options.declare(
            "damping_ratio", default=0.01, types=float, desc="required damping ratio of speed_at_damping"
        )
        self.options.declare("partials", default="local", values=("local", "strict"))
        self.analyses = 0
        self._cache = None

    def setup(self):
        settings = self.options["settings"]
        if settings is None:
            settings = Settings()
        if not isinstance(settings, Settings):
            raise TypeError(f"settings must be a towsteer.Settings, got {settings!r}")
        if settings.aero != "quasi-steady":
            raise ValueError(
                'PlateAeroelastic needs quasi-steady aerodynamics (settings aero = "quasi-steady"): '
                "the design gradients are those of that model"
            )
        self._plate = Plate(settings)
        self._v_max = settings.v_max
        self._layup = [float(a) for a in self.options["layup"]]
        # Checks the layup (ValueError/TypeError naming it).
        Design(self._layup)
        n = len(self._layup) if self.options["per_ply"] else 1
        self.add_input("t0", val=np.zeros(n), units="deg", desc="root tow angle(s) T0")
        self.add_input("t1", val=np.zeros(n), units="deg", desc="tip tow angle(s) T1")
        for key in SPEEDS:
            self.add_output(key, val=self._v_max, units="m/s")
        self.add_output("hump_margin", val=1.0, desc="least damping ratio of a dip")
        self.add_output("min_steering_radius", val=_NO_RADIUS, units="m")
        self.add_output("max_steering_curvature", val=0.0, units="1/m")
        for key in self._keys():
            self.add_output(key + "_differentiable", val=1.0, desc="1 when differentiable near the design")
        for key in SPEEDS + ("hump_margin", "min_steering_radius"):
            self.add_output(key + "_found", val=1.0, desc="1 when the output has a value")

    def _keys(self):
        return SPEEDS + ("hump_margin", "min_steering_radius", "max_steering_curvature")

    def setup_partials(self):
        self.declare_partials(list(self._keys()), ["t0", "t1"])

    def _design(self, inputs):
        t0 = np.asarray(inputs["t0"], dtype=float)
        t1 = np.asarray(inputs["t1"], dtype=float)
        if self.options["per_ply"]:
            return Design(self._layup, ply_tow=np.column_stack([t0, t1]))
        return Design(self._layup, t0=float(t0[0]), t1=float(t1[0]))

    def _gradients(self, inputs):
        key = (tuple(np.asarray(inputs["t0"]).ravel()), tuple(np.asarray(inputs["t1"]).ravel()))
        if self._cache is None or self._cache[0] != key:
            g = self._plate.gradients(self._design(inputs), damping_ratio=self.options["damping_ratio"])
            self.analyses += 1
            self._cache = (key, g)
        return self._cache[1]

    def compute(self, inputs, outputs):
        g = self._gradients(inputs)
        for key in SPEEDS:
            v = g.values[key]
            outputs[key] = self._v_max if v is None else v
            outputs[key + "_found"] = 0.0 if v is None else 1.0
        h = g.values["hump_margin"]
        outputs["hump_margin"] = 1.0 if h is None else h
        outputs["hump_margin_found"] = 0.0 if h is None else 1.0
        r = g.values["min_steering_radius"]
        outputs["min_steering_radius"] = _NO_RADIUS if r is None else r
        outputs["min_steering_radius_found"] = 0.0 if r is None else 1.0
        outputs["max_steering_curvature"] = 0.0 if r is None else 1.0 / r
        flags = g.differentiable if self.options["per_ply"] else g.differentiable_shared
        for key in self._keys():
            source = "min_steering_radius" if key == "max_steering_curvature" else key
            outputs[key + "_differentiable"] = 1.0 if flags[source] else 0.0

    def _partial(self, g, key):
        """(d/dt0, d/dt1) of output `key`, each of the shape of the inputs."""
        source = "min_steering_radius" if key == "max_steering_curvature" else key
        per_ply = self.options["per_ply"]
        flags = g.differentiable if per_ply else g.differentiable_shared
        if flags[source] or self.options["partials"] == "strict":
            d = g[source] if per_ply else g.shared[source]
        else:
            d = g.local[source] if per_ply else g.local_shared[source]
            d = np.nan_to_num(d, nan=0.0)
        d = np.asarray(d, dtype=float)
        if key == "max_steering_curvature":
            r = g.values["min_steering_radius"]
            d = np.zeros_like(d) if r is None else -d / (r * r)
        if per_ply:
            return d[:, 0], d[:, 1]
        return d[0:1], d[1:2]

    def compute_partials(self, inputs, partials):
        g = self._gradients(inputs)
        for key in self._keys():
            d0, d1 = self._partial(g, key)
            partials[key, "t0"] = d0.reshape(1, -1)
            partials[key, "t1"] = d1.reshape(1, -1)


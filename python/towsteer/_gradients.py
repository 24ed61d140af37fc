"""The result of ``Plate.gradients``: design gradients with their differentiability."""

from typing import Dict, NamedTuple, Optional

import numpy as np


class Differentiability(NamedTuple):
    """Whether an output is differentiable at the design, and if not, why.

    True in a boolean context exactly when ``flag`` is.
    """

    flag: bool
    reason: Optional[str]

    def __bool__(self) -> bool:
        return self.flag


class Gradients(dict):
    """A dict from each output's JSON key to its gradient, an array of shape ``(plies, 2)``:
    row k is (d/dT0_k, d/dT1_k) of ply k, per degree (m/s per degree for the speeds, damping
    ratio per degree for ``hump_margin``, m per degree for ``min_steering_radius``). An output
    that is not differentiable at the design has an array of NaN, and
    ``differentiable[key]`` says why; a number is never returned where it would be wrong.

    Beside the dict:

    * ``values``: each output's value (None when there is none, e.g. no flutter below v_max);
    * ``differentiable``: each output's :class:`Differentiability` (flag and reason);
    * ``shared``: d/d(T0, T1) of a shared pair, shape ``(2,)`` (the sums over the plies; also
      defined where two plies with the same path tie for the smallest steering radius), NaN
      where not differentiable, and ``differentiable_shared``, its flags and reasons;
    * ``local`` and ``local_shared``: the derivative at the design itself, also where a point
      that is not differentiable lies within ``towsteer.TRUST_RADIUS`` of it (it then does not
      describe the output over that neighbourhood); NaN where the output has none at the design
      (no value, or the design on the kink);
    * ``damping_ratio``: the required damping ratio of ``speed_at_damping``.
    """

    def __init__(self, arrays, values, flags, shared, local, damping_ratio):
        super().__init__(arrays)
        self.values: Dict[str, Optional[float]] = dict(values)
        self.differentiable: Dict[str, Differentiability] = {
            k: Differentiability(bool(f), r) for k, (f, r) in flags[0].items()
        }
        self.differentiable_shared: Dict[str, Differentiability] = {
            k: Differentiability(bool(f), r) for k, (f, r) in flags[1].items()
        }
        self.shared: Dict[str, np.ndarray] = dict(shared)
        self.local: Dict[str, np.ndarray] = dict(local[0])
        self.local_shared: Dict[str, np.ndarray] = dict(local[1])
        self.damping_ratio: float = float(damping_ratio)

    def __repr__(self) -> str:
        rows = []
        for k, g in self.items():
            d = self.differentiable[k]
            rows.append(
                f"  {k}: value={self.values[k]!r}, "
                + (f"gradient={np.array2string(g, precision=5)}" if d else f"not differentiable ({d.reason})")
            )
        return "Gradients(\n" + "\n".join(rows) + "\n)"

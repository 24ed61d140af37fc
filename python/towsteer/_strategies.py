"""Base classes of the strategies written in Python (objectives and samplers).

A study takes, wherever it takes a strategy by name (``objective=`` of ``Plate.optimise``,
``sampler=`` of the robust studies), also an object of these shapes; the package registers it
at the plugin seam of the library (the ``Objective`` and ``Sampler`` traits of
towsteer-plugin-api), so the optimiser calls it as it calls a built-in strategy. Subclassing is
not required: any object with the same attributes, or a plain function, is accepted.
"""

from typing import Dict, List, Sequence, Tuple, Union

import numpy as np


class Objective:
    """A robustness objective: maps the stability of a design and of its perturbed samples to
    one or more values.

    ``values`` lists (name, "maximise" | "minimise") per value. ``evaluate(nominal, samples)``
    gets ``nominal``, a dict of floats with the keys ``instability_speed``, ``flutter_speed``,
    ``divergence_speed`` (NaN when none below v_max) and ``v_max``, and ``samples``, a dict of
    the same keys to 1-D arrays over the perturbed samples (empty for a deterministic study),
    and returns a float or a sequence of one float per value. A plain function
    ``f(nominal, samples)`` is a single maximised value named after it (give it an attribute
    ``sense = "minimise"`` to minimise).
    """

    name: str = "objective"
    values: List[Tuple[str, str]] = [("value", "maximise")]

    def evaluate(
        self, nominal: Dict[str, float], samples: Dict[str, np.ndarray]
    ) -> Union[float, Sequence[float]]:
        raise NotImplementedError


class Sampler:
    """A sampling scheme: ``sample(n, dims, seed)`` returns n points of [0, 1)^dims as an array
    of shape (n, dims), the same points for the same arguments. A plain function of the same
    arguments is accepted too.
    """

    name: str = "sampler"

    def sample(self, n: int, dims: int, seed: int) -> np.ndarray:
        raise NotImplementedError

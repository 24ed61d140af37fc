"""towsteer: aeroelastic tailoring of tow-steered composite plates, from Python.

The library is the Rust crate towsteer-core (and its studies), wrapped with PyO3: no
subprocess and no ctypes. The model, its conventions and its reference values are in the
repository's docs/model.md.

    >>> import towsteer as t
    >>> plate = t.Plate(t.Settings())
    >>> r = plate.analyse(t.Design.c1())
    >>> round(r.flutter_speed, 3)
    31.149

Classes: :class:`Settings` (every setting, by the CLI's JSON keys), :class:`Design` (layup and
tow paths), :class:`Plate` (analysis, analyse_many, state_space, matrices, natural_modes,
sweep, gradients, and the studies optimise, robust, pareto, lp_optimise, reproduce),
:class:`Report` (results with the CLI's JSON keys), :class:`Gradients`, and the base classes
:class:`Objective` and :class:`Sampler` for strategies written in Python. The OpenMDAO
component is ``towsteer.openmdao.PlateAeroelastic`` (needs ``pip install openmdao``).
"""

from ._towsteer import (
    MARGIN_DAMPING_RATIOS,
    OUTPUTS,
    TRUST_RADIUS,
    Design,
    InfeasibleError,
    NumericalError,
    Plate,
    Report,
    Settings,
    __version__,
    _settings_from_dict,
)
from ._gradients import Differentiability, Gradients
from ._strategies import Objective, Sampler

__all__ = [
    "Design",
    "Differentiability",
    "Gradients",
    "InfeasibleError",
    "MARGIN_DAMPING_RATIOS",
    "NumericalError",
    "OUTPUTS",
    "Objective",
    "Plate",
    "Report",
    "Sampler",
    "Settings",
    "TRUST_RADIUS",
    "__version__",
]

"""Type stubs of the extension module towsteer._towsteer (python/src)."""

from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from ._gradients import Gradients

__version__: str
OUTPUTS: List[str]
TRUST_RADIUS: float
MARGIN_DAMPING_RATIOS: List[float]

class NumericalError(RuntimeError): ...
class InfeasibleError(RuntimeError): ...

class Settings:
    """Every setting of the model by the keys of the CLI's JSON (see ``Settings.keys()``)."""

    span: float
    chord: float
    ply_thickness: float
    e1: float
    e2: float
    g12: float
    nu12: float
    density: float
    air_density: float
    lift_slope: float
    tip_loss_exponent: float
    eccentricity: float
    pitch_damping: float
    terms: int
    gauss_points: int
    chord_terms: int
    v_max: float
    damping_required: float
    aero: str
    def __init__(
        self,
        *,
        span: float = ...,
        chord: float = ...,
        ply_thickness: float = ...,
        e1: float = ...,
        e2: float = ...,
        g12: float = ...,
        nu12: float = ...,
        density: float = ...,
        air_density: float = ...,
        lift_slope: float = ...,
        tip_loss_exponent: float = ...,
        eccentricity: float = ...,
        pitch_damping: float = ...,
        terms: int = ...,
        gauss_points: int = ...,
        chord_terms: int = ...,
        v_max: float = ...,
        damping_required: float = ...,
        aero: str = ...,
    ) -> None: ...
    def replace(self, **kwargs: Any) -> "Settings": ...
    def to_dict(self) -> Dict[str, Any]: ...
    @staticmethod
    def keys() -> List[str]: ...

class Design:
    """The half stack (degrees, outer ply first) and its linear tow paths."""

    layup: List[float]
    t0: float
    t1: float
    ply_tow: Optional[np.ndarray]
    tow: np.ndarray
    plies: int
    shared: bool
    def __init__(
        self,
        layup: Sequence[float],
        t0: Optional[float] = None,
        t1: Optional[float] = None,
        ply_tow: Optional[npt.ArrayLike] = None,
    ) -> None: ...
    @staticmethod
    def c1(t0: float = 0.0, t1: float = 0.0) -> "Design": ...
    @staticmethod
    def c2(t0: float = 0.0, t1: float = 0.0) -> "Design": ...
    def to_dict(self) -> Dict[str, Any]: ...

class Report:
    """A result with the keys of the CLI's JSON output, as attributes, items and a dict."""

    kind: str
    def to_dict(self) -> Dict[str, Any]: ...
    def to_json(self) -> str: ...
    def keys(self) -> List[str]: ...
    def __getattr__(self, name: str) -> Any: ...
    def __getitem__(self, name: str) -> Any: ...
    def __contains__(self, name: str) -> bool: ...

Progress = Callable[[str, int, int], Any]
Layup = Union[Design, Sequence[float]]

class Plate:
    """The plate model of one set of settings."""

    settings: Settings
    def __init__(self, settings: Optional[Union[Settings, Dict[str, Any]]] = None) -> None: ...
    def analyse(self, design: Design, margins: bool = True) -> Report: ...
    def analyse_many(
        self, layup: Sequence[float], tow: npt.ArrayLike, margins: bool = False
    ) -> Dict[str, Any]: ...
    def state_space(self, design: Design, v: float) -> np.ndarray: ...
    def matrices(self, design: Design) -> Dict[str, Any]: ...
    def natural_modes(self, design: Design) -> Tuple[np.ndarray, np.ndarray]: ...
    def sweep(
        self, design: Design, speeds: Optional[Sequence[float]] = None, step: float = 0.5
    ) -> Dict[str, np.ndarray]: ...
    def gradients(self, design: Design, damping_ratio: Optional[float] = None) -> Gradients: ...
    def optimise(
        self,
        design: Layup,
        *,
        pop: int = 20,
        gens: int = 20,
        seed: int = 1,
        strategy: str = "rand1bin",
        de_f: float = 0.7,
        de_cr: float = 0.9,
        jde: bool = False,
        per_ply: bool = False,
        bounds: Tuple[float, float] = (-90.0, 90.0),
        min_radius: Optional[float] = None,
        min_hump_margin: Optional[float] = None,
        objective: Any = "instability-speed",
        samples: int = 0,
        sampler: Any = "lhs",
        amplitude: float = 2.0,
        checkpoint: Optional[Union[str, PathLike]] = None,
        resume: bool = False,
        progress: Optional[Progress] = None,
    ) -> Report: ...
    def robust(
        self,
        design: Design,
        *,
        samples: int = 100,
        sampler: Any = "lhs",
        amplitude: float = 2.0,
        seed: int = 1,
        min_radius: Optional[float] = None,
        progress: Optional[Progress] = None,
    ) -> Report: ...
    def pareto(
        self,
        design: Layup,
        *,
        pop: int = 15,
        gens: int = 15,
        samples: int = 100,
        sampler: Any = "lhs",
        amplitude: float = 2.0,
        seed: int = 1,
        reference: Tuple[float, float] = (0.0, 1.0),
        min_radius: Optional[float] = None,
        min_hump_margin: Optional[float] = None,
        checkpoint: Optional[Union[str, PathLike]] = None,
        resume: bool = False,
        progress: Optional[Progress] = None,
    ) -> Report: ...
    def lp_optimise(
        self,
        layup: Layup,
        *,
        stations: int = 5,
        seed: Optional[int] = None,
        min_radius: Optional[float] = None,
        progress: Optional[Progress] = None,
    ) -> Report: ...
    def reproduce(
        self,
        *,
        seed: int = 1,
        samples: int = 100,
        sampler: Any = "lhs",
        extended: bool = True,
        progress: Optional[Progress] = None,
    ) -> Report: ...

def _settings_from_dict(d: Dict[str, Any]) -> Settings: ...

"""Type stubs of the Rust extension (``python/src``); the package's public
functions wrap it (``physics.py``, ``instrument.py``)."""

from typing import Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Column = Tuple[str, str, Union[npt.NDArray[np.float64], npt.NDArray[np.int64], List[Optional[str]]],
               Optional[npt.NDArray[np.bool_]]]

def table(command: str, n: int, inputs: Dict[str, npt.NDArray[np.float64]],
          options: Dict[str, str], raise_errors: bool) -> List[Column]:
    """Runs ``command`` (forward, invert, range, steelyard, design_point) on
    ``n`` elements; its columns ``(key, kind, data, mask)``."""

def shape(alpha_deg: float, p1: float, b: float, lbar: float, p2: float,
          l_star: Optional[float], points: int
          ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The deformed rod as (x_m, y_m)."""

def design(alpha_deg: float, p1: float, b: float, lbar: float, friction_n: float,
           spring_n_per_m: Optional[float], p2_max: Optional[float], points: int,
           rest_at_n: Optional[float], l_star: Optional[float]) -> str:
    """``elastica design --json`` as JSON text."""

class Instrument:
    """The host's link to an instrument."""
    def __init__(self, port: Optional[str], via: Optional[str], baud: int,
                 unit: Optional[str]) -> None: ...
    def close(self) -> None: ...
    @property
    def is_open(self) -> bool: ...
    def status(self) -> str: ...
    def at_rest(self, which: str) -> str: ...
    def config_get(self, key: str) -> float: ...
    def config_set(self, key: str, value: str) -> Tuple[float, List[str]]: ...
    def config_all(self) -> List[Tuple[str, float]]: ...
    def stream_start(self, rate_hz: int) -> None: ...
    def stream_next(self) -> str: ...
    def stream_stop(self) -> None: ...

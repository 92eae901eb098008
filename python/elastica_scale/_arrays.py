"""Broadcasting inputs and shaping the extension's columns into results."""

from __future__ import annotations

from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np

from . import _elastica
from .errors import ElasticaError, InvalidInput

#: What a physics function returns: the command line's ``--json`` keys
#: (units in every name) with a value each, an array for array inputs.
Result = Dict[str, Any]

_ERRORS = ("raise", "mask")


def _as_float(name: str, v: Any) -> np.ndarray:
    try:
        return np.asarray(v, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInput(f"{name} must be a number or an array of numbers: {v!r}",
                           "invalid_input", 2) from None


def call(command: str, inputs: Mapping[str, Any], errors: str = "raise",
         options: Optional[Mapping[str, str]] = None) -> Result:
    """Runs ``command`` of the extension on the broadcast ``inputs`` (None:
    an option not given)."""
    if errors not in _ERRORS:
        raise InvalidInput(f"errors must be 'raise' or 'mask', not {errors!r}",
                           "invalid_input", 2)
    given = {k: _as_float(k, v) for k, v in inputs.items() if v is not None}
    try:
        shape = np.broadcast_shapes(*(a.shape for a in given.values()))
    except ValueError as e:
        raise InvalidInput(f"the inputs do not broadcast together: {e}",
                           "invalid_input", 2) from None
    flat = {k: np.ascontiguousarray(np.broadcast_to(a, shape)).ravel()
            for k, a in given.items()}
    n = int(np.prod(shape, dtype=np.int64))
    try:
        cols = _elastica.table(command, n, flat, dict(options or {}),
                               errors == "raise")
    except ElasticaError as e:
        if e.index is not None and shape != ():
            at = tuple(int(i) for i in np.unravel_index(e.index, shape))
            e.args = (f"{e.message} (at index {at if len(at) > 1 else at[0]})",)
        raise
    return shaped(cols, shape)


def shaped(cols: Any, shape: Tuple[int, ...]) -> Result:
    """The extension's columns as arrays of ``shape`` (masked where an
    element has no value), or as Python scalars (None: no value) for a
    scalar call."""
    out: Result = {}
    for key, kind, data, mask in cols:
        arr = np.array(data, dtype=object) if kind == "s" else np.asarray(data)
        arr = arr.reshape(shape)
        if shape == ():
            out[key] = None if (mask is not None and bool(mask[0])) else arr.item()
        elif mask is not None:
            out[key] = np.ma.MaskedArray(arr, mask=np.asarray(mask).reshape(shape))
        else:
            out[key] = arr
    return out

"""The exceptions of elastica_scale: the command line's errors, by kind.

Every message is the ``elastica`` command line's, word for word (its
option names included: ``--p1 (N, > 0) must be positive``), so that the
documentation of one is the documentation of the other. For an array
input the message ends with the index of the first element that failed.
"""

from __future__ import annotations

from typing import Optional


class ElasticaError(Exception):
    """Any failure of the physics or the instrument.

    Attributes:
        message: the command line's one-line message.
        kind: its machine-readable kind (``invalid_input``,
            ``below_range``, ``over_range``, ``no_fit``, ``timeout``, ...).
        code: the command line's exit code for it (1 to 4).
        index: the flat index of the failed element of an array input,
            else None.
    """

    def __init__(self, message: str, kind: str = "other", code: int = 1,
                 index: Optional[int] = None) -> None:
        super().__init__(message)
        self.message = message
        self.kind = kind
        self.code = code
        self.index = index


class InvalidInput(ElasticaError, ValueError):
    """An input the command line refuses (exit code 2): not a number, out
    of its physical range, a missing reading, a value the device refuses."""


class OutOfRange(ElasticaError):
    """No equilibrium, or readings out of the measuring range (exit code
    3): below the minimum measurable weight, over range, a fit that
    chi-square rejects. The answer is no weight, never a NaN."""


class DeviceError(ElasticaError, OSError):
    """The port or the device (exit code 4): not found, not a device, no
    answer, gone away, closed."""


__all__ = ["ElasticaError", "InvalidInput", "OutOfRange", "DeviceError"]

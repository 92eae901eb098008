"""The instrument from Python, over the host's own link.

The link is the ``elastica`` command line's (Rust, in the extension): the
same request/reply pairing, retry, timeouts and messages, the gateway
when one holds the port. Nothing of the protocol is written again here.
"""

from __future__ import annotations

import json
import warnings
from typing import Any, Dict, Generator, Optional, cast

from . import _elastica


class Instrument:
    """A connection to an elastica arm scale.

    Args:
        port: the serial device (``/dev/ttyACM0``, ``/dev/pts/3``); a port
            a gateway (``elastica serve``) holds is reached through it.
        via: instead of a port, a gateway's URL (``http://127.0.0.1:8421``).
        baud: the serial rate (pty ignore it), default 115200.
        unit: the unit of weights (``g``, ``kg``, ``N``, ...), default the
            device's display unit; the keys carry it (``p2_g``).

    Use it in a ``with`` block, which closes the port::

        with Instrument("/dev/ttyACM0") as scale:
            scale.zero()
            print(scale.reading())
            for r in scale.stream(rate_hz=10, count=50):
                print(r["t_s"], r["p2_g"], r["stable"])

    Raises:
        DeviceError: the port cannot be opened, or the device does not
            answer.
    """

    def __init__(self, port: Optional[str] = None, *, via: Optional[str] = None,
                 baud: int = 115_200, unit: Optional[str] = None) -> None:
        self._link = _elastica.Instrument(port, via, baud, unit)

    # -- lifetime ---------------------------------------------------------

    def close(self) -> None:
        """Stops a running stream and closes the port (twice: no harm)."""
        self._link.close()

    @property
    def closed(self) -> bool:
        """Whether the port is closed."""
        return not self._link.is_open

    def __enter__(self) -> "Instrument":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass

    # -- readings ---------------------------------------------------------

    def reading(self) -> Dict[str, Any]:
        """The present reading, as ``elastica monitor --json`` writes one:
        ``t_s`` (the device's time, s), the net weight ``p2_<unit>`` and
        its ``sigma_<unit>`` and ``repeat_sigma_<unit>`` (None when there
        is no weight), ``stable``, ``status`` (words), ``flags``, and what
        holds the rod (``held_n``, ``limit_n``, ``to_balance_m``)."""
        it = self.stream(rate_hz=100, count=1)
        try:
            return next(it)
        finally:
            it.close()

    def stream(self, rate_hz: int = 10, count: Optional[int] = None
               ) -> Generator[Dict[str, Any], None, None]:
        """Readings at ``rate_hz`` (1 to 1000), as :meth:`reading` gives
        them, ``count`` of them or until the loop ends; the stream stops
        when the iterator is closed or exhausted."""
        self._link.stream_start(int(rate_hz))
        try:
            n = 0
            while count is None or n < count:
                yield _object(self._link.stream_next())
                n += 1
        finally:
            if not self.closed:
                self._link.stream_stop()

    # -- at rest ----------------------------------------------------------

    def zero(self) -> Dict[str, Any]:
        """Zeroes at the present (empty-pan) weight, once the rod is at
        rest (``elastica zero``); the zero taken, in the unit."""
        return _object(self._link.at_rest("zero"))

    def tare(self) -> Dict[str, Any]:
        """Tares the present load (``elastica tare``); the tare taken."""
        return _object(self._link.at_rest("tare"))

    def home(self) -> Dict[str, Any]:
        """Homes the sliding length at the configured end stop
        (``elastica home``)."""
        return _object(self._link.at_rest("home"))

    def status(self) -> Dict[str, Any]:
        """``elastica status --json``: flags, uptime, firmware, build, zero
        and tare, link statistics."""
        return _object(self._link.status())

    # -- configuration ----------------------------------------------------

    def get(self, key: str) -> float:
        """A configuration key's value (``elastica config get``); the keys
        and their units are PROTOCOL.md's table."""
        return self._link.config_get(key)

    def set(self, key: str, value: Any) -> float:
        """Sets a configuration key, persisted on the device (``elastica
        config set``), and returns the value in force. The command line's
        notes (a gravity far from the calibration's, a zero and tare
        cleared by a key that changes the weighing) come as
        ``UserWarning``s."""
        applied, notes = self._link.config_set(key, _text(value))
        for note in notes:
            warnings.warn(note, UserWarning, stacklevel=2)
        return applied

    def config(self) -> Dict[str, float]:
        """Every configuration key and its value (as ``config pull``)."""
        return dict(self._link.config_all())


def _object(text: str) -> Dict[str, Any]:
    """A JSON object the host wrote."""
    return cast(Dict[str, Any], json.loads(text))


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, float):
        return repr(value)
    return str(value)


__all__ = ["Instrument"]

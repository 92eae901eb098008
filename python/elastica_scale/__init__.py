"""elastica_scale: the elastica arm scale from Python.

* The physics on numpy arrays (:mod:`elastica_scale.physics`): the forward
  model, every inversion, the range, the steelyard, the design numbers and
  the deformed shape, through the ``elastica`` command line's own code.
* The instrument (:class:`Instrument`) over the host's serial link or a
  gateway.

Units are in every name and key: N, m, deg, N m^2, m/N. Errors are
:class:`InvalidInput` (a ``ValueError``), :class:`OutOfRange` (no
equilibrium, out of range) and :class:`DeviceError` (an ``OSError``), all
:class:`ElasticaError`, with the command line's messages.
"""

from ._elastica import __version__
from .errors import DeviceError, ElasticaError, InvalidInput, OutOfRange
from .instrument import Instrument
from .physics import (MODES, design, design_point, forward, invert, invert_angles,
                      invert_friction, invert_fused, invert_length,
                      invert_right_arm, invert_stiffness, measuring_range, shape,
                      steelyard)

__all__ = ["__version__", "DeviceError", "ElasticaError", "InvalidInput",
           "OutOfRange", "Instrument", "MODES", "design", "design_point",
           "forward", "invert", "invert_angles", "invert_friction",
           "invert_fused", "invert_length", "invert_right_arm",
           "invert_stiffness", "measuring_range", "shape", "steelyard"]

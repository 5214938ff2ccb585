"""The former name of :mod:`vislight.models.measured_data`, kept for code that imports it.

Every public name of :mod:`vislight.models.measured_data` (the measured materials' data file
and their neural BRDFs) is importable from here too; new code imports that module.
"""

from vislight.models.measured_data import *  # noqa: F403
from vislight.models.measured_data import __all__  # noqa: F401

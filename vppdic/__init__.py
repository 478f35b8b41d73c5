"""vppdic: four-point bending of vacuum-packed particle (VPP) beams, from raw lab data to a report.

Internal units are N, mm, s and MPa (= N/mm^2); strain is dimensionless. See :mod:`vppdic.units`.
"""
from importlib.metadata import PackageNotFoundError, version as _version

from vppdic import kernel_cache as _kernel_cache

try:
    __version__ = _version("vppdic")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

# before any numba kernel is loaded: drop cached kernels compiled from other sources
_kernel_cache.check()

__all__ = ["__version__"]

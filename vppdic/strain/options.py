"""Options of the strain fit and the midspan profiles (docs/design.md §4.4; paper Table III)."""
from __future__ import annotations

import dataclasses
from enum import StrEnum
from typing import ClassVar

from vppdic.options import Options, option


class StrainMeasure(StrEnum):
    SMALL = "small"  #: infinitesimal strain (default)
    GREEN_LAGRANGE = "green-lagrange"


@dataclasses.dataclass(frozen=True)
class StrainOptions(Options):
    """Strain from displacement and midspan profiles (docs/design.md §4.4)."""

    SECTION: ClassVar[str] = "strain"
    window_points: int = option(9, unit="1", minimum=3, odd=True,
                                doc="Local affine strain fit window: N x N grid points, N odd "
                                    "(paper: 9)")
    measure: StrainMeasure = option(StrainMeasure.SMALL, unit="", doc="Strain measure")
    min_valid_fraction: float = option(0.5, unit="1", exclusive_minimum=0, maximum=1,
                                       doc="Fraction of the strain window that must hold valid "
                                           "points, else NaN and a flag")
    band_mm: float = option(20.0, unit="mm", exclusive_minimum=0,
                            doc="Width along the beam axis of the midspan band averaged into "
                                "profiles")
    flat_sigma: float = option(3.0, unit="1", minimum=0,
                               doc="Neutral axis undefined (NaN + FLAT_PROFILE) when the exx(Y) "
                                   "slope is below this many standard deviations")
    min_slope_per_mm: float = option(2.5e-6, unit="1/mm", minimum=0,
                                     doc="Neutral axis undefined when the exx(Y) slope "
                                         "magnitude is below this, whatever the noise")
    mask_edge_subsets: bool = option(True, unit="",
                                     doc="Exclude DIC points whose subset reaches past the beam "
                                         "face edges (+-height/2 about the specimen origin)")

    def check(self) -> None:
        self._require(self.window_points >= 3 and self.window_points % 2 == 1, "window_points",
                      "use an odd window of at least 3 points (paper: 9)")
        self._require(0 < self.min_valid_fraction <= 1, "min_valid_fraction",
                      "use a fraction in (0, 1]")
        self._require(self.band_mm > 0, "band_mm", "use a positive band width in mm")
        self._require(self.flat_sigma >= 0, "flat_sigma", "use a non-negative number of std")
        self._require(self.min_slope_per_mm >= 0, "min_slope_per_mm",
                      "use a non-negative slope in 1/mm (e.g. 2.5e-6)")

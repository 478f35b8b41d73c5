"""Options of the VPPB and JC-p models (paper Sec. III-IV; docs/design.md §4.6)."""
from __future__ import annotations

import dataclasses
from enum import StrEnum
from typing import ClassVar

from vppdic.options import Options, option


class QStarSource(StrEnum):
    TABLE = "table"  #: measured q* of Table IV (default, as the paper)
    MOHR_COULOMB = "mohr-coulomb"  #: Eqs. 13/14 with phi and C


class JcpSolver(StrEnum):
    FIBRE = "fibre"
    FE = "fe"


@dataclasses.dataclass(frozen=True)
class ModelOptions(Options):
    """VPPB and JC-p model options (Sec. III-IV; docs/design.md §4.6)."""

    SECTION: ClassVar[str] = "models"
    vppb_n_nodes: int = option(200, unit="1", minimum=8,
                               doc="VPPB trapezoid integration nodes along the half span")
    q_star_source: QStarSource = option(QStarSource.TABLE, unit="",
                                        doc="Source of the splitting strength q*: Table IV or "
                                            "Eqs. 13/14")
    jcp_solver: JcpSolver = option(JcpSolver.FIBRE, unit="", doc="JC-p structural solver")
    jcp_n_fibres: int = option(200, unit="1", minimum=10,
                               doc="JC-p fibre count through the height")
    jcp_mesh_mm: float = option(3.0, unit="mm", minimum=0.2, maximum=20.0,
                                doc="JC-p FE element size (paper: 3 mm)")
    jcp_prestress: bool = option(False, unit="",
                                 doc="Treat the vacuum as a hydrostatic prestress in JC-p: a "
                                     "sensitivity case (docs/jcp.md)")
    jcp_transition_pc_kPa: float = option(0.0, unit="kPa", minimum=0.0,
                                          doc="JC-p branch transition band: mean compressive "
                                              "stress of the full compression radius (0 and "
                                              "pt = 0: Eq. 32 as printed; pc + pt below the "
                                              "band's stability limit 2 (R- - R+)/3 is warned; "
                                              "docs/jcp.md)")
    jcp_transition_pt_kPa: float = option(0.0, unit="kPa", minimum=0.0,
                                          doc="JC-p branch transition band: mean tensile "
                                              "stress of the full tension radius")
    jcp_fe_viscosity_s: float = option(1.0, unit="s", minimum=0.0,
                                       doc="JC-p FE: Duvaut-Lions relaxation time at materially "
                                           "unstable points (pseudo-time = travel / 10 mm/min; "
                                           "0: inviscid, the curve may end at a fold; "
                                           "docs/jcp.md)")
    n_curve_points: int = option(200, unit="1", minimum=2,
                                 doc="Displacement points of each model curve")

    def check(self) -> None:
        self._require(self.vppb_n_nodes >= 8, "vppb_n_nodes", "use at least 8 integration nodes")
        self._require(self.jcp_n_fibres >= 10, "jcp_n_fibres", "use at least 10 fibres")
        self._require(0.2 <= self.jcp_mesh_mm <= 20, "jcp_mesh_mm",
                      "use an element size between 0.2 and 20 mm (paper: 3 mm)")
        self._require(self.n_curve_points >= 2, "n_curve_points", "use at least 2 points")
        self._require(self.jcp_fe_viscosity_s >= 0, "jcp_fe_viscosity_s",
                      "use a relaxation time >= 0 s (0: inviscid FE)")
        for name in ("jcp_transition_pc_kPa", "jcp_transition_pt_kPa"):
            self._require(getattr(self, name) >= 0, name,
                          "use a mean stress >= 0 kPa (0 and 0: the sharp switch of Eq. 32)")

"""Parameter cards of the VPPB model and the beams (``vppdic/cards/vppb.yaml``, ``vppdic/cards/beams.yaml``).

Loading validates every field (numbers, units, increasing vacuum rows) and raises ``ValueError``
naming the file and the key. The lookups interpolate in vacuum between table rows (documented
in the cards): q* from Table IV through the origin, E = EI_i / I from Table II.
"""
from __future__ import annotations

import dataclasses
import logging
from pathlib import Path

import numpy as np
import yaml

from vppdic import resources
from vppdic.models.vppb import q_star_mohr_coulomb_kPa
from vppdic.units import PRESSURE_TO_KPA, conversion_factor, second_moment_rectangle_mm4

log = logging.getLogger(__name__)

#: Default folder of the cards: the ones shipped in the package (``vppdic/cards/``).
CARDS_DIR = resources.cards_dir()


def _read(path: Path) -> dict:
    if not path.is_file():
        raise ValueError(f"parameter card {path} not found; expected the folder holding "
                         f"vppb.yaml, beams.yaml and jcp.yaml (--cards-dir / --cards, "
                         f"campaign.cards_dir or cards_dir=; default: the cards shipped in "
                         f"vppdic/cards/)")
    with open(path, encoding="utf-8") as fh:
        data = yaml.safe_load(fh)
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping at the top level")
    return data


def _get(data: dict, path: Path, *keys):
    node = data
    for i, key in enumerate(keys):
        if not isinstance(node, dict) or key not in node:
            raise ValueError(f"{path}: missing key {'.'.join(keys[:i + 1])}")
        node = node[key]
    return node


def _number(data, path, *keys, positive=False, nonneg=False) -> float:
    v = _get(data, path, *keys)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
        raise ValueError(f"{path}: {'.'.join(keys)} must be a finite number, got {v!r}")
    if positive and not v > 0:
        raise ValueError(f"{path}: {'.'.join(keys)} must be > 0, got {v!r}")
    if nonneg and not v >= 0:
        raise ValueError(f"{path}: {'.'.join(keys)} must be >= 0, got {v!r}")
    return float(v)


def _rows(data, path, *keys, n=None, positive=True) -> np.ndarray:
    v = _get(data, path, *keys)
    where = f"{path}: {'.'.join(keys)}"
    if not isinstance(v, list) or not v or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
        raise ValueError(f"{where} must be a non-empty list of numbers, got {v!r}")
    arr = np.asarray(v, float)
    if n is not None and arr.size != n:
        raise ValueError(f"{where} must have {n} entries (one per vacuum row), got {arr.size}")
    if positive and not np.all(arr > 0):
        raise ValueError(f"{where} must all be > 0, got {v!r}")
    return arr


def _vacuum_rows(data, path, *keys) -> np.ndarray:
    vac = _rows(data, path, *keys)
    if vac.size < 2 or np.any(np.diff(vac) <= 0):
        raise ValueError(f"{path}: {'.'.join(keys)} must hold >= 2 strictly increasing vacuum "
                         f"levels in kPa, got {vac.tolist()}")
    return vac


@dataclasses.dataclass(frozen=True)
class VppbCard:
    """Table IV: friction angle, cohesion (in kPa after the unit finding), q* rows."""

    phi_deg: float
    cohesion_kPa: float
    mohr_coulomb_path: str
    vacuum_kPa: np.ndarray
    q_star_kPa: np.ndarray
    source: str

    def q_star_table_kPa(self, vacuum_kPa: float) -> float:
        """Table IV q* at a vacuum: linear through (0, 0) and the rows, linear beyond the last."""
        p = _check_vacuum(vacuum_kPa)
        vac = np.concatenate([[0.0], self.vacuum_kPa])
        q = np.concatenate([[0.0], self.q_star_kPa])
        if p <= vac[-1]:
            return float(np.interp(p, vac, q))
        slope = (q[-1] - q[-2]) / (vac[-1] - vac[-2])
        log.warning("vacuum %.1f kPa above Table IV (max %.0f kPa): q* extrapolated linearly",
                    p, vac[-1])
        return float(q[-1] + slope * (p - vac[-1]))

    def q_star_mohr_coulomb_kPa(self, vacuum_kPa: float) -> float:
        """q* from Eq. 13 (or 14, by the card's path) with the card's phi and C."""
        return float(q_star_mohr_coulomb_kPa(_check_vacuum(vacuum_kPa), phi_deg=self.phi_deg,
                                             cohesion_kPa=self.cohesion_kPa,
                                             path=self.mohr_coulomb_path))

    def q_star_kPa_at(self, vacuum_kPa: float, source: str = "table") -> float:
        """q* [kPa] by ``source`` = "table" (Table IV, default) or "mohr-coulomb" (Eqs. 13/14)."""
        if str(source) == "table":
            return self.q_star_table_kPa(vacuum_kPa)
        if str(source) == "mohr-coulomb":
            return self.q_star_mohr_coulomb_kPa(vacuum_kPa)
        raise ValueError(f"q_star source must be 'table' or 'mohr-coulomb', got {source!r}")


@dataclasses.dataclass(frozen=True)
class BeamsCard:
    """Geometry of the paper's beams and Table II stiffnesses (N mm^2)."""

    width_mm: float
    height_mm: float
    length_mm: float
    support_span_mm: float
    load_span_mm: float
    vacuum_kPa: np.ndarray
    EI_i_Nmm2: np.ndarray
    EI_p_Nmm2: np.ndarray
    source: str

    @property
    def I_mm4(self) -> float:
        return second_moment_rectangle_mm4(self.width_mm, self.height_mm)

    def E_MPa_at(self, vacuum_kPa: float) -> float:
        """E = EI_i / I [MPa] at a vacuum: linear in vacuum between rows, linear extrapolation
        from the end rows outside them (warned), floored at a tiny positive value."""
        p = _check_vacuum(vacuum_kPa)
        e = self.EI_i_Nmm2 / self.I_mm4
        vac = self.vacuum_kPa
        if vac[0] <= p <= vac[-1]:
            return float(np.interp(p, vac, e))
        lo = p < vac[0]
        i, j = (0, 1) if lo else (-2, -1)
        log.warning("vacuum %.1f kPa outside Table II (%.0f-%.0f kPa): E extrapolated linearly",
                    p, vac[0], vac[-1])
        value = e[i] + (e[j] - e[i]) / (vac[j] - vac[i]) * (p - vac[i])
        return float(max(value, 1e-6 * e.min()))


def _check_vacuum(vacuum_kPa) -> float:
    p = float(vacuum_kPa)
    if not (np.isfinite(p) and p >= 0):
        raise ValueError(f"vacuum_kPa must be finite and >= 0 (gauge, below ambient), got {p!r}")
    return p


def load_vppb_card(cards_dir: str | Path | None = None) -> VppbCard:
    """Read and validate the VPPB parameter card ``<cards_dir>/vppb.yaml``.

    Parameters
    ----------
    cards_dir : str or Path, optional
        Folder holding ``vppb.yaml``; default: the card shipped in ``vppdic/cards``.

    Returns
    -------
    VppbCard
        phi, cohesion (in kPa whatever the card's unit), Mohr-Coulomb path and the q* rows of
        Table IV.

    Raises
    ------
    ValueError
        Naming the file and the key when the card is missing, incomplete or inconsistent.

    References
    ----------
    "Flexural Models for Vacuum-Packed Particles as a Variable-Stiffness Mechanism in Smart
    Structures", Table IV; docs/design.md §6.3.
    """
    path = Path(cards_dir or CARDS_DIR) / "vppb.yaml"
    data = _read(path)
    phi_unit = str(_get(data, path, "friction_angle", "unit"))
    if phi_unit not in ("deg", "degree", "degrees"):
        raise ValueError(f"{path}: friction_angle.unit must be 'deg', got {phi_unit!r}")
    phi = _number(data, path, "friction_angle", "value", nonneg=True)
    if not phi < 90:
        raise ValueError(f"{path}: friction_angle.value must be below 90 deg, got {phi}")
    c_unit = str(_get(data, path, "cohesion", "unit"))
    cohesion_kPa = _number(data, path, "cohesion", "value", nonneg=True) * conversion_factor(
        c_unit, PRESSURE_TO_KPA, quantity=f"{path}: cohesion pressure")
    mc_path = str(data.get("mohr_coulomb_path", "compression"))
    if mc_path not in ("compression", "extension"):
        raise ValueError(f"{path}: mohr_coulomb_path must be 'compression' (Eq. 13) or "
                         f"'extension' (Eq. 14), got {mc_path!r}")
    q_unit = str(_get(data, path, "q_star", "unit"))
    if q_unit != "kPa":
        raise ValueError(f"{path}: q_star.unit must be 'kPa', got {q_unit!r}")
    vac = _vacuum_rows(data, path, "q_star", "vacuum_kPa")
    q = _rows(data, path, "q_star", "q_star_kPa", n=vac.size)
    return VppbCard(phi, cohesion_kPa, mc_path, vac, q, str(data.get("source", "")).strip())


def load_beams_card(cards_dir: str | Path | None = None) -> BeamsCard:
    """Read and validate the beams card ``<cards_dir>/beams.yaml``.

    Parameters
    ----------
    cards_dir : str or Path, optional
        Folder holding ``beams.yaml``; default: the card shipped in ``vppdic/cards``.

    Returns
    -------
    BeamsCard
        Geometry [mm] and the EI_i / EI_p rows [N mm^2] of Table II per vacuum level.

    Raises
    ------
    ValueError
        Naming the file and the key when the card is missing, incomplete or inconsistent.

    References
    ----------
    "Flexural Models for Vacuum-Packed Particles as a Variable-Stiffness Mechanism in Smart
    Structures", Sec. II.A and Table II (read in N mm^2); docs/design.md §6.1.
    """
    path = Path(cards_dir or CARDS_DIR) / "beams.yaml"
    data = _read(path)
    g = {k: _number(data, path, "geometry", k, positive=(k != "load_span_mm"), nonneg=True)
         for k in ("width_mm", "height_mm", "length_mm", "support_span_mm", "load_span_mm")}
    if not g["load_span_mm"] < g["support_span_mm"] <= g["length_mm"]:
        raise ValueError(f"{path}: geometry needs load_span_mm < support_span_mm <= length_mm")
    unit = str(_get(data, path, "stiffness", "unit"))
    if unit.replace(" ", "").replace("*", "") not in ("Nmm^2", "Nmm2"):
        raise ValueError(f"{path}: stiffness.unit must be 'N mm^2' (Table II's 'MPa' is N mm^2), "
                         f"got {unit!r}")
    vac = _vacuum_rows(data, path, "stiffness", "vacuum_kPa")
    ei_i = _rows(data, path, "stiffness", "EI_i_Nmm2", n=vac.size)
    ei_p = _rows(data, path, "stiffness", "EI_p_Nmm2", n=vac.size)
    return BeamsCard(vacuum_kPa=vac, EI_i_Nmm2=ei_i, EI_p_Nmm2=ei_p,
                     source=str(data.get("source", "")).strip(), **g)

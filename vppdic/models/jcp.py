"""JC-p model facade: load-displacement and midspan profiles from the fibre beam or the FE.

The law (Eqs. 31-33, Table V, the branch rule, the transition band) lives in
:mod:`vppdic.models.jcp_law`; the two structural solvers in :mod:`vppdic.models.fibre`
(plane-section fibre beam) and :mod:`vppdic.models.fe` (2D plane-stress finite elements).
This module only checks the inputs and dispatches; the card (:class:`JcpCard`, Table V) is
passed in by the caller (the models stage reads it from its ``cards_dir``).

Options (all off by default, so that Eq. 32 is used as printed):

* ``prestress``: the vacuum as a hydrostatic prestress, I1 = I1(load) - 3p. A **sensitivity
  case**, not the paper's reading: it pins the neutral axis at the centroid until the bottom
  fibres reach I1 = 0 (the paper reports an upward shift), and it lets the bottom fibres carry
  a net axial tension of up to ~2p (load-induced 3p on top of the -p confinement), which a
  cohesionless grain skeleton can only carry through its membrane. It brackets how much load
  the tensile capacity of the bottom fibres could add (see ``docs/jcp.md``).
* ``transition_kPa = (pc, pt)``: linear blend of the two radii over the mean-stress band
  ``-pc <= I1/3 <= pt`` (as LS-DYNA's tension-compression plasticity material). A band
  narrower than its stability limit ``2 (R- - R+)/3`` at the plastic strain reached is a
  softening (ill-posed) material: :func:`band_warnings` (the models stage stores it in
  ``jcp_warnings``).
"""
from __future__ import annotations

import logging

import numpy as np

from vppdic.models import fe, fibre
from vppdic.models.jcp_law import (  # noqa: F401  (re-exported: the law's public names)
    CARD_PATH, BranchConstants, JcpCard, UniaxialLaw, band_stability_limit_kPa, band_warnings,
    branch_sign, law_constants, load_card, range_warnings, vacuum_mpa, yield_stress,
    yield_stress_derivative)
from vppdic.models.jcp_update import uniaxial_update  # noqa: F401  (re-exported)

log = logging.getLogger(__name__)


def _geometry_checks(width_mm, height_mm, support_span_mm, load_span_mm, length_mm):
    for name, v in (("width_mm", width_mm), ("height_mm", height_mm), ("length_mm", length_mm)):
        if not v > 0:
            raise ValueError(f"{name} must be > 0 mm, got {v}")
    if not support_span_mm <= length_mm:
        raise ValueError(f"support_span_mm ({support_span_mm}) must not exceed length_mm ({length_mm})")


def _displacements(displacement_mm) -> np.ndarray:
    d = np.asarray(displacement_mm, float)
    if np.any(~np.isfinite(d)) or np.any(d < 0):
        raise ValueError("displacement_mm must be finite and >= 0 (crosshead travel in mm)")
    return d


def _solver(solver) -> str:
    s = str(solver)
    if s not in ("fibre", "fe"):
        raise ValueError(f"solver must be 'fibre' or 'fe', got {solver!r}")
    return s


def load_displacement(displacement_mm, *, card: JcpCard, width_mm, height_mm, support_span_mm,
                      load_span_mm, E_MPa, vacuum_kPa, solver="fibre", mesh_mm=3.0,
                      n_fibres=200, prestress=False, transition_kPa=(0.0, 0.0),
                      length_mm=580.0, fe_viscosity_s=fe.DEFAULT_VISCOSITY_S):
    """JC-p four-point load [N] at crosshead (load-point) displacements [mm].

    Parameters
    ----------
    displacement_mm : array_like
        Crosshead travel [mm], >= 0; the result has its shape.
    card : JcpCard
        Table V (:func:`load_card`).
    width_mm, height_mm, support_span_mm, load_span_mm, length_mm : float
        Beam geometry [mm].
    E_MPa : float
        Young's modulus [MPa] (not in Table V: E = EI_i / I of Table II).
    vacuum_kPa : float
        Vacuum [kPa], 0-101.325. Zero vacuum: unjammed grains carry nothing, load 0.
    solver : {"fibre", "fe"}
        Plane-section fibre beam or 2D plane-stress Q4 model (element size ``mesh_mm``,
        point supports/loads on nodes).
    n_fibres : int
        Fibres through the height (fibre solver).
    prestress : bool
        Vacuum as hydrostatic prestress (sensitivity case, module docstring).
    transition_kPa : (float, float)
        Mean stresses (pc, pt) [kPa] of the optional branch transition band; (0, 0): Eq. 32.
    fe_viscosity_s : float
        FE solver: Duvaut-Lions relaxation time [s] of materially unstable points
        (:func:`vppdic.models.fe.solve`); 0 = inviscid.

    Returns
    -------
    numpy.ndarray
        Load [N]; NaN only beyond a displacement the FE solver could not converge
        (logged; the models stage reports it in ``jcp_warnings``).

    References
    ----------
    "Flexural Models for Vacuum-Packed Particles as a Variable-Stiffness Mechanism in Smart
    Structures", Sec. IV, Eqs. 31-33, Table V.
    """
    d = _displacements(displacement_mm)
    _geometry_checks(width_mm, height_mm, support_span_mm, load_span_mm, length_mm)
    solver = _solver(solver)
    vacuum_mpa(vacuum_kPa, card)
    if float(vacuum_kPa) == 0.0:
        log.info("vacuum_kPa = 0: unjammed grains carry no load; returning zeros")
        return np.zeros(d.shape)
    law = UniaxialLaw.at(vacuum_kPa, E_MPa, card=card, prestress=prestress,
                         transition_kPa=transition_kPa)
    geom = dict(width_mm=width_mm, height_mm=height_mm, support_span_mm=support_span_mm,
                load_span_mm=load_span_mm)
    if solver == "fibre":
        return fibre.load_displacement(d, law, n_fibres=n_fibres, **geom)
    res = fe.solve(d, law, mesh_mm=mesh_mm, length_mm=length_mm,
                   poisson_ratio=card.poisson_ratio, viscosity_s=fe_viscosity_s,
                   allow_partial=True, **geom)
    return np.asarray(res["load_N"]).reshape(d.shape)


def midspan_distribution(displacement_mm, *, card: JcpCard, width_mm, height_mm,
                         support_span_mm, load_span_mm, E_MPa, vacuum_kPa, solver="fibre",
                         mesh_mm=3.0, n_fibres=200, prestress=False,
                         transition_kPa=(0.0, 0.0), length_mm=580.0,
                         fe_viscosity_s=fe.DEFAULT_VISCOSITY_S) -> dict:
    """Through-height axial stress and strain at midspan for each displacement (Fig. 22).

    Same parameters as :func:`load_displacement`. Returns ``y_mm`` (n_y, up from mid-height),
    ``stress_MPa`` and ``strain`` (n_disp, n_y; load-induced, compression negative; the
    hydrostatic -p of ``prestress`` is not included), the accumulated plastic strain
    ``plastic_strain`` (n_disp, n_y), ``load_N``, ``curvature_per_mm`` and
    ``neutral_axis_mm`` (n_disp). Zero vacuum: zeros.
    """
    d = np.atleast_1d(_displacements(displacement_mm))
    _geometry_checks(width_mm, height_mm, support_span_mm, load_span_mm, length_mm)
    solver = _solver(solver)
    vacuum_mpa(vacuum_kPa, card)
    if float(vacuum_kPa) == 0.0:
        y = (np.arange(n_fibres) + 0.5) * height_mm / n_fibres - 0.5 * height_mm
        z = np.zeros((d.size, y.size))
        return {"y_mm": y, "stress_MPa": z, "strain": z.copy(), "plastic_strain": z.copy(),
                "load_N": np.zeros(d.size),
                "curvature_per_mm": np.zeros(d.size), "neutral_axis_mm": np.full(d.size, np.nan)}
    law = UniaxialLaw.at(vacuum_kPa, E_MPa, card=card, prestress=prestress,
                         transition_kPa=transition_kPa)
    kw = dict(width_mm=width_mm, height_mm=height_mm, support_span_mm=support_span_mm,
              load_span_mm=load_span_mm)
    if solver == "fibre":
        return fibre.midspan_distribution(d, law, n_fibres=n_fibres, **kw)
    res = fe.solve(d, law, mesh_mm=mesh_mm, length_mm=length_mm,
                   poisson_ratio=card.poisson_ratio, viscosity_s=fe_viscosity_s, midspan=True,
                   allow_partial=True, **kw)
    return res["midspan"]

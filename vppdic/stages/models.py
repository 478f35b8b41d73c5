"""Models stage: VPPB and JC-p load-displacement curves for one test (docs/design.md §1, §4.6).

``results/ingest/<test>.nc`` + the parameter cards -> ``results/models/<test>.nc`` holding, on a
crosshead (load-point) displacement grid from 0 to the test's largest logged displacement
(``n_curve_points`` points):

* ``vppb_load_N`` (paper Sec. III, :mod:`vppdic.models.vppb`) with its constant-region moment,
  curvature, neutral axis (zero bending strain) and midspan deflection;
* ``jcp_load_N`` (paper Sec. IV, :mod:`vppdic.models.jcp`, solver from the config) and the JC-p
  through-height stress/strain at midspan at a few displacements (Fig. 22).

The JC-p card (Table V) is read here, once, from ``cards_dir/jcp.yaml`` (default: the shipped
card) and passed to the core.
Root attribute ``jcp_warnings``: a JSON list of strings (empty when none), e.g. a vacuum outside
the pressure range Table V was fitted on, a transition band narrower than its stability limit
(``jcp_transition_limit_kPa``: 2 (R- - R+)/3 at ``jcp_max_plastic_strain``, the largest
midspan plastic strain of the curve), or a curve that ends early.

Inputs taken from the test: geometry (width, height, length, spans) and the nominal vacuum from
the ingest root attrs. From the cards: E = EI_i / I of Table II at the test's vacuum and q* of
Table IV (or Eq. 13/14), both linear in vacuum between table rows (see ``vppdic/cards/*.yaml``). The
test's own E is not fitted here (the paper uses Table II), so the models stay predictions.
"""
from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import xarray as xr

from vppdic import resources
from vppdic.config import ModelsConfig
from vppdic.io import write_dataset
from vppdic.io.stage_files import check_output_path, open_stage_file
from vppdic.models import cards, jcp, vppb

log = logging.getLogger(__name__)

#: Fractions of the largest displacement at which the JC-p midspan profiles are stored.
PROFILE_FRACTIONS = (0.1, 0.25, 0.5, 0.75, 1.0)
_GEOMETRY = ("width_mm", "height_mm", "length_mm", "support_span_mm", "load_span_mm")


def _test_inputs(ingest: xr.Dataset, ingest_nc) -> dict:
    missing = [k for k in ("test_id", "vacuum_kPa", *_GEOMETRY) if k not in ingest.attrs]
    if missing:
        raise ValueError(f"{ingest_nc}: ingest file lacks root attrs {missing}; re-run ingest")
    if "displacement_mm" not in ingest:
        raise ValueError(f"{ingest_nc}: ingest file has no displacement_mm (load log)")
    d = np.asarray(ingest["displacement_mm"].values, float)
    if not np.isfinite(d).any() or np.nanmax(d) <= 0:
        raise ValueError(f"{ingest_nc}: the load log never moves (max displacement <= 0 mm)")
    out = {k: float(ingest.attrs[k]) for k in ("vacuum_kPa", *_GEOMETRY)}
    out["test_id"] = str(ingest.attrs["test_id"])
    out["max_displacement_mm"] = float(np.nanmax(d))
    return out


def model_curves(t: dict, config: ModelsConfig, cards_dir=None) -> xr.Dataset:
    """Both model curves for test inputs ``t`` (keys as :func:`_test_inputs`) as a Dataset."""
    beams = cards.load_beams_card(cards_dir)
    vcard = cards.load_vppb_card(cards_dir)
    jcard = jcp.load_card(None if cards_dir is None else Path(cards_dir) / "jcp.yaml")
    vac = t["vacuum_kPa"]
    E = beams.E_MPa_at(vac)
    q = vcard.q_star_kPa_at(vac, source=str(config.q_star_source))
    geom = dict(width_mm=t["width_mm"], height_mm=t["height_mm"],
                support_span_mm=t["support_span_mm"], load_span_mm=t["load_span_mm"])
    d = np.linspace(0.0, t["max_displacement_mm"], config.n_curve_points)
    log.info("%s: vacuum %.1f kPa, E = %.4g MPa (Table II), q* = %.4g kPa (%s), d_max %.2f mm",
             t["test_id"], vac, E, q, config.q_star_source, d[-1])

    sec = vppb.make_section(width_mm=t["width_mm"], height_mm=t["height_mm"], E_MPa=E,
                            q_star_kPa=q)
    p_vppb = vppb.load_displacement(d, E_MPa=E, q_star_kPa=q, n_nodes=config.vppb_n_nodes, **geom)
    a = 0.5 * (t["support_span_mm"] - t["load_span_mm"])
    moment = 0.5 * p_vppb * a
    if sec.S_MPa > 0:
        kappa = vppb.curvature_from_moment(moment, sec)
        na = vppb.neutral_axis_mm(moment, sec)
        _da, d_mid = vppb.deflections(moment, sec, support_span_mm=t["support_span_mm"],
                                      load_span_mm=t["load_span_mm"], n_nodes=config.vppb_n_nodes)
        p_u = vppb.ultimate_load_N(sec, support_span_mm=t["support_span_mm"],
                                   load_span_mm=t["load_span_mm"])
    else:
        kappa, na, d_mid, p_u = np.zeros_like(d), np.full_like(d, np.nan), np.zeros_like(d), 0.0

    transition = (config.jcp_transition_pc_kPa, config.jcp_transition_pt_kPa)
    jkw = dict(card=jcard, E_MPa=E, vacuum_kPa=vac, solver=str(config.jcp_solver),
               mesh_mm=config.jcp_mesh_mm, n_fibres=config.jcp_n_fibres,
               prestress=config.jcp_prestress, transition_kPa=transition,
               length_mm=t["length_mm"], fe_viscosity_s=config.jcp_fe_viscosity_s, **geom)
    jcp_warnings = jcp.range_warnings(vac, jcard)
    for w in jcp_warnings:
        log.warning("%s: %s", t["test_id"], w)
    p_jcp = jcp.load_displacement(d, **jkw)
    ends = _curve_end_warning(d, p_jcp, str(config.jcp_solver))
    if ends:
        log.warning("%s: %s", t["test_id"], ends)
        jcp_warnings.append(ends)
    d_prof = np.array([f * d[-1] for f in PROFILE_FRACTIONS])
    prof = jcp.midspan_distribution(d_prof, **jkw)
    eb_max, band_limit, band = _band_check(prof, jcard, vac, E, config.jcp_prestress,
                                           transition)
    for w in band:
        log.warning("%s: %s", t["test_id"], w)
    jcp_warnings += band

    def var(dims, values, units, long_name, **attrs):
        return (dims, np.asarray(values, float), {"units": units, "long_name": long_name, **attrs})

    dim = ("displacement_mm",)
    ds = xr.Dataset(
        {
            "vppb_load_N": var(dim, p_vppb, "N", "VPPB load (paper Sec. III)"),
            "vppb_moment_Nmm": var(dim, moment, "N mm", "VPPB moment between the load points"),
            "vppb_curvature_per_mm": var(dim, kappa, "1/mm", "VPPB curvature between the load points"),
            "vppb_neutral_axis_mm": var(dim, na, "mm", "VPPB zero-bending-strain height, up from "
                                        "mid-height (NaN without strength)"),
            "vppb_midspan_deflection_mm": var(dim, d_mid, "mm", "VPPB midspan deflection"),
            "jcp_load_N": var(dim, p_jcp, "N", f"JC-p load ({config.jcp_solver} solver, Sec. IV)"),
            "jcp_profile_load_N": var(("profile",), prof["load_N"], "N",
                                      "JC-p load at the profile displacements"),
            "jcp_midspan_stress_MPa": var(("profile", "height_mm"), prof["stress_MPa"], "MPa",
                                          "JC-p midspan axial stress (compression negative)"),
            "jcp_midspan_strain": var(("profile", "height_mm"), prof["strain"], "1",
                                      "JC-p midspan axial strain (compression negative)"),
            "jcp_midspan_curvature_per_mm": var(("profile",), prof["curvature_per_mm"], "1/mm",
                                                "JC-p midspan curvature"),
            "jcp_midspan_neutral_axis_mm": var(("profile",), prof["neutral_axis_mm"], "mm",
                                               "JC-p midspan neutral axis, up from mid-height"),
        },
        coords={
            "displacement_mm": ("displacement_mm", d, {
                "units": "mm", "long_name": "crosshead (load-point) displacement"}),
            "profile_displacement_mm": ("profile", d_prof, {
                "units": "mm", "long_name": "displacement of each JC-p midspan profile"}),
            "height_mm": ("height_mm", np.asarray(prof["y_mm"], float), {
                "units": "mm", "long_name": "height up from mid-height (specimen frame y)"}),
        },
    )
    ds.attrs.update({
        "test_id": t["test_id"], "vacuum_kPa": vac, **{k: t[k] for k in _GEOMETRY},
        "deflection_point": "load_point",
        "E_MPa": E, "E_source": "E = EI_i / I, Table II (beams card), linear in vacuum",
        "q_star_kPa": q, "q_star_source": str(config.q_star_source),
        "vppb_n_nodes": config.vppb_n_nodes, "vppb_ultimate_load_N": p_u,
        "jcp_solver": str(config.jcp_solver), "jcp_n_fibres": config.jcp_n_fibres,
        "jcp_mesh_mm": config.jcp_mesh_mm, "jcp_prestress": int(config.jcp_prestress),
        "jcp_fe_viscosity_s": config.jcp_fe_viscosity_s,
        "jcp_transition_kPa": np.asarray(transition, float),
        "jcp_transition_limit_kPa": band_limit,
        "jcp_max_plastic_strain": eb_max,
        "jcp_card_source": jcard.source,
        "jcp_warnings": json.dumps(jcp_warnings),
    })
    return ds


def _band_check(prof, card, vacuum_kPa, E_MPa, prestress, transition):
    """``(ebar, limit, warnings)``: the largest midspan plastic strain of the JC-p profiles,
    the stability limit [kPa] of the transition band there
    (:func:`jcp.band_stability_limit_kPa`) and the warning when the band is narrower (none
    without a band or at zero vacuum)."""
    if float(vacuum_kPa) == 0.0:
        return 0.0, 0.0, []
    law = jcp.UniaxialLaw.at(vacuum_kPa, E_MPa, card=card, prestress=bool(prestress),
                             transition_kPa=transition)
    eb = np.asarray(prof["plastic_strain"], float)
    eb_max = float(np.nanmax(eb)) if np.isfinite(eb).any() else 0.0
    return eb_max, jcp.band_stability_limit_kPa(law, eb_max), jcp.band_warnings(law, eb_max)


def _curve_end_warning(d, load, solver: str) -> str:
    """Message when the JC-p curve ends before the last displacement (NaN beyond), else ''."""
    d, load = np.asarray(d, float), np.asarray(load, float)
    if not np.isnan(load).any():
        return ""
    ok = d[np.isfinite(load)]
    return (f"JC-p ({solver} solver) curve ends at {ok.max() if ok.size else 0.0:g} mm of "
            f"{d.max():g} mm (NaN beyond): points on the branch switch (held on I1 = 0 or inside "
            "a narrow transition band) have an indefinite plane-stress tangent there and the "
            "path folds; give models.jcp_fe_viscosity_s > 0 (Duvaut-Lions regularisation) or "
            "use the fibre solver (docs/jcp.md)")


def run_models(ingest_nc, out_nc, *, config: ModelsConfig, cards_dir=None) -> Path:
    """Write ``out_nc`` with the VPPB and JC-p curves of the test in ``ingest_nc``."""
    check_output_path(out_nc, [ingest_nc], kind="models")
    with open_stage_file(ingest_nc, "ingest") as ingest:
        t = _test_inputs(ingest, ingest_nc)
    ds = model_curves(t, config, cards_dir)
    card_files = [Path(cards_dir or resources.cards_dir()) / n for n in ("vppb.yaml", "beams.yaml", "jcp.yaml")]
    inputs = [str(ingest_nc), *[str(p) for p in card_files if p.is_file()]]
    return write_dataset(ds, out_nc, config={"models": config.to_dict()}, inputs=inputs)

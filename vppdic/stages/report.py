"""Report stage: Eq. 30 errors, Table VI / Table II in HDF5 (+ CSV, Markdown), figures and a
summary page, from every test's ingest, models, stiffness and profiles files (docs/design.md §4.7).

Why longer than 400 lines: besides Table VI it gathers the model-sensitivity and gap
variables and the comparison groups that the same HDF5 file and summary page carry, reading
the per-test files in one pass; splitting the gathering from the writing is the next step if
it grows.
"""
from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import pandas as pd
import xarray as xr

from vppdic import resources
from vppdic.config import ModelsConfig, ReportConfig
from vppdic.io import atomic_path, provenance_attrs
from vppdic.io.stage_files import REPORT, check_output_folder, check_output_path, load_stage_file
from vppdic.report import figures, paper
from vppdic.report import sensitivity as sens
from vppdic.report.campaign_status import (ingest_warnings, status_markdown, usable_tests,
                                           with_status_lines)
from vppdic.report.errors import ErrorCurve, loading_branch, relative_error_curve
from vppdic.report.h5 import write_report
from vppdic.compare.summary import compare_section
from vppdic.report.summary import summary_page
from vppdic.report.stiffness_figures import plot_load_displacement, plot_moment_curvature
from vppdic.report.table_vi import build_table_vi, markdown_table, table_vi_rows
from vppdic.models.cards import load_beams_card
from vppdic.stages.stiffness import table_ii as stiffness_table_ii

log = logging.getLogger(__name__)

#: Displacement at which the JC-p reproduction gap is measured [mm] (end of loading)
GAP_AT_MM = 90.0
#: Multipliers of E = EI_i / I for the JC-p gap: the gap is not a matter of the modulus
GAP_E_SCALES = (0.5, 1.0, 2.0, 4.0)

#: model name in the report -> variable of results/models/<test>.nc
MODEL_VARIABLES = {"VPPB": "vppb_load_N", "JC-p": "jcp_load_N"}
KINEMATICS = ("frame_load_N", "neutral_axis_mm", "thinning_edges_mm", "thinning_integral_mm",
              "curvature_per_mm")
UNITS = {"frame_load_N": "N", "neutral_axis_mm": "mm", "thinning_edges_mm": "mm",
         "thinning_integral_mm": "mm", "curvature_per_mm": "1/mm"}


def _write_text(path: Path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def _stiffness_rows(stiffness: Sequence[xr.Dataset], test_ids: Sequence[str],
                    vacuum: Mapping[str, float]) -> list[dict[str, Any]]:
    rows = []
    for test, ds in zip(test_ids, stiffness):
        row: dict[str, Any] = {"test_id": test, "vacuum_kPa": vacuum[test]}
        for name, var in ds.data_vars.items():
            if name.startswith("EI_") and var.ndim == 0:
                row[name] = float(var.values)
        rows.append(row)
    return rows


def run_report(ingest_files: Sequence[str], model_files: Sequence[str],
               stiffness_files: Sequence[str], profile_files: Sequence[str], out_h5: str, *,
               config: ReportConfig, figures_dir: str = "results/figures",
               cards_dir: str | None = None, full_config: Mapping[str, Any] | None = None,
               compare_files: Sequence[str] = (),
               failures: Sequence[Mapping[str, Any]] = ()) -> None:
    """Build the Table VI report. Lists are aligned: item k of each belongs to one test.
    ``compare_files`` (``results/compare/<test>.nc`` of the tests with DaVis fields) add a
    comparison section to the summary page.

    ``failures``: tests left out before the report (entries with ``test_id``, ``folder``,
    ``stage``, ``message``); tests whose log gives no error curve are added to them. They are
    listed at the top of ``index.md`` and in the root attributes ``failed_tests_json`` /
    ``n_failed_tests`` of the HDF5 file; Table VI and Table II count only the tests used
    (``tests_used_json``). Plausibility warnings of the ingest go to ``warnings_json``."""
    inputs = [*ingest_files, *model_files, *stiffness_files, *profile_files, *compare_files]
    check_output_path(out_h5, inputs, kind=REPORT)
    check_output_folder(figures_dir, ingest_files)
    if not (len(ingest_files) == len(model_files) == len(stiffness_files) == len(profile_files)):
        raise ValueError("run_report: ingest, model, stiffness and profile lists differ in length")
    failures = list(failures)
    if not ingest_files:
        raise ValueError("run_report: no tests to report; check campaign in the config"
                         + "".join(f"\n{f['test_id']}: {f['message']}" for f in failures))
    cards_dir = Path(cards_dir or resources.cards_dir())
    out_dir = Path(out_h5).parent
    fig_dir = Path(figures_dir)
    ingests = [load_stage_file(p, "ingest") for p in ingest_files]
    keep, unusable = usable_tests(ingests, config)
    failures += unusable
    if not keep:
        raise ValueError("run_report: no test is usable for Table VI:"
                         + "".join(f"\n{f['test_id']}: {f['message']}" for f in failures))
    ingest_files, model_files, stiffness_files, profile_files = (
        [lst[k] for k in keep] for lst in (ingest_files, model_files, stiffness_files, profile_files))
    ingests = [ingests[k] for k in keep]
    test_ids = [str(ds.attrs["test_id"]) for ds in ingests]
    vacuum = {t: float(ds.attrs["vacuum_kPa"]) for t, ds in zip(test_ids, ingests)}
    warnings = ingest_warnings(ingests)

    curves: dict[tuple[str, str], ErrorCurve] = {}
    overlay, groups, gattrs = [], {}, {}
    jcp_warnings: dict[str, list[str]] = {}
    for test, ing, mpath in zip(test_ids, ingests, model_files):
        mod = load_stage_file(mpath, "models")
        jcp_warnings[test] = model_warnings(mod)
        d_t, p_t = loading_branch(ing["displacement_mm"].values, ing["load_N"].values)
        entry = {"test_id": test, "vacuum_kPa": vacuum[test], "displacement_mm": d_t,
                 "load_N": p_t, "model_curves": {}}
        tgroup: dict[str, Any] = {}
        for model, var in MODEL_VARIABLES.items():
            if var not in mod:
                continue
            dm, pm = mod["displacement_mm"].values, mod[var].values
            entry["model_curves"][model] = (dm, pm)
            c = relative_error_curve(ing["displacement_mm"].values, ing["load_N"].values, dm, pm,
                                     threshold_mm=config.threshold_mm,
                                     threshold_fraction_of_peak=config.threshold_fraction_of_peak,
                                     n_points=config.n_grid_points)
            curves[(model, test)] = c
            tgroup["displacement_mm"] = (c.displacement_mm, "mm", "crosshead displacement (Eq. 30 grid)")
            tgroup["test_load_N"] = (c.test_load_N, "N", "test load on the grid")
            key = model.lower().replace("-", "")
            tgroup[f"{key}_load_N"] = (c.model_load_N, "N", f"{model} load on the grid")
            tgroup[f"{key}_error_pct"] = (100 * c.relative_error, "%", f"{model} Eq. 30 error E_r")
        overlay.append(entry)
        groups[f"tests/{test}"] = tgroup
        gattrs[f"tests/{test}"] = {"vacuum_kPa": vacuum[test],
                                   "jcp_warnings_json": json.dumps(jcp_warnings[test]),
                                   "error_start_mm": min((c.start_mm for (m, t), c in curves.items()
                                                          if t == test), default=np.nan)}
    if not curves:
        raise ValueError("run_report: the model files hold no model curves "
                         f"(expected variables {sorted(MODEL_VARIABLES.values())})")
    table = build_table_vi(curves, vacuum)
    groups["table_vi"] = {
        "model": (np.array(table.models, dtype=object), "1", "model"),
        "vacuum_kPa": (table.vacuum_kPa, "kPa", "nominal vacuum level"),
        "average_error_pct": (table.average_error_pct, "%", "average |E_r| (Table VI), mean over tests"),
        "maximum_error_pct": (table.maximum_error_pct, "%", "maximum |E_r| (Table VI), mean over tests"),
        "average_error_std_pct": (table.average_error_std_pct, "%", "spread of average |E_r| over tests"),
        "maximum_error_std_pct": (table.maximum_error_std_pct, "%", "spread of maximum |E_r| over tests"),
        "worst_maximum_error_pct": (table.worst_maximum_error_pct, "%", "largest maximum |E_r| of any test"),
        "rms_over_peak_pct": (table.rms_over_peak_pct, "%", "RMS load error / peak test load"),
        "n_tests": (table.n_tests, "1", "tests at this level"),
    }
    stiff_rows = _stiffness_rows([load_stage_file(p, "stiffness") for p in stiffness_files],
                                 test_ids, vacuum)
    for entry, ing, row in zip(overlay, ingests, stiff_rows):
        entry["end_tangent_fraction"] = end_tangent_fraction(
            entry["displacement_mm"], entry["load_N"], row.get("EI_i_ld_Nmm2", np.nan),
            float(ing.attrs["support_span_mm"]), float(ing.attrs["load_span_mm"]))
    table_ii = _single_test_spread_zero(stiffness_table_ii(stiffness_files).reset_index())
    groups["table_ii"] = {c: (table_ii[c].to_numpy(dtype=float, copy=True),
                              "kPa" if c == "vacuum_kPa" else
                              ("1" if c == "n_tests" or c.endswith("_n") else "N mm^2"), c)
                          for c in table_ii.columns}
    if stiff_rows:
        sdf = pd.DataFrame(stiff_rows)
        groups["table_ii_per_test"] = {
            c: (sdf[c].to_numpy(copy=True).astype(object if c == "test_id" else float),
                "kPa" if c == "vacuum_kPa" else ("1" if c == "test_id" else "N mm^2"), c)
            for c in sdf.columns}
    kin: dict[str, dict[str, np.ndarray]] = {}
    for test, ppath in zip(test_ids, profile_files):
        prof = load_stage_file(ppath, "profiles")
        k = {v: prof[v].values for v in KINEMATICS if v in prof}
        if len(k) == len(KINEMATICS):
            kin[test] = k
            groups[f"kinematics/{test}"] = {v: (k[v], UNITS[v], prof[v].attrs.get("long_name", v))
                                            for v in KINEMATICS}
    cards = {}
    for name in (*resources.CARD_NAMES, "paper_tables"):
        card = cards_dir / f"{name}.yaml"
        if card.is_file():
            cards[f"{name}_yaml"] = (np.array([card.read_text()], dtype=object), "1", f"card {card}")
    pcard = cards_dir / "paper_tables.yaml"
    if cards:
        groups["cards"] = cards
    models_cfg = ModelsConfig.from_mapping(dict((full_config or {}).get("models", {})))
    options, sensitivity, gap = {"span": float("nan"), "reading": "secant"}, None, {}
    if (Path(cards_dir) / "beams.yaml").is_file():
        options, sensitivity, gap = sensitivity_and_gap(config, models_cfg, cards_dir)
        groups["sensitivity"] = sens.sensitivity_variables(sensitivity)
        groups["sensitivity/jcp_gap"] = gap_variables(gap)
        groups["sensitivity/law_exponent"] = gap["law_exponent"]
        gattrs.update(sensitivity_attrs(options))
    else:
        log.warning("no beam card in %s: no /sensitivity/ group", cards_dir)
    ptables = paper.load_paper_tables(cards_dir) if pcard.is_file() else None
    rows = table_vi_rows(table)
    vi_cmp, ii_cmp = [], []
    if ptables is not None:
        vi_cmp = paper.table_vi_comparison(rows, ptables)
        ii_cmp = paper.table_ii_comparison(
            table_ii["vacuum_kPa"].to_numpy(), _column(table_ii, "EI_i_ld_mean_Nmm2"),
            _column(table_ii, "EI_p_ld_mean_Nmm2"), _column(table_ii, "EI_p_secant_ld_mean_Nmm2"),
            ptables, options["reading"])
        groups.update(comparison_groups(vi_cmp, ii_cmp))
        gattrs["paper"] = {"source": ptables.source, "ei_p_reading_compared": options["reading"],
                           "difference": "this campaign minus the paper: percentage points "
                                         "(Table VI), percent of the paper's value (Table II)"}
    gattrs["table_vi"] = {"jcp_warnings_json": json.dumps(jcp_warnings)}
    gattrs["table_ii"] = {"ei_p_reading_compared_with_paper": options["reading"],
                          "std_rule": "sample std over repeats, 0 for a single test (as /table_vi/)"}
    inputs = [*ingest_files, *model_files, *stiffness_files, *profile_files]
    root = provenance_attrs(full_config or {"report": config.to_dict()}, inputs)
    root["jcp_warnings_json"] = json.dumps(jcp_warnings)
    root.update({"failed_tests_json": json.dumps(failures, sort_keys=True),
                 "n_failed_tests": str(len(failures)),
                 "tests_used_json": json.dumps(test_ids),
                 "warnings_json": json.dumps(warnings, sort_keys=True)})
    write_report(out_h5, groups, root, gattrs)

    _write_text(out_dir / "table_vi.csv", pd.DataFrame(rows).to_csv(index=False))
    _write_text(out_dir / "table_ii.csv", table_ii.to_csv(index=False))
    md = markdown_table(rows, [("model", "Model", "s"), ("vacuum_kPa", "Vacuum (kPa)", "g"),
                               ("average_error_pct", "Average error (%)", ".1f"),
                               ("maximum_error_pct", "Maximum error (%)", ".1f"),
                               ("rms_over_peak_pct", "RMS/peak (%)", ".1f"),
                               ("n_tests", "Tests", "d")])
    _write_text(out_dir / "table_vi.md", "# Table VI (Eq. 30 errors)\n\n" + md)

    figures.plot_model_overlays(fig_dir / "load_displacement_models.png", overlay, list(MODEL_VARIABLES))
    if sensitivity is not None:
        figures.plot_sensitivity(fig_dir / "sensitivity_span_reading.png", sensitivity, ptables)
    figures.plot_error_curves(fig_dir / "error_along_deformation.png", curves, vacuum)
    plot_load_displacement(stiffness_files, fig_dir / "load_displacement.png",
                           title="Load-displacement with EI_i / EI_p tangents (dashed) and "
                                 "the EI_p secant (dotted) (Fig. 3)")
    plot_moment_curvature(stiffness_files, fig_dir / "moment_curvature.png",
                          title="Moment-curvature from DIC (Fig. 4)")
    if kin:
        figures.plot_kinematics_vs_load(fig_dir / "neutral_axis_thinning.png", kin, vacuum)
    extra = {"table_vi_vs_paper": vi_cmp, "table_ii_vs_paper": ii_cmp, "reading": options["reading"],
             "span": options["span"], "sensitivity": sensitivity, "gap": gap,
             "jcp_warnings": jcp_warnings, "source": ptables.source if ptables else "",
             "end_tangent": {e["test_id"]: e.get("end_tangent_fraction", np.nan) for e in overlay},
             "worst_points": worst_points(curves)}
    _write_text(out_dir / "index.md", with_status_lines(
        summary_page(md, table_ii, fig_dir, out_dir, test_ids, extra, gap_at_mm=GAP_AT_MM)
        + compare_section(compare_files, fig_dir, out_dir),
        status_markdown(failures, warnings, test_ids)))
    log.info("report: %d tests, %d error curves -> %s", len(test_ids), len(curves), out_h5)


def worst_points(curves: Mapping[tuple[str, str], ErrorCurve]) -> list[dict[str, Any]]:
    """Where each model's largest |E_r| sits on each test: displacement [mm] and signed error [%]."""
    out = []
    for (model, test), c in sorted(curves.items()):
        k = int(np.argmax(np.abs(c.relative_error)))
        out.append({"model": model, "test_id": test, "at_mm": float(c.displacement_mm[k]),
                    "error_pct": float(100 * c.relative_error[k])})
    return out


def end_tangent_fraction(d, p, EI_i_Nmm2: float, support_span_mm: float, load_span_mm: float,
                         window_mm: float = 5.0) -> float:
    """Slope of the last ``window_mm`` of the loading branch over the initial slope (from
    EI_i with the elastic four-point formula): below 0.1 the curve plateaus."""
    from vppdic.mechanics.fourpoint import ei_from_load_point_slope, shear_span_mm

    d, p = np.asarray(d, float), np.asarray(p, float)
    sel = d >= d[-1] - window_mm
    if sel.sum() < 3 or not np.isfinite(EI_i_Nmm2) or EI_i_Nmm2 <= 0:
        return float("nan")
    k_end = float(np.polyfit(d[sel], p[sel], 1)[0])
    a = shear_span_mm(support_span_mm, load_span_mm)
    return float(ei_from_load_point_slope(k_end, support_span_mm, a)) / EI_i_Nmm2


def sensitivity_and_gap(config: ReportConfig, models_cfg: ModelsConfig, cards_dir):
    """(beam-card options, :class:`Sensitivity`, JC-p gap) from the cards and model options."""
    options = beam_card_options(cards_dir)
    loads = model_loads_function(models_cfg, cards_dir)
    beams = load_beams_card(cards_dir)
    s = sens.compute_sensitivity(
        beams.vacuum_kPa, beams.EI_i_Nmm2, beams.EI_p_Nmm2, options["spans"], loads,
        threshold_mm=config.threshold_mm, threshold_fraction_of_peak=config.threshold_fraction_of_peak,
        n_points=config.n_grid_points)
    gap = jcp_gap(s, beams, models_cfg, options, cards_dir)
    gap["law_exponent"] = sens.exponent_sensitivity(
        beams.vacuum_kPa, beams.EI_i_Nmm2, beams.EI_p_Nmm2, options["span"], options["reading"],
        loads, threshold_mm=config.threshold_mm,
        threshold_fraction_of_peak=config.threshold_fraction_of_peak, n_points=config.n_grid_points)
    return options, s, gap


def sensitivity_attrs(options: Mapping[str, Any]) -> dict[str, dict]:
    return {"sensitivity": {
                "dims": "support_span_mm, ei_p_reading, model, vacuum_kPa",
                "method": "virtual quarter-point load logs (saturating law calibrated to Table II "
                          "under each reading, 10 mm/min to 90 mm at 5 Hz, no noise, no images) "
                          "against the model curves of the models stage's options; Eq. 30 as in "
                          "/table_vi/",
                "card_support_span_mm": options["span"], "card_ei_p_reading": options["reading"]},
            "sensitivity/jcp_gap": {"support_span_mm": options["span"],
                                    "ei_p_reading": options["reading"], "at_mm": GAP_AT_MM},
            "sensitivity/law_exponent": {"support_span_mm": options["span"],
                                         "ei_p_reading": options["reading"],
                                         "dims": "law_exponent, model, vacuum_kPa"}}


def model_warnings(models_ds: xr.Dataset) -> list[str]:
    """The ``jcp_warnings`` root attribute of a models file (JSON list of strings); [] if the
    file has none (older model files)."""
    raw = models_ds.attrs.get("jcp_warnings")
    if raw is None:
        return []
    try:
        value = json.loads(raw) if isinstance(raw, str) else list(raw)
    except (TypeError, ValueError):
        return [str(raw)]
    return [str(w) for w in value] if isinstance(value, list) else [str(value)]


def beam_card_options(cards_dir) -> dict[str, Any]:
    """Span, candidate spans and EI_p reading stated in ``<cards_dir>/beams.yaml``."""
    import yaml

    path = Path(cards_dir) / "beams.yaml"
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    g = data.get("geometry", {})
    span = float(g["support_span_mm"])
    spans = sorted({float(x) for x in g.get("support_span_candidates_mm", [span])} | {span})
    reading = str(data.get("stiffness", {}).get("EI_p_reading", "secant"))
    if reading not in ("secant", "tangent"):
        raise ValueError(f"{path}: stiffness.EI_p_reading must be 'secant' or 'tangent', got {reading!r}")
    return {"span": span, "spans": spans, "reading": reading}


def model_loads_function(models_cfg: ModelsConfig, cards_dir) -> sens.ModelLoads:
    """model_loads(L, load span, vacuum, d_max) -> {model: (d, P)} from the models stage's
    :func:`vppdic.stages.models.model_curves` with the run's model options."""
    from vppdic.stages.models import model_curves

    beams = load_beams_card(cards_dir)
    cache: dict[tuple, dict] = {}

    def loads(L, ls, vac, d_max):
        key = (float(L), float(ls), float(vac), float(d_max))
        if key not in cache:
            cache[key] = _loads(*key)
        return cache[key]

    def _loads(L, ls, vac, d_max):
        t = {"test_id": f"virtual-L{L:g}-{vac:g}kPa", "vacuum_kPa": vac, "width_mm": beams.width_mm,
             "height_mm": beams.height_mm, "length_mm": max(beams.length_mm, L),
             "support_span_mm": L, "load_span_mm": ls, "max_displacement_mm": d_max}
        ds = model_curves(t, models_cfg, cards_dir)
        d = ds["displacement_mm"].values
        return {m: (d, ds[v].values) for m, v in MODEL_VARIABLES.items() if v in ds}

    return loads


def jcp_gap(s: sens.Sensitivity, beams, models_cfg: ModelsConfig,
            options: Mapping[str, Any], cards_dir=None) -> dict[str, np.ndarray]:
    """JC-p (Table V as published) load at GAP_AT_MM over the virtual beam's, per vacuum, for E
    scaled by GAP_E_SCALES, at the card's span and reading; VPPB's ratio beside it."""
    from vppdic.models import jcp

    card = jcp.load_card(None if cards_dir is None else Path(cards_dir) / "jcp.yaml")
    i = int(np.argmin(np.abs(s.support_span_mm - options["span"])))
    j = s.ei_p_reading.index(options["reading"])
    beam = s.beam_end_load_N[i, j]
    L = float(s.support_span_mm[i])
    ratio = np.zeros((len(GAP_E_SCALES), s.vacuum_kPa.size))
    for k, v in enumerate(s.vacuum_kPa):
        for e, scale in enumerate(GAP_E_SCALES):
            p = jcp.load_displacement(
                np.array([0.0, GAP_AT_MM]), card=card, width_mm=beams.width_mm, height_mm=beams.height_mm,
                support_span_mm=L, load_span_mm=0.5 * L, E_MPa=scale * beams.E_MPa_at(float(v)),
                vacuum_kPa=float(v), solver=str(models_cfg.jcp_solver), mesh_mm=models_cfg.jcp_mesh_mm,
                n_fibres=models_cfg.jcp_n_fibres, prestress=models_cfg.jcp_prestress,
                transition_kPa=(models_cfg.jcp_transition_pc_kPa,
                                models_cfg.jcp_transition_pt_kPa),
                length_mm=max(beams.length_mm, L), fe_viscosity_s=models_cfg.jcp_fe_viscosity_s)
            ratio[e, k] = float(p[-1]) / beam[k]
    out = {"vacuum_kPa": s.vacuum_kPa, "E_scale": np.asarray(GAP_E_SCALES, float),
           "beam_load_N": beam, "jcp_over_beam": ratio,
           "tension_yield_kPa": np.array([1e3 * jcp.law_constants(float(v), "+", card=card)[0]
                                          for v in s.vacuum_kPa]),
           "compression_yield_kPa": np.array([1e3 * jcp.law_constants(float(v), "-", card=card)[0]
                                              for v in s.vacuum_kPa])}
    if "VPPB" in s.models:
        out["vppb_over_beam"] = s.model_end_load_N[i, s.models.index("VPPB")] / beam
    return out


def gap_variables(gap: Mapping[str, np.ndarray]) -> dict[str, tuple]:
    at = f"{GAP_AT_MM:g} mm"
    names = {"vacuum_kPa": ("kPa", "Table II vacuum level"),
             "E_scale": ("1", "multiplier of E = EI_i / I given to JC-p"),
             "beam_load_N": ("N", f"virtual beam load at {at}"),
             "jcp_over_beam": ("1", f"JC-p load / virtual beam load at {at} [E_scale, vacuum_kPa]"),
             "vppb_over_beam": ("1", f"VPPB load / virtual beam load at {at} [vacuum_kPa]"),
             "tension_yield_kPa": ("kPa", "JC-p initial yield stress, tension branch (Table V)"),
             "compression_yield_kPa": ("kPa", "JC-p initial yield stress, compression branch (Table V)")}
    return {k: (v, *names[k]) for k, v in gap.items() if k in names}


def _column(df: pd.DataFrame, name: str) -> np.ndarray:
    return df[name].to_numpy(dtype=float) if name in df else np.full(len(df), np.nan)


def _single_test_spread_zero(table_ii: pd.DataFrame) -> pd.DataFrame:
    """Spread columns of Table II: 0 where one OK fit makes the level (as Table VI does)."""
    out = table_ii.copy()
    for c in [c for c in out.columns if c.endswith("_std_Nmm2")]:
        n = out[c.replace("_std_Nmm2", "_n")]
        out.loc[n == 1, c] = 0.0
    return out


def comparison_groups(vi_cmp: list[dict], ii_cmp: list[dict]) -> dict[str, dict]:
    """``/paper/table_vi`` and ``/paper/table_ii``: this campaign beside the paper."""
    units = {"model": "1", "vacuum_kPa": "kPa"}
    groups = {}
    for name, rows in (("paper/table_vi", vi_cmp), ("paper/table_ii", ii_cmp)):
        if not rows:
            continue
        g = {}
        for key in rows[0]:
            vals = [r[key] for r in rows]
            unit = units.get(key, "N mm^2" if key.endswith("_Nmm2") else
                             "%" if key.endswith("_pct") else "percentage points")
            g[key] = (np.array(vals, dtype=object if key == "model" else float), unit, key)
        groups[name] = g
    return groups

"""What accuracy costs in time (docs/design.md §4.8, docs/accuracy.md): measured trade-off studies on scenes
with exact truth, written to ``results/bench/accuracy_cost.h5`` and a Pareto figure.

    vppdic bench accuracy-cost [--out H5] [--figure PNG] [--threads 2] [--repeats 3] [--quick]

Studies (one factor varied at a time around the project default, which is marked):
- ``dic_noise0.7`` / ``dic_noise1.4`` (sinusoid, period 240 px): subset 15-41 px, step 4-16 px, interpolation, shape
  function (zero / affine / quadratic), presmoothing -> RMS vector displacement error [px] vs
  time per frame; also strain
  error, points solved and points/s.
- ``strain_window``: strain window 5-15 points -> RMS exx/eyy/exy error vs time, VSG [px].
- ``vppb_nodes``: integration nodes -> max relative load error vs the closed form vs time.
- ``jcp_fibres`` and ``jcp_fe_mesh``: fibre count and FE element size -> max relative load
  error against the finest model vs time; the fibre model is also compared with the finest FE.
"""
from __future__ import annotations

import argparse
import logging
import sys

import numpy as np

from vppdic.bench.tradeoff import (Setting, Study, machine_description, plot_study, study_groups,
                                   summary_rows, time_repeated)

log = logging.getLogger(__name__)

DIC_DEFAULT = dict(subset=25, step=8, interpolation="bspline3", shape_function="affine",
                   presmoothing="gaussian5")
#: one-factor-at-a-time variations of the DIC default
DIC_VARIATIONS = ([("subset", s) for s in (15, 19, 31, 41)] + [("step", s) for s in (4, 12, 16)]
                  + [("interpolation", i) for i in ("bilinear", "bicubic")]
                  + [("shape_function", "zero"), ("shape_function", "quadratic")]
                  + [("presmoothing", p) for p in ("none", "gaussian3")])


def _dic_scene(noise_pct: float, size_px: int):
    """A sinusoidal-plus-stretch field with sub-pixel content and known strain."""
    from vppdic.synth import Scene

    return Scene({"name": f"bench-dic-{noise_pct}", "seed": 7,
                  "camera": {"width_px": size_px, "height_px": size_px, "pixel_size_mm": 0.05,
                             "bit_depth": 8, "frame_rate_Hz": 1.0, "n_frames": 2},
                  "speckle": {"mean_radius_px": 2.75, "area_fraction": 0.5, "supersampling": 4},
                  "deformation": {"kind": "sinusoid", "amplitude_px": 0.5, "period_px": 240,
                                  "direction": "x", "component": "v"},
                  "effects": [{"kind": "noise", "percent_of_range": noise_pct}]})


def _dic_study(noise_pct: float, *, threads: int, repeats: int, size_px: int) -> Study:
    from vppdic.dic import correlate

    scene = _dic_scene(noise_pct, size_px)
    ref, cur = scene.render_frame(0), scene.render_frame(1)
    study = Study(f"dic_noise{noise_pct:g}", "RMS displacement error", "px",
                  notes=f"sinusoid v, period 240 px, amplitude 0.5 px, {size_px}^2 px, "
                        f"noise {noise_pct}% of range; one factor varied at a time")
    for key, value in [(None, None), *DIC_VARIATIONS]:
        params = dict(DIC_DEFAULT)
        if key is not None:
            params[key] = value
        label = "default" if key is None else f"{key}={value}"
        med, iqr, ds = time_repeated(lambda: correlate(ref, cur, threads=threads, **params),
                                     repeats=repeats)
        ok = ds["status"].values == 0
        yy, xx = np.meshgrid(ds["y"].values, ds["x"].values, indexing="ij")
        ut, vt = scene.truth_displacement(1, xx, yy)
        err = np.hypot(ds["u"].values - ut, ds["v"].values - vt)[ok]
        extra = {"points_solved_1": float(ok.sum()), "points_per_s_1/s": ok.sum() / med}
        if "vy" in ds and (key != "shape_function" or value == "quadratic"):
            g = scene.truth_gradient(1, xx, yy)
            extra["gradient_rms_error_1"] = float(np.sqrt(np.mean(
                (ds["vx"].values - g[2])[ok] ** 2)))
        study.settings.append(Setting(label, params, float(np.sqrt(np.mean(err**2))), med, iqr,
                                      extra, is_default=key is None))
        log.info("%s %s: %.4g px, %.3g s", study.name, label, study.settings[-1].error, med)
    return study


def _strain_study(*, threads: int, repeats: int, size_px: int) -> Study:
    from vppdic.dic import correlate
    from vppdic.strain import strain_field

    scene = _dic_scene(0.7, size_px)
    disp = correlate(scene.render_frame(0), scene.render_frame(1), threads=threads, **DIC_DEFAULT)
    yy, xx = np.meshgrid(disp["y"].values, disp["x"].values, indexing="ij")
    exx_t, eyy_t, exy_t = scene.truth_strain(1, xx, yy)
    study = Study("strain_window", "RMS strain error", "1",
                  notes="9x9 default; DIC displacements of the 0.7% sinusoid scene")
    for w in (5, 7, 9, 11, 13, 15):
        med, iqr, st = time_repeated(lambda: strain_field(disp, window=w), repeats=repeats)
        err = np.sqrt(np.nanmean((st["exx"].values - exx_t) ** 2 + (st["eyy"].values - eyy_t) ** 2
                                 + (st["exy"].values - exy_t) ** 2))
        study.settings.append(Setting(f"window={w}", {"window": w}, float(err), med, iqr,
                                      {"vsg_px": float((w - 1) * DIC_DEFAULT["step"] + DIC_DEFAULT["subset"])},
                                      is_default=w == 9))
    return study


BEAM = dict(width_mm=120.0, height_mm=40.0, support_span_mm=480.0, load_span_mm=240.0)


def _vppb_study(*, repeats: int) -> Study:
    from vppdic.models import vppb

    d = np.linspace(0.0, 90.0, 200)
    kw = dict(BEAM, E_MPa=6.8e6 / 6.4e5, q_star_kPa=63.0)
    ref = vppb.load_displacement(d, method="closed", **kw)
    study = Study("vppb_nodes", "max relative load error", "1",
                  notes="200-point curve 0-90 mm at 91 kPa; reference: closed-form deflection")
    for n in (8, 16, 32, 64, 128, 200, 400, 800):
        med, iqr, p = time_repeated(lambda: vppb.load_displacement(d, n_nodes=n, **kw),
                                    repeats=max(repeats, 5))
        err = float(np.max(np.abs(p[1:] - ref[1:]) / ref[1:]))
        study.settings.append(Setting(f"nodes={n}", {"n_nodes": n}, err, med, iqr,
                                      is_default=n == 200))
    return study


def _jcp_studies(*, repeats: int, quick: bool) -> list[Study]:
    from vppdic.models import jcp

    d = np.array([10.0, 30.0, 60.0, 90.0])
    kw = dict(BEAM, card=jcp.load_card(), E_MPa=6.8e6 / 6.4e5, vacuum_kPa=91.0)
    ref_f = jcp.load_displacement(d, n_fibres=3200, **kw)
    fib = Study("jcp_fibres", "max relative load error vs 3200 fibres", "1",
                notes="loads at 10/30/60/90 mm, 91 kPa")
    for n in (10, 25, 50, 100, 200, 400, 800):
        med, iqr, p = time_repeated(lambda: jcp.load_displacement(d, n_fibres=n, **kw),
                                    repeats=repeats)
        fib.settings.append(Setting(f"fibres={n}", {"n_fibres": n},
                                    float(np.max(np.abs(p / ref_f - 1))), med, iqr,
                                    is_default=n == 200))
    meshes = (8.0, 6.0, 4.0, 3.0) if quick else (8.0, 6.0, 4.0, 3.0, 2.0)
    runs = {}
    for h in meshes:
        med, iqr, p = time_repeated(lambda: jcp.load_displacement(d, solver="fe", mesh_mm=h, **kw),
                                    repeats=1, warmup=0)
        runs[h] = (med, iqr, p)
    finest = runs[min(meshes)][2]
    fe = Study("jcp_fe_mesh", f"max relative load error vs {min(meshes):g} mm mesh", "1",
               notes="2D plane-stress Q4, point supports/loads on nodes, 91 kPa; fibre model "
                     "relative to the finest FE in extra")
    for h, (med, iqr, p) in runs.items():
        fe.settings.append(Setting(f"mesh={h:g}mm", {"mesh_mm": h},
                                   float(np.max(np.abs(p / finest - 1))) if h != min(meshes) else np.nan,
                                   med, iqr, {"fibre_vs_fe_1": float(np.max(np.abs(ref_f / p - 1)))},
                                   is_default=h == 3.0))
    return [fib, fe]


def run(*, threads: int = 2, repeats: int = 3, quick: bool = False) -> list[Study]:
    """All studies; ``quick`` shrinks images and meshes (for tests)."""
    size = 192 if quick else 640
    studies = [_dic_study(0.7, threads=threads, repeats=repeats, size_px=size),
               _dic_study(1.4, threads=threads, repeats=repeats, size_px=size),
               _strain_study(threads=threads, repeats=repeats, size_px=size),
               _vppb_study(repeats=repeats)]
    studies += _jcp_studies(repeats=repeats, quick=quick)
    return studies


def write(studies: list[Study], out_h5: str, figure: str, config: dict) -> None:
    from vppdic.io import provenance_attrs
    from vppdic.report.h5 import write_report
    from vppdic.report.style import new_figure, save

    attrs = provenance_attrs(config, ())
    attrs["machine"] = machine_description()
    write_report(out_h5, study_groups(studies), attrs,
                 {f"studies/{s.name}": {"notes": s.notes} for s in studies})
    ncols = 3
    nrows = int(np.ceil(len(studies) / ncols))
    fig, axes = new_figure(ncols, nrows, width_in=4.2 * ncols, height_in=3.4 * nrows)
    for ax, st in zip(axes.flat, studies):
        plot_study(ax, st)
    for ax in list(axes.flat)[len(studies):]:
        ax.set_visible(False)
    fig.suptitle(f"Accuracy vs time ({machine_description()})", fontsize=8)
    save(fig, figure)


def print_summary(studies: list[Study], file=sys.stdout) -> None:
    for st in studies:
        print(f"\n## {st.name}: {st.error_name} [{st.error_units}] vs median time", file=file)
        for s in st.settings:
            star = " *default*" if s.is_default else ""
            print(f"  {s.label:<26} error {s.error:10.4g}  time {s.time_median_s:9.4g} s "
                  f"(IQR {s.time_iqr_s:.2g}){star}", file=file)
        rows = summary_rows(st)
        for k, s in rows.items():
            if s is not None:
                print(f"  -> {k}: {s.label} ({s.error:.3g} {st.error_units}, {s.time_median_s:.3g} s)",
                      file=file)


def markdown_summary(studies: list[Study]) -> str:
    """Markdown table (docs/accuracy.md): per study the default, the fastest setting within 2x of the default's
    error, and the most accurate setting, with their errors and median times."""
    lines = ["| study | error metric | default | fastest within 2x of default error | most accurate |",
             "|---|---|---|---|---|"]
    for st in studies:
        rows = summary_rows(st)

        def cell(s: Setting | None) -> str:
            if s is None:
                return "-"
            err = "reference" if not np.isfinite(s.error) else f"{s.error:.3g}"
            return f"{s.label}: {err}, {s.time_median_s:.3g} s"
        lines.append(f"| {st.name} | {st.error_name} [{st.error_units}] | {cell(rows['default'])} "
                     f"| {cell(rows['fastest_within_2x'])} | {cell(rows['most_accurate'])} |")
    return "\n".join(lines) + "\n"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="results/bench/accuracy_cost.h5")
    p.add_argument("--figure", default="results/figures/accuracy_cost.png")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--quick", action="store_true", help="small images and meshes")
    a = p.parse_args()
    logging.basicConfig(level=logging.INFO, stream=sys.stderr)
    print(f"machine: {machine_description()}")
    studies = run(threads=a.threads, repeats=a.repeats, quick=a.quick)
    print_summary(studies)
    write(studies, a.out, a.figure, vars(a))
    from vppdic.io import atomic_path

    md = a.out.rsplit(".", 1)[0] + ".md"
    with atomic_path(md) as tmp:
        tmp.write_text(f"Machine: {machine_description()}\n\n" + markdown_summary(studies))
    print("\n" + markdown_summary(studies))
    print(f"wrote {a.out}, {md} and {a.figure}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""``python -m vppdic.bench jcp``: JC-p fibre and FE accuracy, cost and sensitivities (docs/design.md §6.4-6.5).

Prints, for L = 480 mm, a = 120 mm, E = EI_i / I (Table II), no prestress unless stated:
the fibre curves (four vacuum levels, timing of a 200-point curve; error vs fibres and curvature
steps), the prestress variant and VPPB for comparison, the FE mesh study (6/4/3/2 mm, optional
1.5 mm) with its convergence rate, fibre-vs-FE differences, the elastic FE vs Euler-Bernoulli and
Timoshenko, and the roller-model sensitivity. Times are also ratios to the default fibre curve
timed in the same process (shared, noisy machine). ``--sweep``: the FE robustness sweep (108
curves to 120 mm, vacua x spans x options); ``--convergence``: steps, relaxation steps,
requested grids and relaxation time of the FE past a fold and with a well-posed band;
``--band``: fibre vs FE with transition bands of several widths against their stability limit,
and the FE with a narrow band against the relaxation time (docs/jcp.md).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from vppdic.bench.tradeoff import Setting, Study, machine_description, time_repeated
from vppdic.mechanics import fourpoint
from vppdic.models import fe, fibre, jcp

LEVELS = ((23.0, 2.5, 19.0), (52.0, 5.0, 40.0), (75.0, 7.5, 58.0), (91.0, 6.8e6 / 6.4e5, 63.0))
GEOM = dict(width_mm=120.0, height_mm=40.0, support_span_mm=480.0, load_span_mm=240.0)
CHECK_MM = np.array([10.0, 30.0, 60.0, 90.0])
I_MM4 = 120.0 * 40.0**3 / 12.0
CARD = jcp.load_card()


def _fmt(v):
    return "/".join(f"{x:.2f}" for x in np.atleast_1d(v))


def fibre_study(repeats: int = 5) -> tuple[Study, float]:
    """Fibres x curvature steps -> max relative load error (at 10-90 mm, 91 kPa) vs time."""
    law = jcp.UniaxialLaw.at(91.0, LEVELS[-1][1], card=CARD)
    d = np.linspace(0.0, 90.0, 200)
    ref = fibre.load_displacement(CHECK_MM, law, n_fibres=1600, n_steps=1200, **GEOM)
    t_def, _, _ = time_repeated(lambda: fibre.load_displacement(d, law, **GEOM), repeats=repeats)
    study = Study("jcp_fibre", "max relative load error at 10/30/60/90 mm vs 1600 fibres, "
                  "1200 steps", "1", notes="200-point curve 0-90 mm, 91 kPa")
    for nf in (50, 100, 200, 400):
        for ns in (60, 160, 400):
            t, iqr, _ = time_repeated(lambda: fibre.load_displacement(
                d, law, n_fibres=nf, n_steps=ns, **GEOM), repeats=repeats)
            P = fibre.load_displacement(CHECK_MM, law, n_fibres=nf, n_steps=ns, **GEOM)
            study.settings.append(Setting(f"fibres={nf},steps={ns}", {"n_fibres": nf, "n_steps": ns},
                                          float(np.max(np.abs(P / ref - 1))), t, iqr,
                                          is_default=(nf == 200 and ns == 160)))
    return study, t_def


def fe_mesh_study(meshes=(6.0, 4.0, 3.0, 2.0), vacuum_kPa=91.0, E_MPa=LEVELS[-1][1]) -> Study:
    """FE element size -> relative difference to the fibre beam at 10-90 mm, wall time."""
    law = jcp.UniaxialLaw.at(vacuum_kPa, E_MPa, card=CARD)
    P_f = fibre.load_displacement(CHECK_MM, law, **GEOM)
    study = Study("jcp_fe_mesh", "max relative load difference FE vs fibre at 10/30/60/90 mm",
                  "1", notes=f"{vacuum_kPa:g} kPa, point rollers on nodes, 20 steps")
    for h in meshes:
        r = fe.solve(CHECK_MM, law, mesh_mm=h, **GEOM)
        study.settings.append(Setting(
            f"mesh={h:g}mm", {"mesh_mm": h}, float(np.max(np.abs(r["load_N"] / P_f - 1))),
            r["time_s"], 0.0, {f"load_{int(x)}mm_N": float(p) for x, p in zip(CHECK_MM, r["load_N"])}
            | {"n_dof": r["n_dof"], "iterations": r["iterations"], "steps": r["steps"],
               "branch_mismatch": r["branch_mismatch"], "loose_steps": r["loose_steps"]}, is_default=(h == 3.0)))
    return study


def convergence_rate(h, P):
    """Observed order p and extrapolated P0 of P(h) = P0 + C h^p (least squares in log space
    over p on a grid; P0, C linear for each p)."""
    h, P = np.asarray(h, float), np.asarray(P, float)
    best = (np.inf, np.nan, np.nan)
    for p in np.linspace(0.2, 4.0, 381):
        X = np.stack([np.ones_like(h), h**p], axis=1)
        coef, *_ = np.linalg.lstsq(X, P, rcond=None)
        res = float(np.sum((X @ coef - P) ** 2))
        if res < best[0]:
            best = (res, p, coef[0])
    return best[1], best[2]


SWEEP_E_MPa = {1.0: 2.0, 23.0: 2.5, 52.0: 5.0, 75.0: 7.5, 91.0: 68e5 / 6.4e5, 101.0: 11.5}
#: "band": above its stability limit 2 (R- - R+)/3 in every sweep case (<= 329 kPa);
#: "narrow band": far below it (the warned, ill-posed case; docs/jcp.md)
WIDE_BAND_KPA, NARROW_BAND_KPA = (100.0, 250.0), (2.0, 5.0)
SWEEP_OPTIONS = {"none": {}, "prestress": dict(prestress=True),
                 "band": dict(transition_kPa=WIDE_BAND_KPA),
                 "prestress+band": dict(prestress=True, transition_kPa=WIDE_BAND_KPA),
                 "narrow band": dict(transition_kPa=NARROW_BAND_KPA),
                 "prestress+narrow band": dict(prestress=True, transition_kPa=NARROW_BAND_KPA)}


def sweep_case(vacuum_kPa, span_mm, option, *, viscosity_s=None, mesh_mm=8.0, n_steps=30,
               displacements=(30.0, 90.0, 120.0)) -> dict:
    """One FE curve of the robustness sweep: loads, where it stops (NaN if it reaches the end),
    steps, cuts, Newton iterations, points with an indefinite inviscid tangent, wall time.
    ``viscosity_s`` None: the FE default (:data:`vppdic.models.fe.DEFAULT_VISCOSITY_S`)."""
    law = jcp.UniaxialLaw.at(vacuum_kPa, SWEEP_E_MPa[vacuum_kPa], card=CARD,
                             **SWEEP_OPTIONS[option])
    geom = dict(width_mm=120.0, height_mm=40.0, support_span_mm=span_mm,
                load_span_mm=span_mm / 2)
    kw = {} if viscosity_s is None else {"viscosity_s": viscosity_s}
    r = fe.solve(list(displacements), law, mesh_mm=mesh_mm, n_steps=n_steps, allow_partial=True,
                 **kw, **geom)
    eb = fibre.midspan_distribution([max(displacements)], law, **geom)["plastic_strain"].max()
    return {"vacuum_kPa": vacuum_kPa, "span_mm": span_mm, "option": option,
            "load_N": r["load_N"], "stopped_at_mm": r["stopped_at_mm"], "steps": r["steps"],
            "cuts": r["cuts"], "iterations": r["iterations"],
            "unstable_points": r["unstable_points"], "time_s": r["time_s"],
            "band_limit_kPa": jcp.band_stability_limit_kPa(law, eb),
            "band_warned": bool(jcp.band_warnings(law, eb))}


def sweep(vacua=tuple(SWEEP_E_MPa), spans=(400.0, 480.0, 560.0), options=tuple(SWEEP_OPTIONS),
          **kw):
    """Print one line per case of the FE robustness sweep (vacua x spans x options)."""
    out = []
    for opt in options:
        for span in spans:
            for v in vacua:
                c = sweep_case(v, span, opt, **kw)
                out.append(c)
                stop = c["stopped_at_mm"]
                print(f"  {opt:<15} L={span:5.0f} {v:5.0f} kPa: P(30/90/120) "
                      f"{_fmt(c['load_N'])} N, {'reached' if np.isnan(stop) else f'stop {stop:.1f} mm'}"
                      f", steps {c['steps']}, cuts {c['cuts']}, it {c['iterations']}, "
                      f"unstable {c['unstable_points']}, band limit {c['band_limit_kPa']:.0f} kPa"
                      f"{' (warned)' if c['band_warned'] else ''}, {c['time_s']:.1f} s",
                      flush=True)
    return out


HARD_CASES = ((91.0, 400.0, "prestress"), (52.0, 480.0, "narrow band"),
              (91.0, 400.0, "prestress+narrow band"), (91.0, 480.0, "prestress"),
              (23.0, 480.0, "narrow band"), (1.0, 400.0, "prestress"),
              (23.0, 480.0, "band"), (52.0, 480.0, "band"), (75.0, 480.0, "band"),
              (91.0, 480.0, "band"), (52.0, 400.0, "band"), (101.0, 400.0, "prestress+band"))


def convergence(cases=HARD_CASES, mesh_mm=8.0, n_steps=30):
    """P(90) of FE curves past a fold: steps doubled, relaxation steps halved, requested grids
    ([90], within [30, 90, 100], a 51-point grid 0-100 mm read by PCHIP), relaxation time."""
    for v, span, opt in cases:
        law = jcp.UniaxialLaw.at(v, SWEEP_E_MPa[v], card=CARD, **SWEEP_OPTIONS[opt])
        geom = dict(width_mm=120.0, height_mm=40.0, support_span_mm=span, load_span_mm=span / 2)
        kw = dict(mesh_mm=mesh_mm, allow_partial=True, **geom)

        def p90(d=(90.0,), i=0, **extra):
            t0 = time.perf_counter()
            r = fe.solve(list(d), law, **(dict(n_steps=n_steps) | kw | extra))
            return float(r["load_N"][i]), time.perf_counter() - t0, r["regularised_at_mm"]
        base, t, at = p90()
        rows = {"steps x2": p90(n_steps=2 * n_steps), "relaxation step / 2": p90(
            max_relaxation=0.5 * fe.DEFAULT_MAX_RELAXATION),
            "[30, 90, 100]": p90((30.0, 90.0, 100.0), 1),
            "51 points 0-100": p90(np.linspace(0.0, 100.0, 51), 45),
            "eta / 3": p90(viscosity_s=fe.DEFAULT_VISCOSITY_S / 3),
            "eta x 3": p90(viscosity_s=fe.DEFAULT_VISCOSITY_S * 3)}
        print(f"  {opt} L={span:g} {v:g} kPa: P(90) {base:.3f} N ({t:.1f} s, regularised from "
              f"{at:.1f} mm); " + "; ".join(f"{k} {p:.3f} ({100 * (p / base - 1):+.2f} %, "
                                            f"{tt:.1f} s)" for k, (p, tt, _a) in rows.items()),
              flush=True)


def band_study(spans=(400.0, 480.0, 560.0), vacua=(23.0, 52.0, 75.0, 91.0),
               widths_kPa=(7.0, 35.0, 105.0, 350.0), mesh_mm=6.0, n_steps=15):
    """Transition bands (PC : PT = 2 : 5) of several widths against their stability limit
    2 (R- - R+)/3 at the largest plastic strain (fibre beam, 120 mm): inviscid FE (fold? points
    with an indefinite tangent? to 120 mm) and max |FE / fibre - 1| over 3-90 mm."""
    d = [3.0, 10.0, 30.0, 60.0, 90.0, 120.0]
    for span in spans:
        geom = dict(width_mm=120.0, height_mm=40.0, support_span_mm=span, load_span_mm=span / 2)
        for v in vacua:
            for T in widths_kPa:
                band = (T * 2.0 / 7.0, T * 5.0 / 7.0)
                law = jcp.UniaxialLaw.at(v, SWEEP_E_MPa[v], card=CARD, transition_kPa=band)
                eb = fibre.midspan_distribution([120.0], law, **geom)["plastic_strain"].max()
                limit = jcp.band_stability_limit_kPa(law, eb)
                P_f = fibre.load_displacement(d, law, **geom)
                r = fe.solve(d, law, mesh_mm=mesh_mm, n_steps=n_steps, viscosity_s=0.0,
                             allow_partial=True, **geom)
                dev = np.abs(r["load_N"][:5] / P_f[:5] - 1)
                stop = r["stopped_at_mm"]
                print(f"  L={span:g} {v:g} kPa band {T:g} kPa = {T / limit:.2f} x limit "
                      f"({limit:.0f} kPa at ebar {eb:.3f}): inviscid FE "
                      f"{'reaches 120 mm' if np.isnan(stop) else f'folds at {stop:.1f} mm'}, "
                      f"{r['unstable_points']} points with an indefinite tangent, max "
                      f"|FE/fibre - 1| at 3-90 mm {100 * np.nanmax(dev):.2f} % (before a fold), "
                      f"{r['time_s']:.1f} s", flush=True)


def narrow_band_viscosity(cases=((52.0, 480.0), (23.0, 480.0)), etas=(3.0, 1.0, 1 / 3, 1 / 9),
                          mesh_mm=8.0, n_steps=15):
    """FE with the narrow band past its fold against the relaxation time (steps of at most one
    relaxation time, so finer as eta falls): does it approach the fibre beam as eta -> 0?"""
    d = [3.0, 10.0, 30.0, 60.0, 90.0]
    for v, span in cases:
        geom = dict(width_mm=120.0, height_mm=40.0, support_span_mm=span, load_span_mm=span / 2)
        law = jcp.UniaxialLaw.at(v, SWEEP_E_MPa[v], card=CARD, transition_kPa=NARROW_BAND_KPA)
        P_f = fibre.load_displacement(d, law, **geom)
        for eta in etas:
            r = fe.solve(d, law, mesh_mm=mesh_mm, n_steps=n_steps, viscosity_s=eta,
                         allow_partial=True, **geom)
            print(f"  narrow band L={span:g} {v:g} kPa eta {eta:.3g} s: FE/fibre - 1 at "
                  f"{_fmt(d)} mm = {_fmt(100 * (r['load_N'] / P_f - 1))} %, fold "
                  f"{r['fold_at_mm']:.1f} mm, {r['steps']} steps, {r['time_s']:.0f} s",
                  flush=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sweep", action="store_true",
                    help="only the FE robustness sweep (108 cases to 120 mm, 8 mm mesh; minutes)")
    ap.add_argument("--convergence", action="store_true",
                    help="only the FE step/grid/relaxation-time study of the hard cases")
    ap.add_argument("--band", action="store_true",
                    help="only the transition-band width study and the narrow band vs eta")
    ap.add_argument("--cases", default="", help="indices into HARD_CASES (comma-separated)")
    ap.add_argument("--viscosity", type=float, default=None,
                    help="FE Duvaut-Lions relaxation time [s] of the sweep (default: FE default)")
    ap.add_argument("--options", default=",".join(SWEEP_OPTIONS),
                    help="comma-separated sweep options (" + ",".join(SWEEP_OPTIONS) + ")")
    ap.add_argument("--spans", default="400,480,560", help="comma-separated sweep spans [mm]")
    ap.add_argument("--fine", action="store_true", help="also run the 1.5 mm FE mesh (minutes)")
    ap.add_argument("--quick", action="store_true", help="skip the 2 mm mesh and the roller study")
    ap.add_argument("--repeats", type=int, default=5, help="timed repeats of fibre curves")
    args = ap.parse_args(argv)
    print(f"machine: {machine_description()}")
    if args.convergence:
        idx = [int(i) for i in args.cases.split(",")] if args.cases else range(len(HARD_CASES))
        convergence([HARD_CASES[i] for i in idx])
        return 0
    if args.band:
        band_study(spans=tuple(float(x) for x in args.spans.split(",")))
        narrow_band_viscosity()
        return 0
    if args.sweep:
        sweep(spans=tuple(float(x) for x in args.spans.split(",")),
              options=tuple(args.options.split(",")), viscosity_s=args.viscosity)
        return 0
    study, t_def = fibre_study(args.repeats)
    print(f"fibre default (200 fibres, 160 steps): 200-point curve {1e3 * t_def:.1f} ms "
          f"(target < 200 ms) -- baseline of the ratios below")
    for s in study.settings:
        mark = "  <- default" if s.is_default else ""
        print(f"  {s.label:<22} err {s.error:.1e}  {1e3 * s.time_median_s:7.1f} ms "
              f"({s.time_median_s / t_def:5.2f} x){mark}")
    from vppdic.models import vppb
    print("loads at 10/30/60/90 mm [N]: JC-p fibre | JC-p prestress | VPPB (Table IV q*)")
    for v, E, q in LEVELS:
        kw = dict(card=CARD, E_MPa=E, vacuum_kPa=v, **GEOM)
        P = jcp.load_displacement(CHECK_MM, **kw)
        Pp = jcp.load_displacement(CHECK_MM, prestress=True, **kw)
        Pv = vppb.load_displacement(CHECK_MM, E_MPa=E, q_star_kPa=q, **GEOM)
        m = jcp.midspan_distribution(CHECK_MM, **kw)
        print(f"  {v:4.0f} kPa E={E:.3f}: {_fmt(P)} | {_fmt(Pp)} | {_fmt(Pv)}; "
              f"JC-p/VPPB {_fmt(P / Pv)}; NA {_fmt(m['neutral_axis_mm'])} mm")
    law = jcp.UniaxialLaw.at(91.0, LEVELS[-1][1], card=CARD)
    P_f = fibre.load_displacement(CHECK_MM, law, **GEOM)
    P_eb = 0.5 / float(fourpoint.elastic_load_point_deflection(1.0, LEVELS[-1][1] * I_MM4, 480, 120))
    shear = 6 * 2 * 1.3 * I_MM4 / (5 / 6 * 4800.0 * 120.0 * 960.0)
    print(f"elastic FE (d = 0.5 mm) / Euler-Bernoulli; Timoshenko predicts {1 / (1 + shear):.4f}:")
    for h in (6.0, 4.0, 3.0, 2.0):
        r = fe.solve([0.5], law, mesh_mm=h, elastic_only=True, n_steps=1, **GEOM)
        print(f"  mesh {h:g} mm: {r['load_N'][0] / P_eb:.4f}")
    meshes = (6.0, 4.0, 3.0) if args.quick else (6.0, 4.0, 3.0, 2.0)
    meshes = meshes + ((1.5,) if args.fine else ())
    ms = fe_mesh_study(meshes)
    print(f"FE mesh study, 91 kPa (fibre {_fmt(P_f)} N):")
    for s in ms.settings:
        loads = [s.extra[f"load_{int(x)}mm_N"] for x in CHECK_MM]
        print(f"  {s.label:<11} {_fmt(loads)} N  max|FE/fibre-1| {100 * s.error:.2f} %  "
              f"{s.time_median_s:6.1f} s ({s.time_median_s / t_def:7.0f} x fibre) "
              f"dof {int(s.extra['n_dof'])} it {int(s.extra['iterations'])}")
    hs = np.array([s.params["mesh_mm"] for s in ms.settings])
    for j, x in enumerate(CHECK_MM):
        Ps = np.array([s.extra[f"load_{int(x)}mm_N"] for s in ms.settings])
        p, P0 = convergence_rate(hs, Ps)
        print(f"  convergence at {x:g} mm: observed order {p:.2f}, extrapolated {P0:.2f} N "
              f"(fibre {P_f[j]:.2f})")
    print("FE at 3 mm per vacuum level (target < 30 s):")
    for v, E, _q in LEVELS:
        lw = jcp.UniaxialLaw.at(v, E, card=CARD)
        t0 = time.perf_counter()
        r = fe.solve(CHECK_MM, lw, mesh_mm=3.0, **GEOM)
        Pf = fibre.load_displacement(CHECK_MM, lw, **GEOM)
        print(f"  {v:4.0f} kPa: {_fmt(r['load_N'])} N, FE/fibre-1 = "
              f"{_fmt(100 * (r['load_N'] / Pf - 1))} %, {time.perf_counter() - t0:.1f} s")
    if not args.quick:
        print("roller model at 3 mm, 91 kPa (patch 7 mm = 3 nodes):")
        base = None
        for roller in ("node", "hinged", "patch"):
            r = fe.solve(CHECK_MM, law, mesh_mm=3.0, roller=roller, patch_mm=7.0, **GEOM)
            base = r["load_N"] if base is None else base
            print(f"  {roller:<7} {_fmt(r['load_N'])} N, vs node {_fmt(100 * (r['load_N'] / base - 1))} %"
                  f", {r['time_s']:.1f} s")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())

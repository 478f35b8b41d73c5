"""``python -m vppdic.bench vppb``: VPPB trapezoid nodes -> load error and time (docs/design.md §4.8).

For each node count the 200-point load-displacement curve (0-90 mm crosshead, L = 480 mm,
a = 120 mm, the four Table II/IV vacuum levels) is timed and compared with the closed-form
curve (``method="closed"``, the exact reference of the same section law) and with the curve at
10x the nodes. Times are also given as ratios to the closed-form curve timed in the same process
(the baseline; the machine is shared and noisy).
"""
from __future__ import annotations

import argparse

import numpy as np

from vppdic.bench.tradeoff import Setting, Study, machine_description, time_repeated
from vppdic.models import vppb

#: (vacuum kPa, E = EI_i / I MPa, q* kPa) from Tables II and IV.
LEVELS = ((23.0, 2.5, 19.0), (52.0, 5.0, 40.0), (75.0, 7.5, 58.0), (91.0, 6.8e6 / 6.4e5, 63.0))
GEOMETRY = dict(width_mm=120.0, height_mm=40.0, support_span_mm=480.0, load_span_mm=240.0)
NODES = (8, 16, 32, 64, 128, 200, 400)


def _curves(d, n_nodes, method="trapezoid"):
    return [vppb.load_displacement(d, E_MPa=E, q_star_kPa=q, n_nodes=n_nodes, method=method,
                                   **GEOMETRY) for _p, E, q in LEVELS]


def vppb_node_study(*, n_points: int = 200, d_max_mm: float = 90.0, repeats: int = 7,
                    nodes=NODES) -> tuple[Study, float]:
    """Study of trapezoid nodes (error = max relative load error vs the closed form over the four
    vacuum levels); returns it and the baseline (closed-form) time per curve in s."""
    d = np.linspace(0.0, d_max_mm, n_points)
    t_closed, _iqr, ref = time_repeated(lambda: _curves(d, 8, "closed"), repeats=repeats)
    t_closed /= len(LEVELS)
    study = Study("vppb_nodes", "max relative load error vs closed form", "1",
                  notes=f"{n_points}-point curve 0-{d_max_mm:g} mm, L=480, a=120, Tables II/IV")
    for n in nodes:
        t, iqr, cur = time_repeated(lambda: _curves(d, n), repeats=repeats)
        fine = _curves(d, 10 * n)
        err = max(float(np.max(np.abs(c[1:] - r[1:]) / r[1:])) for c, r in zip(cur, ref))
        err10 = max(float(np.max(np.abs(c[1:] - f[1:]) / f[1:])) for c, f in zip(cur, fine))
        study.settings.append(Setting(f"n_nodes={n}", {"n_nodes": n}, err, t / len(LEVELS),
                                      iqr / len(LEVELS), {"error_vs_10x": err10},
                                      is_default=(n == vppb.DEFAULT_N_NODES)))
    return study, t_closed


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=200, help="displacement points per curve")
    ap.add_argument("--d-max-mm", type=float, default=90.0, help="largest displacement [mm]")
    ap.add_argument("--repeats", type=int, default=7, help="timed repeats per setting")
    args = ap.parse_args()
    study, t_closed = vppb_node_study(n_points=args.points, d_max_mm=args.d_max_mm,
                                      repeats=args.repeats)
    print(f"machine: {machine_description()}")
    print(f"VPPB {study.notes}; baseline closed-form curve {1e3 * t_closed:.2f} ms")
    print(f"{'n_nodes':>8} {'err vs closed':>14} {'err vs 10x':>12} {'ms/curve':>9} "
          f"{'IQR ms':>7} {'x closed':>9}")
    for s in study.settings:
        mark = "  <- default" if s.is_default else ""
        print(f"{s.params['n_nodes']:>8d} {s.error:>14.2e} {s.extra['error_vs_10x']:>12.2e} "
              f"{1e3 * s.time_median_s:>9.2f} {1e3 * s.time_iqr_s:>7.2f} "
              f"{s.time_median_s / t_closed:>9.2f}{mark}")
    d = np.linspace(0.0, 90.0, 200)
    for level_kPa, E, q in LEVELS:
        sec = vppb.make_section(width_mm=120.0, height_mm=40.0, E_MPa=E, q_star_kPa=q)
        p_u = vppb.ultimate_load_N(sec, support_span_mm=480.0, load_span_mm=240.0)
        p90 = float(vppb.load_displacement(d, E_MPa=E, q_star_kPa=q, **GEOMETRY)[-1])
        print(f"{level_kPa:5.0f} kPa: E = {E:.3f} MPa, q* = {q:g} kPa, P_u = {p_u:.1f} N, "
              f"P(90 mm) = {p90:.2f} N = {p90 / p_u:.3f} P_u")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())

"""``vppdic bench stiffness``: EI_i / EI_p error of the fits on exact synthetic logs (docs/design.md §4.5).

Logs from :func:`vppdic.testing.reference_logs.synthetic_log` (10 Hz, 10 mm/min to 90 mm,
5 s hold, 30 mm unloading) for four beams with Table II initial stiffness and two onset
shapes: "sharp" (logistic width M_s/12, a linear start like Fig. 3) and "broad" (M_s/6,
curved from the start), and "demo": the demo scenes' calibrated law (:mod:`vppdic.synth`,
Table II EI_i and EI_p, 5 Hz log). Per load-cell noise level the mean and worst |error| over seeds of

* baseline: the maximum straight-line slope over sliding 3 mm windows (docs/design.md §6.6),
* EI_i: :func:`vppdic.mechanics.fit_flexural_stiffness` (stable window / knee model),
* EI_p: against the exact LSQ slope over the plastic window (our EI_p definition),

and the fit time as a ratio to the baseline scan alone, timed in the same process.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from vppdic.mechanics import fit_flexural_stiffness
from vppdic.mechanics.fourpoint import ei_from_load_point_slope
from vppdic.mechanics.loadlog import loading_branch
from vppdic.testing.reference_logs import SmoothOnsetSoftening, exact_fitted_ei, synthetic_log
from vppdic.mechanics.stiffness import _window_slopes

L, LS, A = 480.0, 240.0, 120.0
BEAMS = ((16e5, 2.4e5, 600.0), (32e5, 3.6e5, 1100.0), (48e5, 5.0e5, 1500.0), (68e5, 6.5e5, 1700.0))
TABLE_II_EI_P = {16e5: 4.7e5, 32e5: 7.3e5, 48e5: 10.6e5, 68e5: 13.3e5}


def _baseline(d, p):
    br = loading_branch(d, p)
    x, y = br.displacement_mm, br.load_N
    starts = np.arange(br.contact, x.size)
    starts = starts[x[starts] <= x[br.contact] + 0.5 * (x[-1] - x[br.contact])]
    s, _ = _window_slopes(x, y, starts, 3.0, 10)
    return float(ei_from_load_point_slope(np.nanmax(s), L, A))


def _log(shape, ei0, ep0, ms, noise, seed):
    """(displacement, load, exact-EI_p-of-result) of one synthetic log."""
    if shape == "demo":  # the demo scenes' calibrated law and log rate (vppdic.synth)
        from vppdic.synth import beam, history

        geo = beam.FourPoint(L, A)
        law = beam.calibrate_section_law(ei0, TABLE_II_EI_P[ei0], geo, transition_crosshead_mm=10.0,
                                         sharpness=0.3)
        bt = history.BeamTest(law, geo, 40.0, 23.0, 10.0 / 60.0, 90.0, 5.0)
        st = bt.state(np.arange(0.0, bt.t_end_s, 0.2))
        p = st["load_N"] + np.random.default_rng(seed).normal(0.0, noise, st["load_N"].size)
        return st["crosshead_mm"], p, lambda r: geo.fitted_EI(law, *r.window_p_mm)
    law = SmoothOnsetSoftening(ei0, ep0, ms, ms / (12.0 if shape == "sharp" else 6.0))
    _t, d, p, _ = synthetic_log(law, noise_N=noise, seed=seed)
    return d, p, lambda r: exact_fitted_ei(law, *r.window_p_mm, L, A)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5, help="noise realisations per case")
    ap.add_argument("--noise", type=float, nargs="+", default=[0.01, 0.02, 0.05],
                    help="load-cell noise std [N]")
    args = ap.parse_args()
    print(f"{'shape':>6} {'noise N':>7} | {'baseline EI_i err %':>19} | {'EI_i err % mean/max':>20}"
          f" | {'EI_p err % mean/max':>20} | {'se_i %':>6} | fit/baseline time")
    for shape in ("sharp", "broad", "demo"):
        for noise in args.noise:
            eb, ei, ep, sei, tr = [], [], [], [], []
            for ei0, ep0, ms in BEAMS:
                for seed in range(args.seeds):
                    d, p, ex_p_of = _log(shape, ei0, ep0, ms, noise, seed)
                    t0 = time.perf_counter()
                    base = _baseline(d, p)
                    t1 = time.perf_counter()
                    r = fit_flexural_stiffness(d, p, support_span_mm=L, load_span_mm=LS)
                    t2 = time.perf_counter()
                    ex_p = ex_p_of(r)
                    eb.append(abs(base / ei0 - 1))
                    ei.append(abs(r.EI_i_Nmm2 / ei0 - 1))
                    ep.append(abs(r.EI_p_Nmm2 / ex_p - 1))
                    sei.append(r.EI_i_se_Nmm2 / ei0)
                    tr.append((t2 - t1) / (t1 - t0))
            pct = lambda v: f"{100 * np.mean(v):6.2f} /{100 * np.max(v):6.2f}"  # noqa: E731
            print(f"{shape:>6} {noise:7.2f} | {pct(eb):>19} | {pct(ei):>20} | {pct(ep):>20} | "
                  f"{100 * np.mean(sei):6.2f} | {np.median(tr):.1f}x")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())

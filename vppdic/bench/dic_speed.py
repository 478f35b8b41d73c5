"""DIC throughput against a naive matcher, in one process: ``python -m vppdic.bench dic_speed``
(also the speed part of ``python -m vppdic.bench dic``).

Frame: a 2448 x 768 analytic speckle render under four-point-bending kinematics (curvature
1e-5 / px, rigid offset (1.5, 3.0) px), 27,784 points (25 px subsets, step 8, ROI 16 px from
the border). Cases, run in alternating order ``--repeats`` times so that a change of machine
load hits all of them alike:

* ``naive``: per point one ``cv2.matchTemplate`` (TM_CCOEFF_NORMED) of the 25 x 25 reference
  subset over a +-4 px window of the current frame and the integer peak (one thread): the
  crudest matcher, integer displacements only;
* ``correlate tN``: :func:`vppdic.dic.correlate` with N threads, the whole call (reference
  preparation, seeds, propagation, checks);
* ``sequence tN``: one frame of a sequence against a fixed, already prepared reference
  (:class:`vppdic.dic.Correlator` reused), warm-started from the previous frame's solution.

Printed per case: median wall time and spread (min-max), points/s, points per CPU-second
(process CPU time, all threads), the ratio of the naive matcher's time to the case's (median
and spread of the per-repeat ratios), thread scaling 1 -> 2 (wall), sequence frames per
second, the vector error against the exact truth, and the load average. On a shared machine
only the same-process ratios are meaningful; the load is printed with every line.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import cv2
import numpy as np

from vppdic.dic import Correlator, correlate, set_threads
from vppdic.kernel_cache import compile_counts
from vppdic.status import Status
from vppdic.testing import dic_images as T

BIG = (768, 2448)
ROI = {"x_min_px": 16, "x_max_px": 2431, "y_min_px": 16, "y_max_px": 751}
KAPPA = 1e-5
H = 12
SEARCH = 4


def frames():
    """Reference, the measured frame and the next frame of the sequence, with their fields."""
    ref = T.render(BIG, seed=2)
    f1 = T.bending(KAPPA, 1224, 384, u0=1.5, v0=3.0)
    f2 = T.bending(1.02 * KAPPA, 1224, 384, u0=1.53, v0=3.06)
    return ref, (T.render(BIG, f1, seed=2), f1), (T.render(BIG, f2, seed=2), f2)


def naive(ref, cur, xs, ys, search=SEARCH):
    """Integer displacement per point from cv2.matchTemplate over a +-search px window."""
    r32, c32 = ref.astype(np.float32), cur.astype(np.float32)
    u = np.empty((ys.size, xs.size))
    v = np.empty_like(u)
    w = 2 * (H + search) + 1
    for j, y in enumerate(ys):
        for i, x in enumerate(xs):
            win = c32[y - H - search:y - H - search + w, x - H - search:x - H - search + w]
            res = cv2.matchTemplate(win, r32[y - H:y + H + 1, x - H:x + H + 1],
                                    cv2.TM_CCOEFF_NORMED)
            _, _, _, (ix, iy) = cv2.minMaxLoc(res)
            u[j, i], v[j, i] = ix - search, iy - search
    return u, v


def _err(u, v, ok, xs, ys, field):
    ut, vt = field(*np.meshgrid(xs.astype(float), ys.astype(float)))
    e = np.hypot(u - ut, v - vt)[ok]
    return float(np.sqrt(np.mean(e ** 2)))


def _timed(fn):
    c0, t0 = time.process_time(), time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0, time.process_time() - c0


def run(repeats: int = 3, threads: tuple[int, ...] = (1, 2)) -> dict:
    """Measure every case ``repeats`` times in alternating order; returns the raw figures."""
    ref, (cur, f1), (nxt, f2) = frames()
    set_threads(1)
    ds = correlate(ref, cur, roi=ROI, threads=1)  # compiles / loads the kernel
    xs, ys = ds.x.values, ds.y.values
    n = xs.size * ys.size
    seq = {}
    for t in threads:  # prepared reference and the previous frame's solution, per thread count
        set_threads(t)
        c = Correlator(ref, roi=ROI)
        seq[t] = (c, c.run(cur)[0])
        c.run(nxt, seq[t][1])  # the warm-started path uses kernels a cold frame does not

    def case_naive():
        cv2.setNumThreads(1)
        return naive(ref, cur, xs, ys)

    cases = {"naive": case_naive}
    for t in threads:
        cases[f"correlate t{t}"] = (lambda t=t: correlate(ref, cur, roi=ROI, threads=t))

        def case_seq(t=t):
            set_threads(t)
            c, prev = seq[t]
            return c.run(nxt, prev)
        cases[f"sequence t{t}"] = case_seq
    raw = {k: [] for k in cases}
    errs = {}
    first_use = _kernel_uses()
    for _ in range(repeats):
        for name, fn in cases.items():
            out, wall, cpu = _timed(fn)
            raw[name].append((wall, cpu, os.getloadavg()[0]))
            if name not in errs:
                if name == "naive":
                    errs[name] = _err(out[0], out[1], np.ones(out[0].shape, bool), xs, ys, f1)
                elif name.startswith("correlate"):
                    ok = out.status.values == Status.OK
                    errs[name] = _err(out.u.values, out.v.values, ok, xs, ys, f1)
                else:
                    p, st = out[0], out[3]
                    shp = (ys.size, xs.size)
                    errs[name] = _err(p[:, 0].reshape(shp), p[:, 3].reshape(shp),
                                      (st == Status.OK).reshape(shp), xs, ys, f2)
    first_use = _kernel_uses() - first_use
    return {"points": n, "raw": raw, "errors": errs, "repeats": repeats, "threads": threads,
            "kernels_first_used_while_timed": first_use}


def _kernel_uses() -> int:
    """Kernels (function and signature) this process has loaded or compiled so far: a rise
    during the timed repeats means a repeat paid for loading or compiling one."""
    counts = compile_counts()
    return counts["kernels_loaded"] + counts["kernels_compiled"]


def report(res: dict) -> list[str]:
    """Text lines of the figures (medians, spreads, ratios to the naive matcher)."""
    n, raw = res["points"], res["raw"]
    naive_w = np.array([r[0] for r in raw["naive"]])
    lines = [f"DIC speed: 2448 x 768 bending frame, {n} points, 25 px subsets, step 8; "
             f"{res['repeats']} alternating repeats, median [min-max]; cpus {os.cpu_count()}"]
    med = {}
    for name, rows in raw.items():
        w = np.array([r[0] for r in rows])
        c = np.array([r[1] for r in rows])
        load = [r[2] for r in rows]
        ratio = naive_w / w
        med[name] = float(np.median(w))
        extra = ""
        if name.startswith("sequence"):
            extra = f", {1 / np.median(w):.2f} frames/s"
        lines.append(
            f"  {name:<13} {np.median(w):7.3f} s [{w.min():.3f}-{w.max():.3f}]  "
            f"{n / np.median(w):8.0f} pts/s  {n / np.median(c):8.0f} pts/cpu-s  "
            f"x naive {np.median(ratio):5.2f} [{ratio.min():.2f}-{ratio.max():.2f}]{extra}  "
            f"rms err {res['errors'][name]:.4f} px  load {min(load):.1f}-{max(load):.1f}")
    if res.get("kernels_first_used_while_timed"):
        lines.append(f"  warning: {res['kernels_first_used_while_timed']} kernels were loaded or "
                     "compiled during the timed repeats; their times include that")
    for kind in ("correlate", "sequence"):
        if f"{kind} t1" in med and f"{kind} t2" in med:
            lines.append(f"  thread scaling 1 -> 2 ({kind}): "
                         f"{med[f'{kind} t1'] / med[f'{kind} t2']:.2f}x")
    return lines


def precision(repeats: int = 3, threads: int = 1) -> list[str]:
    """float32 against float64 storage of the image-sized kernel inputs (coefficients, node
    values, gradients; arithmetic stays float64): change of the displacements and time of
    one frame against a prepared reference, alternating."""
    ref, (cur, f1), _ = frames()
    set_threads(threads)
    corr = {}
    for dt in (np.float64, np.float32):
        c = Correlator(ref, roi=ROI)
        c.storage = dt
        c.refdata = c._prepare_subsets(np.flatnonzero(c.inside & ~c.masked))
        c.run(cur)  # compile the specialisation
        corr[np.dtype(dt).name] = c
    times = {k: [] for k in corr}
    outs = {}
    for _ in range(repeats):
        for k, c in corr.items():
            outs[k], wall, _cpu = _timed(lambda c=c: c.run(cur))
            times[k].append(wall)
    a, b = outs["float64"], outs["float32"]
    both = (a[3] == Status.OK) & (b[3] == Status.OK)
    d = np.hypot(a[0][both, 0] - b[0][both, 0], a[0][both, 3] - b[0][both, 3])
    xs, ys = corr["float64"].xs.astype(float), corr["float64"].ys.astype(float)
    ut, vt = f1(xs, ys)
    err = {k: float(np.sqrt(np.nanmean(np.where(o[3] == Status.OK, np.hypot(
        o[0][:, 0] - ut, o[0][:, 3] - vt), np.nan) ** 2))) for k, o in outs.items()}
    t64, t32 = np.median(times["float64"]), np.median(times["float32"])
    return [f"float32 vs float64 storage ({threads} thread(s), one frame, {repeats} repeats): "
            f"displacement change max {d.max():.2e} px, rms {np.sqrt(np.mean(d ** 2)):.2e} px; "
            f"rms error vs truth {err['float64']:.6f} (float64) / {err['float32']:.6f} "
            f"(float32) px; time {t64:.3f} s / {t32:.3f} s (x{t64 / t32:.2f}); "
            f"points OK {int((a[3] == Status.OK).sum())} / {int((b[3] == Status.OK).sum())}; "
            f"load {os.getloadavg()[0]:.1f}"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3, help="alternating repeats per case")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2],
                    help="thread counts to measure")
    ap.add_argument("--precision", action="store_true",
                    help="also measure float32 against float64 storage")
    args = ap.parse_args(argv)
    print("\n".join(report(run(args.repeats, tuple(args.threads)))), flush=True)
    if args.precision:
        print("\n".join(precision(args.repeats)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""DIC benchmark: ``python -m vppdic.bench dic [--quick]``.

Prints, per case, vector RMS / max error [px], mean bias per component [px], gradient
(strain) RMS error, points solved and points/s, for vppdic and, in the same run, a naive
``cv2.matchTemplate`` + parabola baseline (integer search, 3-point parabola per axis). With
noise the Cramer-Rao bound of the random error is printed: per subset and component
var >= 2 sigma^2 / sum(f_x^2) (both images noisy), vector RMS over the points. DIC Challenge
Sample 3 runs from ``--sample3 DIR`` (default: the repository's copy under ``tests/data``).
Other DIC codes are compared on the same scenes by ``benchmarks/peers.py`` (outside the
package).
Speed (``--speed`` for only this part): :mod:`vppdic.bench.dic_speed` - the 2448 x 768
bending frame (27,784 points) against a naive matcher in the same process, threads 1 and 2,
and sequence mode; ratios vs the naive matcher are the robust figures on a shared machine.
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

from vppdic.dic import correlate, interp
from vppdic.dic.guess import match
from vppdic.status import Status
from vppdic.testing import dic_images as T

H = 12
#: DIC Challenge Sample 3 (the test data of a repository checkout; ``--sample3`` elsewhere).
SAMPLE3 = Path("tests") / "data" / "dic-challenge" / "Sample3"
# Scene parameters (shared with benchmarks/peers.py)
SHAPE = (256, 512)
ROI = {"x_min_px": 30, "x_max_px": 481, "y_min_px": 30, "y_max_px": 225}
SHIFT = (0.37, -0.61)
GRAD = (2e-3, 0.0, 0.0, -1e-3)
STRAIN_ARGS = (GRAD[0], GRAD[1], -0.2, GRAD[2], GRAD[3], 256, 128)   # affine(0.3, *STRAIN_ARGS)
BIG = (768, 2448)
ROI_BIG = {"x_min_px": 24, "x_max_px": 2423, "y_min_px": 24, "y_max_px": 743}
KAPPA = 1e-5
ROI_SAMPLE3 = {"x_min_px": 30, "x_max_px": 481, "y_min_px": 30, "y_max_px": 481}


def baseline(ref, cur, xs, ys, search=16, guess=(0.0, 0.0)):
    """Naive per-point matchTemplate (TM_CCOEFF_NORMED) + parabola sub-pixel."""
    r32, c32 = ref.astype(np.float32), cur.astype(np.float32)
    u = np.full((ys.size, xs.size), np.nan)
    v = np.full_like(u, np.nan)
    for j, y in enumerate(ys):
        for i, x in enumerate(xs):
            u[j, i], v[j, i], _ = match(r32, c32, int(x), int(y), H, guess[0], guess[1], search,
                                        subpixel=True)
    return u, v


def crb(clean, xs, ys, sigma):
    c = interp.coefficients(clean, interp.BSPLINE3)
    gx, gy = interp.node_gradients(c, interp.BSPLINE3)
    var = [2 * sigma ** 2 * (1 / np.sum(gx[y - H:y + H + 1, x - H:x + H + 1] ** 2)
                             + 1 / np.sum(gy[y - H:y + H + 1, x - H:x + H + 1] ** 2))
           for y in ys for x in xs]
    return float(np.sqrt(np.mean(var)))


def stats(u, v, ut, vt):
    du, dv = u - ut, v - vt
    e = np.hypot(du, dv)
    ok = np.isfinite(e)
    return {"rms": float(np.sqrt(np.mean(e[ok] ** 2))) if ok.any() else np.nan,
            "max": float(np.max(e[ok])) if ok.any() else np.nan,
            "bias_u": float(np.mean(du[ok])) if ok.any() else np.nan,
            "bias_v": float(np.mean(dv[ok])) if ok.any() else np.nan,
            "rand": float(np.sqrt(np.var(du[ok]) + np.var(dv[ok]))) if ok.any() else np.nan,
            "solved": int(ok.sum()), "n": int(e.size)}


def line(name, method, s, dt, extra=""):
    print(f"{name:<28} {method:<9} rms {s['rms']:.5f} max {s['max']:.5f} bias "
          f"({s['bias_u']:+.5f},{s['bias_v']:+.5f}) rand {s['rand']:.5f} solved "
          f"{s['solved']}/{s['n']} {s['n'] / dt:9.0f} pts/s {extra}", flush=True)


def run_case(name, ref, cur, field, *, clean=None, sigma=0.0, roi=None, grad=None, search=16,
             do_baseline=True, threads=2, step=8):
    t = time.perf_counter()
    ds = correlate(ref, cur, roi=roi, threads=threads, step=step)
    dt = time.perf_counter() - t
    ut, vt = T.truth_at(ds, field)
    ok = ds.status.values == Status.OK
    s = stats(np.where(ok, ds.u.values, np.nan), np.where(ok, ds.v.values, np.nan), ut, vt)
    extra = ""
    if grad is not None:
        err = np.concatenate([(ds[k].values - g)[ok] for k, g in zip(("ux", "uy", "vx", "vy"),
                                                                      grad)])
        extra += f"grad rms {np.sqrt(np.mean(err ** 2)):.2e} "
    if sigma:
        b = crb(clean, ds.x.values, ds.y.values, sigma)
        extra += f"CRB {b:.5f} rand/CRB {s['rand'] / b:.3f}"
    line(name, "vppdic", s, dt, extra)
    if do_baseline:
        t = time.perf_counter()
        u, v = baseline(ref, cur, ds.x.values, ds.y.values, search=search)
        bdt = time.perf_counter() - t
        line(name, "baseline", stats(u, v, ut, vt), bdt, f"speed ratio vppdic/baseline "
             f"{bdt / dt:.2f}")
    return ds, dt


def noise_case(name, shape, f, clean, sigma, roi, threads, do_baseline, reps=4):
    """Noisy translation pooled over ``reps`` noise realisations (the random error and the
    bias of one realisation of ~1400 overlapping subsets are themselves noisy at ~5-10%)."""
    du, dv, dt, n = [], [], 0.0, 0
    for rep in range(reps):
        ref = T.render(shape, seed=1, noise=sigma, noise_seed=10 + 2 * rep)
        cur = T.render(shape, f, seed=1, noise=sigma, noise_seed=11 + 2 * rep)
        t = time.perf_counter()
        ds = correlate(ref, cur, roi=roi, threads=threads)
        dt += time.perf_counter() - t
        ut, vt = T.truth_at(ds, f)
        ok = ds.status.values == Status.OK
        du.append(np.where(ok, ds.u.values - ut, np.nan))
        dv.append(np.where(ok, ds.v.values - vt, np.nan))
        n += ok.size
        if rep == 0 and do_baseline:
            t = time.perf_counter()
            bu, bv = baseline(ref, cur, ds.x.values, ds.y.values)
            bdt = time.perf_counter() - t
    du, dv = np.array(du), np.array(dv)
    s = stats(du + 0.0, dv + 0.0, 0.0, 0.0)
    s["n"] = n
    b = crb(clean, ds.x.values, ds.y.values, sigma)
    se = [float(np.std(np.nanmean(a, axis=(1, 2))) / np.sqrt(reps)) for a in (du, dv)]
    line(name, "vppdic", s, dt, f"CRB {b:.5f} rand/CRB {s['rand'] / b:.3f} ({reps} noise "
         f"realisations; bias std err {se[0]:.5f},{se[1]:.5f})")
    if do_baseline:
        ut, vt = T.truth_at(ds, f)
        line(name, "baseline", stats(bu, bv, ut, vt), bdt,
             f"speed ratio vppdic/baseline {bdt / (dt / reps):.2f}")


def sinusoid_sweep(threads):
    print("sinusoid sweep v = 0.5 sin(2 pi x / P): amplitude transfer (fitted / true)")
    shape = (160, 1024)
    ref = T.render(shape, seed=21)
    for period in (30, 50, 75, 100, 150, 200, 300):
        f = T.sinusoid(0.5, period)
        ds = correlate(ref, T.render(shape, f, seed=21), threads=threads,
                       roi={"x_min_px": 20, "x_max_px": 1003, "y_min_px": 20, "y_max_px": 139})
        ok = ds.status.values == Status.OK
        X = np.broadcast_to(ds.x.values[None, :].astype(float), ok.shape)
        basis = np.sin(2 * np.pi * X / period)
        amp = np.sum(ds.v.values[ok] * basis[ok]) / np.sum(basis[ok] ** 2)
        print(f"  period {period:4d} px  transfer {amp / 0.5:.4f}  solved {ok.sum()}/{ok.size}")


def sample3(threads, do_baseline, folder=SAMPLE3):
    folder = Path(folder)
    if not folder.is_dir():
        print(f"Sample 3: skipped (not found at {folder}; pass --sample3 DIR)")
        return
    ref = cv2.imread(str(folder / "Sample3 Reference.tif"), cv2.IMREAD_UNCHANGED)
    roi = ROI_SAMPLE3
    for path in sorted(folder.glob("Sample3-0* X* Y*.tif")):
        sx, sy = map(float, re.search(r"X([\d.]+) Y([\d.]+)", path.name).groups())
        cur = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
        run_case(f"Sample3 X{sx:.2f} Y{sy:.2f}", ref, cur, T.translation(sx, sy), roi=roi,
                 do_baseline=do_baseline and sx in (0.5,), threads=threads)


def compile_time():
    """First call in a fresh process with an empty numba cache, then with the cache."""
    code = ("import time;t=time.perf_counter();import numpy as np;from vppdic.dic import "
            "correlate, testing as T;r=T.render((96,96));t1=time.perf_counter();"
            "correlate(r,r,threads=1);print(time.perf_counter()-t1)")
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, NUMBA_CACHE_DIR=d)
        cold = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                              text=True)
        warm = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                              text=True)
    print(f"numba first call: {float(cold.stdout.strip().splitlines()[-1]):.1f} s compile "
          f"(empty cache), {float(warm.stdout.strip().splitlines()[-1]):.2f} s with cache=True")


def speed(repeats: int) -> None:
    """Throughput against the naive matcher on the 2448 x 768 bending frame, threads 1 and 2,
    and sequence mode (:mod:`vppdic.bench.dic_speed`)."""
    from vppdic.bench import dic_speed

    print("\n".join(dic_speed.report(dic_speed.run(repeats))), flush=True)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--quick", action="store_true", help="skip the slow baseline runs")
    ap.add_argument("--sample3", default=str(SAMPLE3),
                    help="folder of the DIC Challenge Sample 3 images [path]")
    ap.add_argument("--speed", action="store_true",
                    help="only the speed study against the naive matcher (vppdic.bench.dic_speed)")
    ap.add_argument("--repeats", type=int, default=3, help="alternating repeats of the speed study")
    args = ap.parse_args()
    if args.speed:
        speed(args.repeats)
        return 0
    th, do_b = args.threads, not args.quick
    print(f"machine: {os.cpu_count()} cpus; threads={th}; subset 25, step 8, affine, bspline3, "
          "gaussian5")
    compile_time()
    shape, roi = SHAPE, ROI
    clean = T.render(shape, seed=1)
    f = T.translation(*SHIFT)
    run_case("translation noise-free", clean, T.render(shape, f, seed=1), f, roi=roi,
             do_baseline=do_b, threads=th)
    for sigma in (0.007, 0.01):
        noise_case(f"translation noise {sigma:.1%}", shape, f, clean, sigma, roi, th, do_b)
    g = GRAD
    fs = T.affine(0.3, *STRAIN_ARGS)
    run_case("homogeneous strain", clean, T.render(shape, fs, seed=1), fs, roi=roi, grad=g,
             do_baseline=do_b, threads=th)
    big, roi_b = BIG, ROI_BIG
    ref_b = T.render(big, seed=2)
    for offset in (0.0, 12.0):
        fb = T.bending(KAPPA, 1224, 384, u0=offset, v0=offset)
        cur_b = T.render(big, fb, seed=2)
        kappa_grad = None
        for sigma in (0.0, 0.01):
            r = ref_b if not sigma else ref_b + np.random.default_rng(7).normal(0, sigma, big)
            c = cur_b if not sigma else cur_b + np.random.default_rng(8).normal(0, sigma, big)
            run_case(f"bending off {offset:.0f}px noise {sigma:.0%}", r, c, fb, clean=ref_b,
                     sigma=sigma, roi=roi_b, grad=kappa_grad, search=24,
                     do_baseline=do_b and sigma == 0.0, threads=th)
    speed(args.repeats)
    sample3(th, do_b, args.sample3)
    sinusoid_sweep(th)
    return 0


if __name__ == "__main__":
    sys.exit(main())

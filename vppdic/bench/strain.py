"""``vppdic bench strain``: time of the strain fit on a camera-scale frame (~30,000 points).

Prints the median wall time of :func:`vppdic.strain.strain_field` on a ``ny x nx`` grid with a
few NaN holes, and the ratio against a naive baseline run in the same process: a per-point
``numpy.linalg.lstsq`` plane fit over the same window, timed on a random subset of points
and scaled to the full grid. Also checks that both give the same strain on that subset.
"""
from __future__ import annotations

import argparse
import platform
import sys
import time

import numpy as np
import xarray as xr

from vppdic.strain import strain_field


def _frame(ny: int, nx: int, step: float, seed: int = 0) -> xr.Dataset:
    rng = np.random.default_rng(seed)
    x, y = 20 + step * np.arange(nx), 20 + step * np.arange(ny)
    X, Y = np.meshgrid(x, y)
    u = 3e-3 * X - 1e-3 * Y + 1e-6 * X * Y + rng.normal(0, 0.005, X.shape)
    v = 1e-3 * X + 2e-3 * Y + rng.normal(0, 0.005, X.shape)
    holes = rng.random(X.shape) < 0.01
    u[holes] = np.nan
    v[holes] = np.nan
    return xr.Dataset({"u": (("y", "x"), u), "v": (("y", "x"), v)},
                      coords={"x": x, "y": y}, attrs={"subset_px": 25})


def _naive(u, v, step, window, points):
    """Per-point least-squares plane fit (the baseline)."""
    h = window // 2
    ny, nx = u.shape
    out = []
    for j, i in points:
        ys = slice(max(j - h, 0), min(j + h + 1, ny))
        xs = slice(max(i - h, 0), min(i + h + 1, nx))
        dy, dx = np.mgrid[ys, xs]
        dx, dy = (dx - i) * step, (dy - j) * step
        uu, vv = u[ys, xs], v[ys, xs]
        ok = np.isfinite(uu) & np.isfinite(vv)
        A = np.column_stack([np.ones(ok.sum()), dx[ok], dy[ok]])
        cu = np.linalg.lstsq(A, uu[ok], rcond=None)[0]
        cv = np.linalg.lstsq(A, vv[ok], rcond=None)[0]
        out.append((cu[1], cv[2]))
    return np.array(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="vppdic bench strain", description=__doc__)
    ap.add_argument("--ny", type=int, default=100)
    ap.add_argument("--nx", type=int, default=300)
    ap.add_argument("--step", type=float, default=8.0)
    ap.add_argument("--window", type=int, default=9)
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--baseline-points", type=int, default=400)
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    ds = _frame(args.ny, args.nx, args.step)
    strain_field(ds, window=args.window)  # warm-up
    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        s = strain_field(ds, window=args.window)
        times.append(time.perf_counter() - t0)
    t_fast = float(np.median(times))
    rng = np.random.default_rng(1)
    ok = np.argwhere(np.isfinite(s.exx.values))
    pts = ok[rng.choice(len(ok), size=min(args.baseline_points, len(ok)), replace=False)]
    t0 = time.perf_counter()
    ref = _naive(ds.u.values, ds.v.values, args.step, args.window, pts)
    t_naive_pt = (time.perf_counter() - t0) / len(pts)
    t_naive = t_naive_pt * ds.u.size
    diff = max(np.abs(s.exx.values[pts[:, 0], pts[:, 1]] - ref[:, 0]).max(),
               np.abs(s.eyy.values[pts[:, 0], pts[:, 1]] - ref[:, 1]).max())
    n = ds.u.size
    print(f"machine: {platform.machine()} {platform.processor() or ''} python "
          f"{platform.python_version()}")
    print(f"strain_field: {n} points ({args.ny} x {args.nx}), window {args.window}: "
          f"median {t_fast * 1e3:.1f} ms over {args.repeats} runs "
          f"({n / t_fast / 1e6:.2f} M points/s); target < 50 ms")
    print(f"naive per-point lstsq: {t_naive_pt * 1e6:.0f} us/point on {len(pts)} points "
          f"-> {t_naive:.2f} s per frame (extrapolated)")
    print(f"speed-up vs naive: {t_naive / t_fast:.0f}x; max |difference| on the subset: "
          f"{diff:.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""``vppdic bench strain``: time of the strain fit on a camera-scale frame (~30,000 points).

Prints the median wall time of :func:`vppdic.strain.strain_field` on a ``ny x nx`` grid with a
few NaN holes, and the ratio against a naive baseline run in the same process: a per-point
``numpy.linalg.lstsq`` plane fit over the same window, timed on a random subset of points
and scaled to the full grid. Also checks that both give the same strain on that subset.

``--accuracy`` adds an end-to-end study: an analytic speckle render (vppdic.synth)
of exact beam kinematics at 0.051 mm/px with 0.7% camera noise, correlated by vppdic.dic, then
strain and profiles; prints the static strain noise floor for several windows and the
neutral-axis, curvature and thinning errors against the exact truth.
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


def accuracy(noise: float = 0.007, pixel_size_mm: float = 0.051, height_mm: float = 40.0,
             span_mm: float = 60.0, seed: int = 7) -> None:
    """End-to-end accuracy on rendered beam frames (prints; see the module docstring)."""
    from vppdic.config import StrainConfig
    from vppdic.dic import Correlator
    from vppdic.stages.strain import compute_profiles
    from vppdic.synth.beam import BeamKinematics
    from vppdic.synth.fields import SpecimenToPixels
    from vppdic.synth.render import covariance_from_jacobian, render_dots
    from vppdic.synth.speckle import make_dots

    p, h = pixel_size_mm, height_mm
    rows, cols = int(h / p) + 80, int(span_mm / p)
    ox, oy = cols / 2, rows / 2
    dots = make_dots(seed, (-20, cols + 20), (-20, rows + 20), mean_radius_px=2.75)
    rng = np.random.default_rng(seed + 1)

    def image(kin):
        f = SpecimenToPixels(kin, p, ox, oy)
        u, v = f.displacement(dots.x, dots.y)
        ux, uy, vx, vy = f.gradient(dots.x, dots.y)
        cov = covariance_from_jacobian(dots.sigma, 1 + ux, uy, vx, 1 + vy)
        s = render_dots((rows, cols), dots.x + u, dots.y + v, *cov, dots.amp)
        img = 255 * (0.12 + 0.76 * np.clip(s, 0, 1))
        return img + rng.normal(0, noise * 255, img.shape)

    # (curvature 1/mm, neutral axis mm, bottom thinning zone mm): frame 0 is a static pair
    states = [(0.0, 0.0, 0.0), (1.0e-4, 1.0, 0.05), (2.5e-4, 3.0, 0.2), (6e-4, 6.0, 0.5)]
    # frame 0 (the static pair) has no motion at all, the loaded frames a 0.5 mm rigid drop
    kins = [BeamKinematics(h, k, y, 0.3, t, 4.0, 0.5 if k else 0.0) for k, y, t in states]
    t0 = time.perf_counter()
    c = Correlator(image(kins[0]), subset=25, step=8, roi={
        "x_min_px": 40, "x_max_px": cols - 41, "y_min_px": int(oy - h / 2 / p) + 12,
        "y_max_px": int(oy + h / 2 / p) - 12})
    frames = [c.to_dataset(c.run(image(k), None)) for k in kins]
    seq = xr.concat([f[["u", "v", "status"]] for f in frames], dim="frame")
    seq = seq.assign_coords(frame=np.arange(len(kins)))
    seq.attrs.update(frames[0].attrs)
    print(f"accuracy scene: {rows} x {cols} px at {p} mm/px, noise {100 * noise:.2f}% of range, "
          f"{seq.sizes['y'] * seq.sizes['x']} DIC points, render+DIC {time.perf_counter() - t0:.1f} s")
    sd_u = float(np.nanstd(seq.u.values[0]))
    print(f"static displacement noise: std u {sd_u:.2e} px, v {np.nanstd(seq.v.values[0]):.2e} px")
    for w in (7, 9, 11, 13):
        s0 = strain_field(seq.isel(frame=[0]), window=w)
        full = s0.valid.values[0] == w * w
        indep = sd_u / (8 * np.sqrt(w * w * (w * w - 1) / 12))
        print(f"  window {w:2d} (VSG {s0.attrs['vsg_px']:.0f} px): static std exx "
              f"{np.nanstd(s0.exx.values[0][full]):.2e} eyy {np.nanstd(s0.eyy.values[0][full]):.2e}"
              f" (independent-noise plane fit: {indep:.2e})")
    prof = compute_profiles(strain_field(seq), seq, height_mm=h, pixel_size_mm=p, origin_x_px=ox,
                            origin_y_px=oy, config=StrainConfig())
    for i, k in enumerate(kins[1:], start=1):
        print(f"  frame {i}: top strain {k.top_strain:+.2e}  NA error "
              f"{prof.neutral_axis_mm.values[i] - k.neutral_axis_mm:+.4f} mm (std "
              f"{prof.neutral_axis_std_mm.values[i]:.4f})  curvature error "
              f"{prof.curvature_per_mm.values[i] / k.curvature_per_mm - 1:+.2%}  thinning "
              f"{k.thinning_mm:.4f} mm: edges error {prof.thinning_edges_mm.values[i] - k.thinning_mm:+.4f}"
              f", integral error {prof.thinning_integral_mm.values[i] - k.thinning_mm:+.4f} mm")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--ny", type=int, default=100)
    ap.add_argument("--nx", type=int, default=300)
    ap.add_argument("--step", type=float, default=8.0)
    ap.add_argument("--window", type=int, default=9)
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--baseline-points", type=int, default=400)
    ap.add_argument("--accuracy", action="store_true",
                    help="also run the end-to-end render -> DIC -> strain accuracy study (~30 s)")
    ap.add_argument("--noise", type=float, default=0.007, help="camera noise, fraction of range")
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
    if args.accuracy:
        accuracy(noise=args.noise)
    return 0


if __name__ == "__main__":
    sys.exit(main())

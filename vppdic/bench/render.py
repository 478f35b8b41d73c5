"""Renderer benchmark: time per camera frame and pixel-integration convergence (docs/design.md §4.1).

``vppdic bench render [--frames 270 540] [--threads 2]`` (or ``python -m vppdic.bench.render``)
renders frames of the shipped scene ``fullscale-S50-91kPa`` (2448 x 2048 px, ~90k dots) and
prints wall time per frame (median of ``--repeat``), split into dot rendering, face mask and
effects, with ratios against a baseline measured in the same process (one 0.7 % noise image
of the same size: numpy's Gaussian generator, a fixed amount of work). Then, on a crop, the
convergence of the pixel integral: grey RMS between supersampling s and 2 s, and the
equivalent displacement error RMS(dI) / RMS(|grad I|) [px].
"""
from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from vppdic.resources import scene_path

SCENE = scene_path("fullscale-S50-91kPa")


def _best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def subset_shift_px(diff, gx, gy, subset: int = 25) -> float:
    """Largest |Gauss-Newton displacement| a grey-level error ``diff`` induces on 25 x 25
    subsets: solve [sum gx gx, sum gx gy; ., sum gy gy] d = sum diff * g per subset."""
    n = diff.shape[0] // subset
    worst = 0.0
    for i in range(n):
        for j in range(n):
            sl = np.s_[i * subset:(i + 1) * subset, j * subset:(j + 1) * subset]
            a, b, c = (gx[sl] ** 2).sum(), (gx[sl] * gy[sl]).sum(), (gy[sl] ** 2).sum()
            r = np.array([(diff[sl] * gx[sl]).sum(), (diff[sl] * gy[sl]).sum()])
            if a * c - b * b > 1e-9:
                worst = max(worst, float(np.abs(np.linalg.solve([[a, b], [b, c]], r)).max()))
    return worst


def main(argv=None) -> int:
    import numba

    from vppdic.synth import render
    from vppdic.synth.effects import apply_intensity_effects
    from vppdic.synth.scene import load_scene

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(SCENE))
    ap.add_argument("--frames", type=int, nargs="+", default=[0, 270, 540])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    numba.set_num_threads(max(1, min(args.threads, numba.config.NUMBA_NUM_THREADS)))
    scene = load_scene(args.scene)
    rows, cols = scene.shape
    print(f"machine: {platform.machine()} {platform.processor() or ''} cores={numba.config.NUMBA_NUM_THREADS} "
          f"threads={numba.get_num_threads()}  scene={scene.name} {cols}x{rows} px, {len(scene.dots)} dots, "
          f"supersampling {scene.speckle['supersampling']}")
    scene.render_frame(0)  # JIT compile / caches
    rng = np.random.default_rng(0)
    t_base, _ = _best(lambda: rng.standard_normal((rows, cols)), args.repeat)
    print(f"baseline (one {cols}x{rows} Gaussian noise image): {t_base * 1e3:.0f} ms")
    for f in args.frames:
        f = min(f, scene.n_frames - 1)
        t_map, mapped = _best(lambda: scene.mapped_dots(f), args.repeat)
        t_dots, S = _best(lambda: render.render_dots(scene.shape, *mapped, scene.dots.amp,
                                                     supersampling=int(scene.speckle["supersampling"])), args.repeat)
        t_mask, _ = _best(lambda: scene.face_mask(f), args.repeat)
        clean = scene.render_clean(f)
        t_fx, _ = _best(lambda: apply_intensity_effects(clean, scene.effects, frame=f, seed=scene.seed,
                                                        full_scale=scene.full_scale), args.repeat)
        t_all, _ = _best(lambda: scene.render_frame(f), args.repeat)
        print(f"frame {f:4d}: total {t_all:.3f} s/frame ({t_all / t_base:.1f} x baseline) | map {t_map:.3f} "
              f"dots {t_dots:.3f} mask {t_mask:.3f} effects {t_fx:.3f} s  -> {'PASS' if t_all < 2.0 else 'FAIL'} (< 2 s)")
    # convergence on a 512 x 512 crop of the last frame (sheared, curved dots)
    f = scene.n_frames - 1
    px, py, sxx, sxy, syy = scene.mapped_dots(f)
    du, dv = scene.truth_displacement(f, np.array([scene.origin_x_px]), np.array([scene.origin_y_px]))
    r0, c0 = int(scene.origin_y_px + dv[0]) - 256, int(scene.origin_x_px + du[0]) - 256  # on the beam
    crop = (512, 512)
    imgs = {s: scene.full_scale * scene.speckle["depth"] * render.render_dots(
        crop, px - c0, py - r0, sxx, sxy, syy, scene.dots.amp, supersampling=s) for s in (2, 4, 8, 16, 32)}
    gy, gx = np.gradient(imgs[32])
    g = float(np.sqrt(np.mean(gx**2 + gy**2)))
    for s in (2, 4, 8, 16):
        d = float(np.sqrt(np.mean((imgs[s] - imgs[2 * s]) ** 2)))
        e = float(np.sqrt(np.mean((imgs[s] - imgs[32]) ** 2)))
        shift = subset_shift_px(imgs[s] - imgs[32], gx, gy)
        print(f"supersampling {s:2d} -> {2 * s:2d}: {d:.4f} grey RMS; vs 32: {e:.4f} grey RMS "
              f"(per pixel {e / g:.5f} px); 25x25-subset equivalent shift max {shift:.2e} px")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())

"""DIC of an image sequence: :func:`correlate_sequence`.

Displacements of the frame-0 subset centres to every frame, dims ("frame", "y", "x").

* ``reference_update_every = 0``: every frame is correlated to frame 0, warm-started from
  the two previous frames (linear extrapolation of the warp, accumulated along the test); if
  the warm start loses points, the frame is redone from seeds searched around the prediction.
* ``reference_update_every = N``: incremental mode for large deformation. Frames r, r+N, ...
  become references; frames in (r, r+N] are correlated to frame r on a new grid that covers
  where the frame-0 points have moved (the ROI follows the specimen), and the results are
  composed back to frame 0 by interpolating the r->k field at the moved points:
  d_0k(X) = d_0r(X) + d_rk(X + d_0r(X)).
* ``restart_every = M`` (> 0): warm starts are discarded at frames 1, M, 2M, ... where the
  seeds are searched over the whole image; the result of a frame then depends only on the
  frames since its restart, so a job processing frames [a, b) with a on a restart frame
  gives exactly the rows of an uninterrupted run (frame chunks of the workflow). In the
  incremental mode a chunk replays the sequence from frame 0 (the reference chain), so the
  same holds at a higher cost.
Frame 0 is zero motion (status OK) wherever the reference subset is usable.
"""
from __future__ import annotations

import logging
import os
from typing import Sequence

import numpy as np
import xarray as xr
from tqdm import tqdm

from vppdic.dic.engine import (PARAM_META, SECOND_ORDER_META, SIGMA_NAMES, Correlator,
                               DicResult, set_threads)
from vppdic.io.images import read_frame
from vppdic.status import Status

log = logging.getLogger(__name__)


def _get(frames, k):
    f = frames[k]
    return read_frame(f) if isinstance(f, (str, os.PathLike)) else np.asarray(f)


def _bilinear_field(ds_params, status, gx, gy, px, py):
    """Warp parameters (n, 6) of the r->k field at points (px, py); NaN + status if no
    valid neighbour. Bilinear where the 4 surrounding grid points are valid, else the affine
    warp of the nearest valid one of them re-centred on the point."""
    ny, nx = status.shape
    fx = np.clip((px - gx[0]) / (gx[1] - gx[0] if nx > 1 else 1.0), 0, max(nx - 1, 0))
    fy = np.clip((py - gy[0]) / (gy[1] - gy[0] if ny > 1 else 1.0), 0, max(ny - 1, 0))
    i0 = np.minimum(np.floor(fx).astype(int), max(nx - 2, 0))
    j0 = np.minimum(np.floor(fy).astype(int), max(ny - 2, 0))
    i1, j1 = np.minimum(i0 + 1, nx - 1), np.minimum(j0 + 1, ny - 1)
    tx, ty = fx - i0, fy - j0
    out = np.full((px.size, 6), np.nan)
    st = np.full(px.size, int(Status.NOT_CONVERGED), np.uint8)
    corners = [(j0, i0, (1 - tx) * (1 - ty)), (j0, i1, tx * (1 - ty)),
               (j1, i0, (1 - tx) * ty), (j1, i1, tx * ty)]
    valid = np.ones(px.size, bool)
    acc = np.zeros((px.size, 6))
    for j, i, w in corners:
        valid &= status[j, i] == Status.OK
        acc += w[:, None] * np.nan_to_num(ds_params[j, i])
    out[valid] = acc[valid]
    st[valid] = Status.OK
    # fallback: nearest valid corner's affine warp
    best = np.full(px.size, np.inf)
    for j, i, _w in corners:
        ok = (~valid) & (status[j, i] == Status.OK)
        d = (gx[i] - px) ** 2 + (gy[j] - py) ** 2
        take = ok & (d < best)
        if np.any(take):
            p = ds_params[j[take], i[take]]
            ddx, ddy = px[take] - gx[i[take]], py[take] - gy[j[take]]
            q = p.copy()
            q[:, 0] = p[:, 0] + p[:, 1] * ddx + p[:, 2] * ddy
            q[:, 3] = p[:, 3] + p[:, 4] * ddx + p[:, 5] * ddy
            out[take] = q
            st[take] = Status.OK
            best[take] = d[take]
    # failed everywhere: report the status of the nearest grid point
    bad = st != Status.OK
    if np.any(bad):
        st[bad] = status[np.rint(fy[bad]).astype(int), np.rint(fx[bad]).astype(int)]
        st[bad & (st == Status.OK)] = Status.NOT_CONVERGED
    return out, st


def _compose(p0r, prk):
    """Warp 0 -> k at frame-0 points from the warp 0 -> r and the r -> k warp evaluated at the
    moved points (both (n, 6), project order): translations add, F_0k = F_rk F_0r."""
    from vppdic.dic.shape import from_matrix, to_matrix

    m = to_matrix(prk)[..., :2, :2] @ to_matrix(p0r)[..., :2, :2]
    full = np.zeros(p0r.shape[:-1] + (3, 3))
    full[..., :2, :2] = m
    full[..., 2, 2] = 1.0
    out = from_matrix(full)
    out[..., 0] = p0r[..., 0] + prk[..., 0]
    out[..., 3] = p0r[..., 3] + prk[..., 3]
    return out


class SequenceRun:
    """A sequence correlation as an iterator over its frames (see the module docstring).

    ``base`` is the frame-0 :class:`~vppdic.dic.engine.Correlator` (grid, attributes);
    iterating yields ``(k, DicResult)`` for every frame k of ``frames = (start, stop)`` in
    order, so a caller can write each frame and drop it: memory does not grow with the
    number of frames. Frames before ``start`` that the warm-start history or the reference
    chain needs are correlated but not yielded. Arguments as :func:`correlate_sequence`.
    """

    def __init__(self, frames_or_paths: Sequence | np.ndarray, *,
                 reference_update_every: int = 0, restart_every: int = 0,
                 frames: tuple[int, int] | None = None, threads: int | None = None,
                 progress: bool = True, **kwargs):
        set_threads(threads)
        n_frames = len(frames_or_paths)
        if n_frames < 1:
            raise ValueError("frames_or_paths: give at least one frame")
        if reference_update_every < 0 or restart_every < 0:
            raise ValueError("reference_update_every / restart_every: use 0 or a positive count")
        start, stop = (0, n_frames) if frames is None else (int(frames[0]), int(frames[1]))
        if not 0 <= start < stop <= n_frames:
            raise ValueError(f"frames={frames!r}: need 0 <= start < stop <= {n_frames}")
        self.frames_or_paths = frames_or_paths
        self.start, self.stop = start, stop
        self.every, self.restart_every = int(reference_update_every), int(restart_every)
        self.progress = progress
        self.kwargs = kwargs
        self.ref0 = _get(frames_or_paths, 0)
        self.base = Correlator(self.ref0, **kwargs)

    @property
    def keep(self) -> list[int]:
        return list(range(self.start, self.stop))

    def __iter__(self):
        base, every, restart_every = self.base, self.every, self.restart_every
        start, stop = self.start, self.stop
        n = base.grid.size
        zero = base.run(self.ref0)
        if start == 0:
            yield 0, zero
        first = 1  # incremental mode (or no restarts) replays from frame 1
        if every == 0 and restart_every > 0:
            first = max(1, (max(start, 1) // restart_every) * restart_every)
        hist: list[np.ndarray] = []
        corr, p0r = base, np.zeros((n, 6))  # current reference, warp 0 -> r at frame-0 points
        st0r = zero.status.copy()
        r_index = 0
        it = range(first, stop)
        for k in tqdm(it, desc="dic", unit="frame", disable=not self.progress or len(it) < 2):
            cur = _get(self.frames_or_paths, k)
            restart = k == first or (restart_every > 0 and k % restart_every == 0)
            if every == 0:
                out = _frame_to_reference(corr, cur, hist, restart)
                local = out.params
            else:
                out, local = _frame_incremental(corr, base, cur, p0r, st0r, hist, restart)
            if restart:  # history starts again at a restart (chunks see the same history)
                hist = []
            hist = ([local] + hist)[:2]
            if k >= start:
                yield k, out
            if every and (k - r_index) == every:
                p0r = out.params[:, :6].copy()
                st0r = out.status.copy()
                ok = out.status == Status.OK
                corr = _moved_correlator(base, cur, p0r, ok, self.kwargs)
                r_index = k
                hist = []

    def datasets(self, frame_times_s: Sequence[float] | None = None, block: int = 8):
        """Iterate Datasets (dims frame, y, x) of ``block`` consecutive frames each (the last
        one shorter), as :func:`correlate_sequence` would hold them. Blocks of a few frames
        keep memory flat in frames (8 frames of 22,892 points are 14 MB of results)
        while the per-call cost of building a Dataset and of writing each variable to the
        file is paid once per block, not once per frame."""
        if block < 1:
            raise ValueError(f"block={block!r}: give at least one frame per block")
        results: dict = {}
        for k, out in self:
            results[k] = out
            if len(results) == block:
                yield _stack(self.base, results, list(results), frame_times_s, self.every,
                             self.restart_every)
                results = {}
        if results:
            yield _stack(self.base, results, list(results), frame_times_s, self.every,
                         self.restart_every)


def correlate_sequence(frames_or_paths: Sequence | np.ndarray, *, reference_update_every: int = 0,
                       restart_every: int = 0, frames: tuple[int, int] | None = None,
                       frame_times_s: Sequence[float] | None = None, threads: int | None = None,
                       progress: bool = True, **kwargs) -> xr.Dataset:
    """Correlate every frame of a sequence to frame 0 (see the module docstring), in memory.

    ``frames_or_paths``: a (frames, rows, cols) array or a list of arrays / image paths.
    ``frames = (start, stop)`` returns only those frames (frame 0 is always the reference).
    Other keyword arguments are those of :func:`vppdic.dic.correlate` (subset, step, roi,
    mask, shape_function, interpolation, presmoothing, max_iterations, convergence_tol,
    min_zncc, min_contrast, search_px, max_sigma_px, consistency_sigmas, min_subset). In the
    incremental mode the second-order terms of a quadratic warp are not composed across
    references (NaN). For long sequences iterate a :class:`SequenceRun` and write each frame
    instead (the DIC stage does: memory flat in frames).
    """
    run = SequenceRun(frames_or_paths, reference_update_every=reference_update_every,
                      restart_every=restart_every, frames=frames, threads=threads,
                      progress=progress, **kwargs)
    results = dict(iter(run))
    return _stack(run.base, results, run.keep, frame_times_s, reference_update_every,
                  restart_every)


def _frame_to_reference(corr: Correlator, cur, hist, restart):
    """One frame against frame 0 with warm start (or a full-image seed search on restart)."""
    if restart or not hist:
        return _restart(corr, cur)
    guess = hist[0] if len(hist) == 1 else 2 * hist[0] - hist[1]
    out = corr.run(cur, guess)
    prev_ok = np.count_nonzero(np.isfinite(hist[0][:, 0]))
    if np.count_nonzero(out.status == Status.OK) < 0.98 * prev_ok:
        log.info("warm start lost points; re-seeding around the prediction")
        out = corr.run(cur, guess[:, [0, 3]])
    return out


def _restart(corr: Correlator, cur):
    saved = corr.search
    corr.search = max(corr.shape)
    try:
        return corr.run(cur)
    finally:
        corr.search = saved


def _moved_correlator(base: Correlator, image, p0r, ok, kwargs) -> Correlator:
    """Correlator on ``image`` (the new reference) whose grid covers the moved frame-0 points."""
    px = base.xs + p0r[:, 0]
    py = base.ys + p0r[:, 3]
    s = base.step
    roi = {"x_min_px": int(np.floor(np.nanmin(px[ok]))) - s,
           "x_max_px": int(np.ceil(np.nanmax(px[ok]))) + s,
           "y_min_px": int(np.floor(np.nanmin(py[ok]))) - s,
           "y_max_px": int(np.ceil(np.nanmax(py[ok]))) + s}
    kw = {k: v for k, v in kwargs.items() if k not in ("roi", "mask")}
    return Correlator(image, roi=roi, **kw)


def _frame_incremental(corr: Correlator, base: Correlator, cur, p0r, st0r, hist, restart):
    """Frame k against the current reference r, composed back to frame-0 points; returns the
    composed result and the r -> k warps on the reference's own grid (the warm-start history)."""
    res = _frame_to_reference(corr, cur, hist, restart)
    if corr is base:
        return res, res.params
    ny, nx = corr.grid.shape
    px = base.xs + p0r[:, 0]
    py = base.ys + p0r[:, 3]
    have = np.isfinite(px) & np.isfinite(py)
    prk = np.full((base.grid.size, 6), np.nan)
    st = st0r.copy()
    q, sq = _bilinear_field(res.params[:, :6].reshape(ny, nx, 6), res.status.reshape(ny, nx),
                            corr.grid.x,
                            corr.grid.y, px[have], py[have])
    prk[have], st[have] = q, sq
    p0k = _compose(np.nan_to_num(p0r[:, :6]), np.nan_to_num(prk))
    p0k[~(have & (st == Status.OK))] = np.nan
    if res.params.shape[1] > 6:  # second-order terms are not composed across references
        p0k = np.concatenate([p0k, np.full((p0k.shape[0], res.params.shape[1] - 6), np.nan)],
                             axis=1)
    zn = np.full(base.grid.size, np.nan)
    it = np.zeros(base.grid.size, np.int32)
    jj = np.clip(np.rint((py[have] - corr.grid.y[0]) / corr.step).astype(int), 0, ny - 1)
    ii = np.clip(np.rint((px[have] - corr.grid.x[0]) / corr.step).astype(int), 0, nx - 1)
    zn[have] = res.zncc.reshape(ny, nx)[jj, ii]
    it[have] = res.iterations.reshape(ny, nx)[jj, ii]
    sig = np.full((base.grid.size, 2), np.nan)
    sig[have] = res.sigma.reshape(ny, nx, 2)[jj, ii]
    sig[~(have & (st == Status.OK))] = np.nan
    return DicResult(p0k, zn, it, st, sig), res.params


def _stack(base: Correlator, results, keep, frame_times_s, every, restart) -> xr.Dataset:
    shp = base.grid.shape
    nf = len(keep)
    ds0 = base.to_dataset(results[keep[0]])
    npar = results[keep[0]].params.shape[1]
    p = np.stack([results[k].params for k in keep]).reshape((nf,) + shp + (npar,))
    names = [n for n in ds0.data_vars if n in PARAM_META or n in SECOND_ORDER_META]
    data = {name: (("frame", "y", "x"), p[..., j], ds0[name].attrs)
            for j, name in enumerate(names)}
    data["zncc"] = (("frame", "y", "x"),
                    np.stack([results[k].zncc for k in keep]).reshape((nf,) + shp),
                    ds0["zncc"].attrs)
    data["status"] = (("frame", "y", "x"),
                      np.stack([results[k].status for k in keep]).reshape((nf,) + shp)
                      .astype(np.uint8), ds0["status"].attrs)
    data["iterations"] = (("frame", "y", "x"),
                          np.stack([results[k].iterations for k in keep]).reshape((nf,) + shp),
                          ds0["iterations"].attrs)
    for c, name in enumerate(SIGMA_NAMES):
        data[name] = (("frame", "y", "x"),
                      np.stack([results[k].sigma[:, c] for k in keep]).reshape((nf,) + shp),
                      ds0[name].attrs)
    data["subset_px"] = ds0["subset_px"]
    if 0 in keep:  # frame 0: exact zero motion where the reference subset is usable
        i0 = keep.index(0)
        for name in names[1:]:
            if name != "v":
                data[name][1][i0][np.isfinite(data["u"][1][i0])] = 0.0
    coords = {"frame": ("frame", np.asarray(keep, dtype=np.int64), {"units": "1",
                                                                    "long_name": "frame index"}),
              "y": ds0["y"], "x": ds0["x"]}
    ds = xr.Dataset(data, coords=coords, attrs=base.attrs())
    ds.attrs["reference_update_every"] = int(every)
    ds.attrs["restart_every"] = int(restart)
    if frame_times_s is not None:
        t = np.asarray(frame_times_s, dtype=np.float64)[keep]
        ds["frame_time_s"] = ("frame", t, {"units": "s", "long_name": "frame time"})
    return ds

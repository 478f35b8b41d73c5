"""Subset DIC of one image pair: :func:`correlate` and the reusable :class:`Correlator`.

Pipeline (Table III defaults): normalise intensities, Gaussian presmoothing, prefilter the
cubic B-spline once per frame, reference gradients of the interpolant, integer-pixel seeds
(:mod:`vppdic.dic.guess`), IC-GN with ZNSSD per subset (:mod:`vppdic.dic.icgn`) with
reliability-guided propagation, or warm starts from a given guess. Every point ends with a
:class:`vppdic.status.Status`; non-OK points carry NaN. Texture criterion, predicted error,
consistency check, shrinking subsets and the quadratic shape function: ``docs/dic.md``.

Why longer than 400 lines: :class:`Correlator` is one frame's pipeline over shared
per-reference state (prepared subsets, half sizes, tolerances, predicted errors): seeds, warm
starts, propagation and the post-solve checks call each other through that state; the pure
parts already live in :mod:`~vppdic.dic.checks`, :mod:`~vppdic.dic.guess`,
:mod:`~vppdic.dic.quality`, :mod:`~vppdic.dic.result` and :mod:`~vppdic.dic.warmstart`.
"""
from __future__ import annotations

import logging

import numba
import numpy as np
import xarray as xr

from vppdic.dic import guess as _guess
from vppdic.dic import checks, icgn, interp, quality
from vppdic.dic import warmstart as _warmstart
from vppdic.dic.grid import half_sizes, make_grid, masked_points, tile_order
from vppdic.dic.images import PRESMOOTHING, as_float, prepare
from vppdic.dic.result import (N_PARAMS, PARAM_META, SECOND_ORDER_META, SHAPE_FUNCTIONS,  # noqa: F401
                               SIGMA_META, SIGMA_NAMES, SUBSET_META, DicResult,
                               from_kernel_layout, to_kernel_layout)
from vppdic.status import Status, flag_attrs

log = logging.getLogger(__name__)

#: IC-GN stops once the update norm is below this fraction of the subset's predicted random
#: error (or below ``convergence_tol``, whichever is larger): a smaller step cannot change
#: the result by a meaningful fraction of its own uncertainty (the error left after the last
#: step is the convergence rate, ~0.1, times the step: 2 % of sigma, 0.02 % of the variance)
TOL_SIGMA_FRACTION = 0.2
#: subset size at which ``max_iterations`` applies as given; smaller subsets (slower linear
#: convergence of Gauss-Newton on noisy data) get ``max_iterations * (25 / subset)^2``
CAP_REFERENCE_SUBSET = 25
#: reference subsets predicted (from the image noise) above this multiple of max_sigma_px are
#: not attempted
PRESCREEN = 1.5
#: px beyond every position a subset can reach over which the B-spline prefilter of a frame
#: window forgets the window's edge (pole 0.268: 0.268^32 < 1e-18)
WINDOW_MARGIN = 32
#: a window larger than this fraction of the frame is not worth it: the whole frame is used
WINDOW_MAX_FRACTION = 0.8
#: largest disagreement [px] of the two neighbours bracketing a point for their Hermite
#: midpoint to be its warm start (a smooth field differs by its curvature term, << 1 px)
HERMITE_AGREEMENT_PX = 1.0
#: grid columns per band in which a parallel pass of the kernel visits its points
#: (:func:`vppdic.dic.grid.tile_order`): 32 points at step 8 are ~280 px, whose 29 stencil
#: rows of the four image-sized arrays (~260 KB) stay in a core's L2 cache
TILE_POINTS = 32


def set_threads(threads: int | None) -> int:
    """Set numba and OpenCV thread counts (Snakemake only sets OMP/BLAS; docs/design.md §5)."""
    import cv2

    n = numba.config.NUMBA_NUM_THREADS if threads is None else int(threads)
    if n < 1:
        raise ValueError(f"threads={threads!r}: use a positive thread count")
    n = min(n, numba.config.NUMBA_NUM_THREADS)
    numba.set_num_threads(n)
    cv2.setNumThreads(n)
    return n


class Correlator:
    """Reference frame, grid and method settings; correlate any number of current frames.

    The reference is prepared once (presmoothing, spline coefficients, gradients, seeds), so a
    sequence pays for it once per reference.
    """

    def __init__(self, reference: np.ndarray, *, subset: int = 25, step: int = 8, roi=None,
                 mask=None, shape_function: str = "affine", interpolation: str = "bspline3",
                 presmoothing: str = "gaussian5", max_iterations: int = 50,
                 convergence_tol: float = 1e-4, min_zncc: float = 0.9,
                 min_contrast: float = 0.0, search_px: int | None = None, n_seeds: int = 9,
                 regions: int = 2, max_sigma_px: float = 0.1,
                 consistency_sigmas: float = 5.0, min_subset: int = 11):
        if int(subset) != subset or subset < 5 or subset % 2 == 0:
            raise ValueError(f"subset={subset!r}: use an odd subset size >= 5 px (Table III: 25)")
        if str(shape_function) not in SHAPE_FUNCTIONS:
            raise ValueError(f"shape_function={shape_function!r}: use one of {SHAPE_FUNCTIONS}")
        if str(presmoothing) not in PRESMOOTHING:
            raise ValueError(f"presmoothing={presmoothing!r}: use one of {sorted(PRESMOOTHING)}")
        if int(max_iterations) < 1:
            raise ValueError(f"max_iterations={max_iterations!r}: allow at least 1 iteration")
        if not 0 < float(convergence_tol) < 1:
            raise ValueError(f"convergence_tol={convergence_tol!r}: use a value in (0, 1) px")
        if int(min_subset) != min_subset or min_subset < 5 or min_subset % 2 == 0:
            raise ValueError(f"min_subset={min_subset!r}: use an odd size of at least 5 px")
        if not float(max_sigma_px) > 0:
            raise ValueError(f"max_sigma_px={max_sigma_px!r}: use a positive bound [px]")
        if not float(consistency_sigmas) > 0:
            raise ValueError(f"consistency_sigmas={consistency_sigmas!r}: use a positive "
                             "number of predicted sigmas")
        self.kind = interp.kind_code(interpolation)
        self.subset = int(subset)
        self.h = self.subset // 2
        self.step = int(step)
        self.shape_function = str(shape_function)
        self.interpolation = str(interpolation)
        self.presmoothing = str(presmoothing)
        self.max_iterations = int(max_iterations)
        self.convergence_tol = float(convergence_tol)
        self.min_zncc = float(min_zncc)
        self.min_contrast = float(min_contrast)
        self.search = int(search_px) if search_px is not None else max(3 * self.subset, 64)
        self.n_seeds = int(n_seeds)
        self.max_sigma_px = float(max_sigma_px)
        self.min_subset = min(int(min_subset), int(subset))
        self.consistency_sigmas = float(consistency_sigmas)
        self.npar = N_PARAMS[self.shape_function]
        self.iteration_cap = int(np.ceil(self.max_iterations * max(
            1.0, (CAP_REFERENCE_SUBSET / self.subset) ** 2)))
        self.ref = prepare(reference, kind=self.kind, presmoothing=self.presmoothing,
                           reference=True, h=self.h, name="reference")
        self.shape = self.ref.shape
        self.grid = make_grid(self.shape, self.step, roi)
        self.xs, self.ys = self.grid.flat()
        self.nbr = self.grid.neighbours()
        # propagation regions: a fixed number (not the thread count), so that the result of
        # a frame does not depend on how many threads computed it
        nreg = max(1, int(regions))
        nreg = min(nreg, self.grid.shape[1])
        self.nreg = nreg
        self.region = np.ascontiguousarray(
            (np.arange(self.grid.size) % self.grid.shape[1]) * nreg // self.grid.shape[1],
            dtype=np.int64)
        self.masked = masked_points(self.grid, mask, self.shape)
        h = self.h
        # per-point half size: subsets shrink at mask edges and the image border
        hs, by_mask = half_sizes(self.grid, self.shape, h, self.min_subset // 2, mask,
                                 margin=PRESMOOTHING[self.presmoothing] // 2)
        self.inside = hs >= 0
        self.masked |= by_mask  # too close to the mask edge even for the smallest subset
        self.hs = np.where(self.inside & ~self.masked, hs, -1).astype(np.int64)
        self.kxs = self.xs  # kernel coordinates
        self.kys = self.ys
        self.deg = icgn.DEGREE[self.shape_function]
        #: storage type of the image-sized kernel inputs (float64; float32 only for the
        #: measurement of its effect in vppdic.bench.dic_speed)
        self.storage = np.float64
        self.width = 12 if self.deg == 2 else 6  # kernel parameter columns
        self.kv = self.width // 2  # kernel column of v
        self.refdata = self._prepare_subsets(np.flatnonzero(self.hs >= 0))
        self.score = self._seed_scores()
        self._texture(reference, self.refdata[8] == icgn.OK)

    def _prepare_subsets(self, idx):
        """Reference data of every subset, once (:func:`vppdic.dic.icgn.prepare_reference`):
        mean, deviation norm, Hessian Cholesky factor and a status per point."""
        n = self.grid.size
        npar = 2 * icgn.n_basis(self.deg)
        fm, df = np.full(n, np.nan), np.full(n, np.nan)
        chol = np.zeros((n, npar, npar))
        status = np.full(n, icgn.OUT_OF_IMAGE, np.uint8)
        status[self.masked] = Status.MASKED
        nodes = np.ascontiguousarray(self.ref.nodes, dtype=self.storage)
        fx = np.ascontiguousarray(self.ref.gx, dtype=self.storage)
        fy = np.ascontiguousarray(self.ref.gy, dtype=self.storage)
        icgn.prepare_reference(np.ascontiguousarray(idx, dtype=np.int64), self.kxs, self.kys,
                               self.hs, nodes, fx, fy, self.deg,
                               self.min_contrast * self.ref.range, fm, df, chol, status,
                               *self._shared_rows(idx, fx, fy))
        return (self.kxs, self.kys, nodes, fx, fy, fm, df, chol, status, self.hs)

    def _shared_rows(self, idx, fx, fy):
        """Row sums shared by the full-size subsets (:func:`vppdic.dic.icgn.row_moments`)."""
        full = idx[self.hs[idx] == self.h]
        if full.size == 0:
            return icgn.no_shared_rows(self.grid.size, self.deg)
        y0 = max(int(self.kys[full].min()) - self.h, 0)
        y1 = min(int(self.kys[full].max()) + self.h + 1, self.shape[0])
        col = (np.arange(self.grid.size) % self.grid.shape[1]).astype(np.int64)
        gxs = np.ascontiguousarray(self.grid.x, dtype=np.int64)
        R = icgn.row_moments(fx, fy, y0, y1, gxs, self.h, self.deg)
        return col, R, y0, self.h

    def _seed_scores(self) -> np.ndarray:
        """Texture of every full-size usable subset, sum over it of |grad f|^2 (the
        denominator of the Cramer-Rao bound), read from the Hessian's Cholesky factor: the
        Hessian's entries for the constant basis of u and v are sum f_x^2 and sum f_y^2, i.e.
        ``L[0, 0]^2`` and the squared norm of row ``n_basis`` of L. Seeds are picked among
        the best-scoring points; 0 elsewhere."""
        score = np.zeros(self.grid.size)
        chol, status = self.refdata[7], self.refdata[8]
        use = (self.hs == self.h) & (status == icgn.OK)
        nbv = icgn.n_basis(self.deg)
        score[use] = chol[use, 0, 0] ** 2 + np.sum(chol[use, nbv, :nbv + 1] ** 2, axis=1)
        return score

    def _texture(self, reference, usable):
        """Noise, the predicted random error of every usable reference subset (from the
        kernel's Hessian Cholesky factors) and the per-point stopping tolerance.

        Points whose noise-based prediction exceeds ``PRESCREEN x max_sigma_px`` are
        LOW_CONTRAST before any solving (the noise-based value overestimates by ~20 % on
        speckle); the final decision uses the measured residual (:meth:`_sigma`)."""
        raw, rng = as_float(reference, "reference")
        self.noise_measured = quality.noise_std(raw) / rng  # fraction of the range
        self.noise = max(self.noise_measured, quality.noise_floor(reference))
        self.gain = quality.presmoothing_gain(PRESMOOTHING[self.presmoothing])
        chol, df = self.refdata[7], self.refdata[6]
        self.fvar = np.where(usable, np.nan_to_num(df) ** 2, 0.0)
        self.inv_diag = quality.inverse_diagonal_cholesky(chol, usable, self.npar // 2)
        self.sigma_pred = quality.predicted_sigma(self.inv_diag,
                                                  2.0 * (self.noise * self.ref.range) ** 2)
        worst = np.max(self.sigma_pred, axis=1)
        self.low_texture = usable & ~(worst <= PRESCREEN * self.max_sigma_px)
        self.score[self.low_texture] = 0.0
        self.tols = np.full(self.grid.size, self.convergence_tol)
        fin = np.isfinite(worst)
        self.tols[fin] = np.maximum(self.convergence_tol, TOL_SIGMA_FRACTION * worst[fin])

    # ------------------------------------------------------------------ helpers
    def attrs(self) -> dict:
        return {"subset_px": self.subset, "step_px": self.step,
                "shape_function": self.shape_function, "interpolation": self.interpolation,
                "presmoothing": self.presmoothing, "criterion": "znssd",
                "max_iterations": self.max_iterations, "convergence_tol_px": self.convergence_tol,
                "min_zncc": self.min_zncc, "min_contrast": self.min_contrast,
                "search_px": self.search, "max_sigma_px": self.max_sigma_px,
                "consistency_sigmas": self.consistency_sigmas, "min_subset_px": self.min_subset,
                "iteration_cap": self.iteration_cap,
                "noise_std": self.noise, "noise_std_measured": self.noise_measured}

    def _args(self, cur):
        coef = np.ascontiguousarray(cur.coef.reshape(cur.shape), dtype=self.storage)
        return (self.refdata, (coef, np.int64(cur.origin[0]), np.int64(cur.origin[1])),
                self.h, self.kind, self.deg, self.iteration_cap, self.tols, self.min_zncc,
                float(self.subset))

    def _prepare_current(self, current, window=None):
        return prepare(current, kind=self.kind, presmoothing=self.presmoothing,
                       reference=False, h=self.h, name="current", window=window)

    def _window(self, prior):
        """Rows and columns of the current frame that a warm-started frame can read:
        the box of the predicted subset centres widened by what a subset may travel before
        it is declared DIVERGED (``subset`` px from its start), its half size stretched by
        the largest allowed gradient (0.5), the 4-tap stencil and ``WINDOW_MARGIN`` px over
        which the B-spline prefilter forgets the window's edge. None (the whole frame) if
        that covers most of the frame or nothing is predicted."""
        fin = np.all(np.isfinite(prior[:, [0, self.kv]]), axis=1) & (self.hs >= 0)
        if not fin.any():
            return None
        px = self.xs[fin] + prior[fin, 0]
        py = self.ys[fin] + prior[fin, self.kv]
        reach = self.subset + 1.5 * self.h + 2 + WINDOW_MARGIN
        rows, cols = self.shape
        y0 = max(int(np.floor(py.min() - reach)), 0)
        y1 = min(int(np.ceil(py.max() + reach)) + 1, rows)
        x0 = max(int(np.floor(px.min() - reach)), 0)
        x1 = min(int(np.ceil(px.max() + reach)) + 1, cols)
        if (y1 - y0) * (x1 - x0) > WINDOW_MAX_FRACTION * rows * cols:
            return None
        return (y0, y1, x0, x1)

    def _widen(self, current, cur, state, out, a):
        """After the warm start on a window: if any point still needs a seed search or left
        the window (OUT_OF_IMAGE although its reference subset is usable), prepare the whole
        frame and give those points a second chance by propagation from their solved
        neighbours on it. Returns the (possibly new) prepared frame and kernel arguments."""
        lost = (out[3] == icgn.OUT_OF_IMAGE) & (self.refdata[8] == icgn.OK)
        if not (lost.any() or (state == 0).any()):
            return cur, a
        cur = self._prepare_current(current)
        a = self._args(cur)
        state[lost] = 0
        sources = np.flatnonzero(out[3] == icgn.OK)
        if sources.size and (state == 0).any():
            icgn.propagate(sources, state, self.nbr, self.region, self.nreg, *a, *out)
        return cur, a

    def _solve(self, idx, p0, cur, out):
        idx = np.ascontiguousarray(idx, dtype=np.int64)
        if idx.size:
            a = self._args(cur)
            o = tile_order(idx, self.grid.shape[1], TILE_POINTS)
            icgn.solve_many(idx[o], np.ascontiguousarray(np.asarray(p0)[o], dtype=np.float64),
                            4 * numba.get_num_threads(), *a, *out)

    def _seed_round(self, todo, cur, out, state, prior):
        """Seeds among ``todo`` points: matchTemplate + IC-GN; returns the seeds solved OK."""
        cand = np.flatnonzero(todo)
        seeds = _guess.pick_seeds(cand, self.score, self.grid.shape, self.n_seeds)
        have = np.zeros(self.nreg, bool)
        have[self.region[seeds]] = True
        extra = [cand[self.region[cand] == r][np.argmax(self.score[cand[self.region[cand] == r]])]
                 for r in range(self.nreg) if not have[r] and np.any(self.region[cand] == r)]
        seeds = np.concatenate([seeds, np.asarray(extra, dtype=np.int64)])
        p0 = np.zeros((seeds.size, self.width))
        for j, s in enumerate(seeds):
            u0, v0 = prior[s] if np.all(np.isfinite(prior[s])) else (0.0, 0.0)
            u, v, _ = _guess.match(self.ref.smooth32, cur.smooth32, int(self.xs[s]),
                                   int(self.ys[s]), int(self.hs[s]), u0, v0, self.search)
            p0[j, 0], p0[j, self.kv] = u, v
        self._solve(seeds, p0, cur, out)
        state[seeds] = 1
        good = seeds[out[3][seeds] == icgn.OK]
        if good.size:  # a seed much worse than the best one matched a wrong peak
            bad = good[out[1][good] < out[1][good].max() - 0.1]
            out[3][bad] = Status.LOW_ZNCC
            out[0][bad] = np.nan
        self._check_isolated(seeds, out)
        self._isolated.append(seeds)
        return seeds[out[3][seeds] == icgn.OK]

    def _check_isolated(self, idx, out):
        """A point solved from its own template match (not from a solved neighbour) must be
        as reliable as the points solved so far: ZNCC >= max(min_zncc, 5th percentile of
        the OK points - 0.05), else LOW_ZNCC (a subset whose match left the image finds a
        wrong peak with a mediocre ZNCC)."""
        ok = out[3] == icgn.OK
        ok[idx] = False
        thr = self.min_zncc
        if np.count_nonzero(ok) >= 20:
            thr = max(thr, float(np.percentile(out[1][ok], 5)) - 0.05)
        bad = idx[(out[3][idx] == icgn.OK) & ~(out[1][idx] >= thr)]
        out[3][bad] = Status.LOW_ZNCC
        out[0][bad] = np.nan

    # ------------------------------------------------------------------ main
    def run(self, current: np.ndarray, initial_guess=None) -> DicResult:
        """Correlate one current frame (see :class:`DicResult`)."""
        if np.shape(current) != self.shape:
            raise ValueError(f"current: shape {np.shape(current)} differs from the reference "
                             f"{self.shape}; frames of one test must share the camera size")
        prior = self._initial(initial_guess)
        warm = prior.shape[1] >= 6
        if warm:
            prior = to_kernel_layout(prior, self.width)
        cur = self._prepare_current(current, self._window(prior) if warm else None)
        n = self.grid.size
        out = (np.full((n, self.width), np.nan), np.full(n, np.nan), np.zeros(n, np.int32),
               np.zeros(n, np.uint8))
        state = np.zeros(n, np.int8)
        state[self.masked] = 2
        out[3][self.masked] = Status.MASKED
        unusable = ~self.masked & (self.refdata[8] != icgn.OK)  # border / flat reference
        out[3][unusable] = self.refdata[8][unusable]
        state[unusable] = 1
        out[3][self.low_texture] = Status.LOW_CONTRAST
        state[self.low_texture] = 1
        a = self._args(cur)
        self._isolated = []
        if warm:  # warm start: every point from a guess, in parallel
            have = (state == 0) & np.all(np.isfinite(prior), axis=1)
            idx = self._warm(have, prior, cur, out)
            state[idx] = 1
            retry = idx[out[3][idx] != icgn.OK]
            state[retry] = 0  # failed warm starts get a second chance by propagation
            sources = idx[out[3][idx] == icgn.OK]
            if sources.size:
                icgn.propagate(sources, state, self.nbr, self.region, self.nreg, *a, *out)
            prior = prior[:, [0, self.kv]]
            if cur.window:
                cur, a = self._widen(current, cur, state, out, a)
        for _round in range(50):
            todo = state == 0
            if not todo.any():
                break
            seeds = self._seed_round(todo, cur, out, state, prior)
            if seeds.size:
                icgn.propagate(seeds, state, self.nbr, self.region, self.nreg, *a, *out)
        rest = np.flatnonzero(state == 0)  # never reached: solve each from its own prior
        if rest.size:
            p0 = np.zeros((rest.size, self.width))
            p0[:, 0] = np.nan_to_num(prior[rest, 0])
            p0[:, self.kv] = np.nan_to_num(prior[rest, 1])
            self._solve(rest, p0, cur, out)
            state[rest] = 1
            self._isolated.append(rest)
        if self._isolated:  # re-check every self-seeded point against the final OK set
            self._check_isolated(np.concatenate(self._isolated), out)
        for _ in range(3):  # flagging a wrong point can isolate the wrong point it seeded
            if not self._check_neighbours(out):
                break
        sigma = self._sigma(out)
        self._check_consistency(out, sigma)
        return DicResult(from_kernel_layout(out[0]), out[1], out[2], out[3], sigma)

    def _sigma(self, out) -> np.ndarray:
        """Random error (sigma_u, sigma_v) of every OK point from its Hessian and measured
        ZNSSD residual; OK points above ``max_sigma_px`` become LOW_CONTRAST (NaN)."""
        ok = out[3] == icgn.OK
        n_pix = (2 * np.maximum(self.hs, 0) + 1) ** 2
        s2 = quality.residual_variance(out[1], self.fvar, n_pix, self.npar, self.gain)
        sigma = np.full((self.grid.size, 2), np.nan)
        sigma[ok] = quality.predicted_sigma(self.inv_diag[ok], s2[ok])
        bad = ok & ~(np.max(sigma, axis=1) <= self.max_sigma_px)
        out[3][bad] = Status.LOW_CONTRAST
        out[0][bad] = np.nan
        sigma[bad] = np.nan
        return sigma

    def _check_consistency(self, out, reported) -> None:
        """INCONSISTENT points (:func:`vppdic.dic.checks.inconsistent`), judged with the
        reported sigmas but never below the noise-based prediction."""
        sigma = np.fmax(reported, self.sigma_pred)
        bad = checks.inconsistent(out[0], out[3] == icgn.OK, sigma, self.nbr, self.xs, self.ys,
                                  step=self.step, n_sigmas=self.consistency_sigmas, iv=self.kv)
        out[3][bad] = Status.INCONSISTENT
        out[0][bad] = np.nan
        reported[bad] = np.nan

    def _warm(self, have, prior, cur, out):
        """Warm start in three parallel passes, coarse to fine: the points of every fourth
        row and column from their own guess ``prior``; then the remaining points of every
        second row and column, then all others, each from the solution of its best solved
        neighbour one lattice step away (highest ZNCC among up to 8, re-centred on the
        point), or from its own guess if none is solved. The warp of a subset 1-2 grid
        steps away predicts a point far better than the extrapolation in time does, so the
        finer passes converge in about 2 iterations. Returns the points attempted."""
        ny, nx = self.grid.shape
        iy, ix = np.divmod(np.arange(self.grid.size), nx)
        done = np.zeros(self.grid.size, bool)
        attempted = []
        for stride in (4, 2, 1):
            level = np.flatnonzero(have & ~done & (iy % stride == 0) & (ix % stride == 0))
            if level.size == 0:
                continue
            p0 = prior[level].copy()
            if stride < 4:
                self._from_neighbours(level, done, stride, out, p0)
            self._solve(level, p0, cur, out)
            done[level] = True
            attempted.append(level)
        return np.concatenate(attempted) if attempted else np.zeros(0, np.int64)

    def _from_neighbours(self, pts, solved, stride, out, p0):
        """Overwrite ``p0`` of the points ``pts`` with the prediction from their ``solved``
        neighbours ``stride`` lattice steps away: a Hermite midpoint of an agreeing pair, else
        the re-centred warp of the best neighbour (:mod:`vppdic.dic.warmstart`)."""
        ny, nx = self.grid.shape
        _warmstart.neighbour_guesses(np.ascontiguousarray(pts, dtype=np.int64), solved,
                                     int(stride), nx, ny, self.xs, self.ys, self.step, out[0],
                                     out[1], out[3], HERMITE_AGREEMENT_PX, p0)

    def _check_neighbours(self, out):
        """A solution farther than max(subset/2, 3) px from the median of its OK 4-neighbours
        matched a wrong peak (typically a subset whose true match left the image): DIVERGED;
        a point with no OK neighbour is re-checked as self-seeded. True if anything changed."""
        st = out[3]
        n_before = np.count_nonzero(st == icgn.OK)
        alone, bad = checks.far_from_neighbours(out[0], st == icgn.OK, self.nbr,
                                                max(self.subset / 2.0, 3.0), self.kv)
        alone = alone[self.inside[alone]]
        if alone.size:
            self._check_isolated(alone, out)
        st[bad] = Status.DIVERGED
        out[0][bad] = np.nan
        return n_before != np.count_nonzero(st == icgn.OK)

    def _initial(self, initial_guess) -> np.ndarray:
        """Per-point prior (:func:`vppdic.dic.guess.prior_array`)."""
        second = tuple(SECOND_ORDER_META) if self.shape_function == "quadratic" else ()
        return _guess.prior_array(initial_guess, self.grid.shape, tuple(PARAM_META), second)

    def subset_sizes(self) -> np.ndarray:
        """Subset size [px] of every point (smaller at mask edges and image borders; 0 where
        no subset is used)."""
        return np.where(self.hs >= 0, 2 * self.hs + 1, 0).astype(np.int16)

    def to_dataset(self, out: DicResult) -> xr.Dataset:
        p, zncc, it, status, sigma = out.params, out.zncc, out.iterations, out.status, out.sigma
        shp = self.grid.shape
        meta = dict(PARAM_META, **(SECOND_ORDER_META if p.shape[1] == 12 else {}))
        data = {k: (("y", "x"), p[:, j].reshape(shp), {"units": unit, "long_name": ln})
                for j, (k, (unit, ln)) in enumerate(meta.items())}
        data["zncc"] = (("y", "x"), zncc.reshape(shp),
                        {"units": "1", "long_name": "zero-normalised cross-correlation "
                         "(1 - ZNSSD/2) at the solution"})
        data["status"] = (("y", "x"), status.reshape(shp), flag_attrs())
        data["iterations"] = (("y", "x"), it.reshape(shp),
                              {"units": "1", "long_name": "IC-GN iterations"})
        for k, name in enumerate(SIGMA_NAMES):
            data[name] = (("y", "x"), sigma[:, k].reshape(shp), SIGMA_META[name])
        data["subset_px"] = (("y", "x"), self.subset_sizes().reshape(shp), SUBSET_META)
        coords = {"y": ("y", self.grid.y, {"units": "px", "long_name": "subset centre row"}),
                  "x": ("x", self.grid.x, {"units": "px", "long_name": "subset centre column"})}
        return xr.Dataset(data, coords=coords, attrs=self.attrs())


def correlate(reference: np.ndarray, current: np.ndarray, *, subset: int = 25, step: int = 8,
              roi=None, mask=None, shape_function: str = "affine",
              interpolation: str = "bspline3", presmoothing: str = "gaussian5",
              max_iterations: int = 50, convergence_tol: float = 1e-4, min_zncc: float = 0.9,
              min_contrast: float = 0.0, search_px: int | None = None,
              threads: int | None = None, initial_guess=None, max_sigma_px: float = 0.1,
              consistency_sigmas: float = 5.0, min_subset: int = 11) -> xr.Dataset:
    """Subset DIC of ``current`` against ``reference`` (2-D uint8/uint16/float arrays).

    Returns a Dataset on dims ("y", "x") (subset-centre pixel coordinates) with ``u, ux, uy,
    v, vx, vy`` (affine warp, Table III; ``shape_function="quadratic"`` adds ``uxx, uxy, uyy,
    vxx, vxy, vyy``), ``zncc``, ``status`` (uint8 Status flags), ``iterations``, the
    predicted random errors ``sigma_u_px, sigma_v_px`` and the per-point ``subset_px``;
    method parameters in attrs. ``mask``: reference pixels that may be used (subsets shrink
    at its edges down to ``min_subset`` px); ``max_sigma_px``: points predicted worse are
    LOW_CONTRAST; ``consistency_sigmas``: see ``docs/dic.md``. ``initial_guess``: None (seed search around
    zero motion), a uniform ``(u, v)`` around which seeds are searched, or a per-point warm
    start (a Dataset with u, v[, ux, ...] on this grid, or an array (ny, nx, 6)); an array
    (ny, nx, 2) gives per-point (u, v) centres for the seed search without warm start.
    ``search_px`` is the seed search radius (default max(3 subset, 64) px).
    """
    set_threads(threads)
    c = Correlator(reference, subset=subset, step=step, roi=roi, mask=mask,
                   shape_function=shape_function, interpolation=interpolation,
                   presmoothing=presmoothing, max_iterations=max_iterations,
                   convergence_tol=convergence_tol, min_zncc=min_zncc,
                   min_contrast=min_contrast, search_px=search_px, max_sigma_px=max_sigma_px,
                   consistency_sigmas=consistency_sigmas, min_subset=min_subset)
    return c.to_dataset(c.run(current, initial_guess))

"""JC-p fibre-section beam in four-point bending (solver A; paper Sec. IV, docs/design.md §4.6).

Plane sections: the axial strain of a fibre at height y (mm, up from mid-height) is
``eps = eps0 - kappa y`` (sagging curvature kappa > 0 compresses the top). Each fibre follows
the uniaxial JC-p update of :func:`vppdic.models.jcp_update.update_point` (branch from the
converged stress, the rule shared with the FE solver) with its own history, so a fibre whose
strain reverses as the neutral axis moves unloads elastically. At every curvature of a
monotone path the centroid strain ``eps0`` is found from axial force balance
``N = sum sigma_i A_i = 0`` (safeguarded Newton on a bracket), giving moment-curvature
M(kappa) and the neutral axis ``y_na = eps0 / kappa``.

The curvature path is a fixed geometric grid anchored at first yield, ``n_steps`` points up to
the curvature of a reference travel (``ref_mm``), continued with the same ratio as far as the
requested displacements need: the states at a given curvature do not depend on how far the
curve is asked for.

The beam is statically determinate (M the constant-region moment, P = 2 M / a). The
constant-moment region follows the section path; a shear-span section at ``m = M x / a``
follows the path while m is at its maximum so far and unloads elastically (section rigidity
``E I``, all fibres elastic) when M drops. The load-point deflection (moment-area, see
:func:`deflection_path`) is then, with ``M* = max M`` so far and J the integral of
``kappa m dm`` along the loading envelope,
``delta = (a/M*)^2 J(M*) - (M* - M) a^2 / (3 E I) + kappa a (L/2 - a)``. Under displacement
control a drop of the section moment is thus followed, not cut; if ``delta`` ever decreased
along the path (snap-back) the curve jumps at fixed displacement to the next state beyond it.
"""
from __future__ import annotations

import logging
import math

import numpy as np

import numba

from vppdic.mechanics.fourpoint import shear_span_mm
from vppdic.models.jcp_law import UniaxialLaw
from vppdic.models.jcp_update import uniaxial_update, update_point

log = logging.getLogger(__name__)


@numba.njit(cache=True)
def _path_kernel(kappa, y, area, E, At, Bt, nt, Ac, Bc, nc, off, pc, pt, max_inc):
    """Moment-curvature path with fibre history (compiled twin of :class:`Section`)."""
    nk, nf = kappa.size, y.size
    M = np.zeros(nk + 1)
    e0 = np.zeros(nk + 1)
    stress = np.zeros((nk + 1, nf))
    strain = np.zeros((nk + 1, nf))
    ebar = np.zeros((nk + 1, nf))
    ep = np.zeros(nf)
    eb = np.zeros(nf)
    ep_t = np.zeros(nf)
    eb_t = np.zeros(nf)
    st_t = np.zeros(nf)
    worst = 0.0
    h = 2.0 * np.max(np.abs(y))
    for i in range(1, nk + 1):
        kap = kappa[i - 1]
        if i < 3:
            e = e0[i - 1]
        else:
            kp = kappa[i - 3]
            e = e0[i - 1] + (e0[i - 1] - e0[i - 2]) * (kap - kappa[i - 2]) / (kappa[i - 2] - kp)
        lo, hi = -np.inf, np.inf
        scale = E * area * nf * max(abs(kap) * h, 1e-12)
        best_N, best_e = np.inf, e
        for _ in range(80):
            N, Nt = 0.0, 0.0
            for f in range(nf):
                st, a, b, t, _h = update_point(strain[i - 1, f], e - kap * y[f], ep[f], eb[f],
                                               E, At, Bt, nt, Ac, Bc, nc, off, pc, pt, max_inc)
                N += st
                Nt += t
            N *= area
            Nt *= area
            if abs(N) < abs(best_N):
                best_N, best_e = N, e
            if abs(N) <= 1e-12 * scale:
                break
            if N > 0:
                hi = e
            else:
                lo = e
            e_new = e - N / Nt
            if np.isfinite(lo) and np.isfinite(hi):
                if not (lo < e_new < hi):
                    e_new = 0.5 * (lo + hi)
                if hi - lo <= 1e-16 * max(1.0, abs(e)):
                    break
            e = e_new
        e = best_e
        worst = max(worst, abs(best_N))
        mom = 0.0
        for f in range(nf):
            eps = e - kap * y[f]
            st, a, b, t, _h = update_point(strain[i - 1, f], eps, ep[f], eb[f], E,
                                           At, Bt, nt, Ac, Bc, nc, off, pc, pt, max_inc)
            st_t[f], ep_t[f], eb_t[f] = st, a, b
            strain[i, f] = eps
            mom -= st * y[f]
        ep[:] = ep_t
        eb[:] = eb_t
        stress[i, :] = st_t
        ebar[i, :] = eb_t
        M[i] = mom * area
        e0[i] = e
    return M, e0, stress, strain, ebar, worst


class Section:
    """Rectangular section of ``n_fibres`` equal fibres (midpoint rule) with fibre history."""

    def __init__(self, law: UniaxialLaw, width_mm: float, height_mm: float, n_fibres: int):
        if int(n_fibres) < 2:
            raise ValueError(f"n_fibres must be >= 2, got {n_fibres}")
        self.law = law
        self.n = int(n_fibres)
        self.y = (np.arange(self.n) + 0.5) * height_mm / self.n - 0.5 * height_mm
        self.area = width_mm * height_mm / self.n
        self.height = float(height_mm)
        self.strain = np.zeros(self.n)
        self.eps_p = np.zeros(self.n)
        self.ebar = np.zeros(self.n)
        self.stress = np.zeros(self.n)
        self.eps0 = 0.0
        self.worst_force_residual_N = 0.0

    def _trial(self, eps0: float, kappa: float):
        eps = eps0 - kappa * self.y
        st, ep, eb, tan = uniaxial_update(self.strain, eps, self.eps_p, self.ebar, self.law)
        return eps, st, ep, eb, tan

    def advance(self, kappa: float, eps0_guess: float | None = None, *, max_iter: int = 80):
        """Step to curvature ``kappa`` [1/mm]: solve N(eps0) = 0, commit the fibre states."""
        e = self.eps0 if eps0_guess is None else float(eps0_guess)
        lo, hi = -np.inf, np.inf
        scale = self.law.E_MPa * self.area * self.n * max(abs(kappa) * self.height, 1e-12)
        best = None
        for _ in range(max_iter):
            eps, st, ep, eb, tan = self._trial(e, kappa)
            N = float(np.sum(st)) * self.area
            if best is None or abs(N) < abs(best[0]):
                best = (N, e, eps, st, ep, eb)
            if abs(N) <= 1e-12 * scale:
                break
            if N > 0:
                hi = e
            else:
                lo = e
            Nt = float(np.sum(tan)) * self.area
            e_new = e - N / Nt
            if np.isfinite(lo) and np.isfinite(hi):
                if not lo < e_new < hi:
                    e_new = 0.5 * (lo + hi)
                if hi - lo <= 1e-16 * max(1.0, abs(e)):
                    break
            e = e_new
        N, e, eps, st, ep, eb = best
        self.worst_force_residual_N = max(self.worst_force_residual_N, abs(N))
        self.eps0, self.strain, self.stress, self.eps_p, self.ebar = e, eps, st, ep, eb
        return -float(np.sum(st * self.y)) * self.area  # sagging moment [N mm]


def curvature_grid(kappa_max: float, law: UniaxialLaw, height_mm: float, n_steps: int,
                   kappa_ref: float | None = None):
    """Monotone curvature path: one elastic step, then a fixed geometric grid.

    The grid is ``kappa_y r^j`` (``kappa_y`` = first yield of the weaker side) with the ratio
    that puts ``n_steps - 1`` steps between ``kappa_y`` and ``kappa_ref`` (default
    ``kappa_max``), continued until it reaches ``kappa_max``: for a fixed ``kappa_ref`` the
    grids for two ``kappa_max`` share all their points below the smaller one.
    """
    kappa_y = 2.0 * min(law.A) / (law.E_MPa * height_mm)
    k1 = min(0.5 * kappa_y, kappa_max)
    if kappa_max <= k1 or n_steps < 2:
        return np.array([kappa_max])
    ref = kappa_max if kappa_ref is None else max(float(kappa_ref), 1.0001 * kappa_y)
    ratio = (ref / kappa_y) ** (1.0 / (n_steps - 1))
    n = max(int(math.ceil(math.log(max(kappa_max, kappa_y) / kappa_y) / math.log(ratio) - 1e-9)), 0)
    return np.concatenate([[k1], kappa_y * ratio ** np.arange(n + 1)])


def moment_curvature(kappa_per_mm, law: UniaxialLaw, *, width_mm: float, height_mm: float,
                     n_fibres: int = 200, engine: str = "compiled") -> dict:
    """Moment-curvature along the monotone path ``kappa_per_mm`` (increasing, > 0).

    Returns arrays (path points, starting with the unloaded state): ``kappa_per_mm``,
    ``moment_Nmm``, ``centroid_strain``, ``neutral_axis_mm``; fibre ``y_mm``; ``stress_MPa``,
    ``strain`` and the accumulated plastic strain ``plastic_strain`` (ebar) (n_points,
    n_fibres); ``worst_force_residual_N`` of the force balance.
    ``engine="compiled"`` runs the numba twin of :class:`Section` (same algorithm, ~50x
    faster); ``"numpy"`` the vectorised reference built on ``jcp.uniaxial_update``.
    """
    k = np.asarray(kappa_per_mm, float)
    if k.ndim != 1 or np.any(~np.isfinite(k)) or np.any(np.diff(np.concatenate([[0.0], k])) <= 0):
        raise ValueError("kappa_per_mm must be a finite, strictly increasing path of curvatures > 0")
    if engine == "compiled":
        n = int(n_fibres)
        if n < 2:
            raise ValueError(f"n_fibres must be >= 2, got {n_fibres}")
        y = (np.arange(n) + 0.5) * height_mm / n - 0.5 * height_mm
        M, e0, stress, strain, ebar, worst = _path_kernel(
            k, y, width_mm * height_mm / n, law.E_MPa, *law.constants[:3],
            *law.constants[3:], 0.01)
    elif engine == "numpy":
        sec = Section(law, width_mm, height_mm, n_fibres)
        M = np.zeros(k.size + 1)
        e0 = np.zeros(k.size + 1)
        stress = np.zeros((k.size + 1, sec.n))
        strain = np.zeros((k.size + 1, sec.n))
        ebar = np.zeros((k.size + 1, sec.n))
        for i, kap in enumerate(k, start=1):
            guess = e0[i - 1] if i < 3 else e0[i - 1] + (e0[i - 1] - e0[i - 2]) * (
                (kap - k[i - 2]) / (k[i - 2] - k[i - 3]))
            M[i] = sec.advance(kap, guess)
            e0[i] = sec.eps0
            stress[i], strain[i], ebar[i] = sec.stress, sec.strain, sec.ebar
        y, worst = sec.y, sec.worst_force_residual_N
    else:
        raise ValueError(f"engine must be 'compiled' or 'numpy', got {engine!r}")
    kk = np.concatenate([[0.0], k])
    with np.errstate(invalid="ignore", divide="ignore"):
        na = np.where(kk > 0, e0 / kk, np.nan)
    return {"kappa_per_mm": kk, "moment_Nmm": M, "centroid_strain": e0, "neutral_axis_mm": na,
            "y_mm": y, "stress_MPa": stress, "strain": strain, "plastic_strain": ebar,
            "worst_force_residual_N": worst}


def deflection_path(kappa, moment, support_span_mm: float, a_mm: float,
                    unloading_rigidity_Nmm2: float = np.inf) -> np.ndarray:
    """Load-point deflection [mm] at each point of a moment-curvature path (module docstring).

    ``kappa``, ``moment`` start at the unloaded state. While M rises this is the moment-area
    integral for the piecewise-linear kappa(m) interpolant (J by the exact product-of-linears
    rule); where M is below its running maximum the shear spans unload elastically with
    ``unloading_rigidity_Nmm2`` (E I of the section).
    """
    kappa = np.asarray(kappa, float)
    moment = np.asarray(moment, float)
    env = np.maximum.accumulate(moment)
    # loading envelope kappa_L(m): the curvature at which the path first reaches m
    ek, em = [kappa[0]], [moment[0]]
    for i in range(1, moment.size):
        if moment[i] > env[i - 1]:
            if moment[i - 1] < env[i - 1]:  # re-rising after a drop: crossing of the old maximum
                t = (env[i - 1] - moment[i - 1]) / (moment[i] - moment[i - 1])
                ek.append(kappa[i - 1] + t * (kappa[i] - kappa[i - 1]))
                em.append(env[i - 1])
            ek.append(kappa[i])
            em.append(moment[i])
    ek, em = np.array(ek), np.array(em)
    dm = np.diff(em)
    seg = dm / 6.0 * (2 * ek[:-1] * em[:-1] + ek[:-1] * em[1:] + ek[1:] * em[:-1]
                      + 2 * ek[1:] * em[1:])
    J_env = np.concatenate([[0.0], np.cumsum(seg)])
    J = np.interp(env, em, J_env)
    with np.errstate(invalid="ignore", divide="ignore"):
        d = np.where(env > 0, (a_mm / env) ** 2 * J, 0.0)
    d = d - (env - moment) * a_mm**2 / (3.0 * unloading_rigidity_Nmm2)
    return d + kappa * a_mm * (0.5 * support_span_mm - a_mm)


def _path_for(displacement_mm, law, *, width_mm, height_mm, support_span_mm, load_span_mm,
              n_fibres, n_steps, ref_mm):
    a = shear_span_mm(support_span_mm, load_span_mm)
    dmax = float(np.max(displacement_mm, initial=0.0))
    inner = a * (0.5 * support_span_mm - a)
    # J >= 0 so kappa(M) >= delta / (a (L/2 - a)) bounds the curvature needed (while M rises)
    k_ref = 1.02 * ref_mm / inner if inner > 0 else 1e-3
    kmax = 1.02 * dmax / inner if inner > 0 else 1e-3
    kmax = max(kmax, 4.0 * min(law.A) / (law.E_MPa * height_mm))
    n = int(n_fibres)
    EI_u = law.E_MPa * width_mm * height_mm**3 / 12.0 * (1.0 - 1.0 / n**2)  # midpoint fibres
    for _ in range(20):
        mk = moment_curvature(curvature_grid(kmax, law, height_mm, n_steps, k_ref), law,
                              width_mm=width_mm, height_mm=height_mm, n_fibres=n_fibres)
        delta = deflection_path(mk["kappa_per_mm"], mk["moment_Nmm"], support_span_mm, a, EI_u)
        if delta.max() >= dmax:
            break
        kmax *= 2.0
    else:
        log.warning("JC-p fibre path reached only %.4g mm of %.4g mm", delta.max(), dmax)
    # displacement control: keep the states where the deflection reaches a new maximum
    keep = np.concatenate([[True], delta[1:] > np.maximum.accumulate(delta)[:-1]])
    if not keep.all():
        log.warning("JC-p fibre path: the deflection recedes on %d path points (snap-back); "
                    "the curve jumps at fixed displacement", int(np.count_nonzero(~keep)))
    for key in ("kappa_per_mm", "moment_Nmm", "centroid_strain", "neutral_axis_mm",
                "stress_MPa", "strain", "plastic_strain"):
        mk[key] = mk[key][keep]
    mk["deflection_mm"] = delta[keep]
    mk["moment_drop"] = bool(np.any(np.diff(mk["moment_Nmm"]) < 0))
    mk["load_N"] = 2.0 * mk["moment_Nmm"] / a
    return mk


def load_displacement(displacement_mm, law: UniaxialLaw, *, width_mm, height_mm,
                      support_span_mm, load_span_mm, n_fibres=200, n_steps=160,
                      ref_mm=120.0) -> np.ndarray:
    """Four-point load [N] at load-point displacements [mm] (linear interpolation of P(delta)).

    ``n_steps`` curvature steps from first yield to the curvature of ``ref_mm`` travel.
    """
    d = np.asarray(displacement_mm, float)
    mk = _path_for(d, law, width_mm=width_mm, height_mm=height_mm,
                   support_span_mm=support_span_mm, load_span_mm=load_span_mm,
                   n_fibres=n_fibres, n_steps=n_steps, ref_mm=ref_mm)
    delta = mk["deflection_mm"]
    P = np.interp(d, delta, mk["load_N"])
    return np.where(d <= delta[-1], P, np.nan)


def midspan_distribution(displacement_mm, law: UniaxialLaw, *, width_mm, height_mm,
                         support_span_mm, load_span_mm, n_fibres=200, n_steps=160,
                         ref_mm=120.0) -> dict:
    """Fibre stress/strain in the constant-moment region at each displacement (Fig. 22).

    Also ``plastic_strain``: the accumulated plastic strain ebar of each fibre (n_disp, n_y).
    """
    d = np.atleast_1d(np.asarray(displacement_mm, float))
    mk = _path_for(d, law, width_mm=width_mm, height_mm=height_mm,
                   support_span_mm=support_span_mm, load_span_mm=load_span_mm,
                   n_fibres=n_fibres, n_steps=n_steps, ref_mm=ref_mm)
    delta = mk["deflection_mm"]
    j = np.clip(np.searchsorted(delta, d, side="right") - 1, 0, delta.size - 2)
    t = np.clip((d - delta[j]) / (delta[j + 1] - delta[j]), 0.0, 1.0)[:, None]
    lerp = lambda v: (1 - t) * v[j] + t * v[j + 1]  # noqa: E731
    stress, strain, ebar = lerp(mk["stress_MPa"]), lerp(mk["strain"]), lerp(mk["plastic_strain"])
    kappa = lerp(mk["kappa_per_mm"][:, None])[:, 0]
    e0 = lerp(mk["centroid_strain"][:, None])[:, 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        na = np.where(kappa > 0, e0 / kappa, np.nan)
    return {"y_mm": mk["y_mm"], "stress_MPa": stress, "strain": strain, "plastic_strain": ebar,
            "load_N": np.where(d <= delta[-1], np.interp(d, delta, mk["load_N"]), np.nan),
            "curvature_per_mm": kappa,
            "neutral_axis_mm": na}

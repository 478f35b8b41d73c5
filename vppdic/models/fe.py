"""JC-p 2D plane-stress finite elements of the beam's side plane (solver B; paper Sec. IV).

Half of the side plane (symmetry u = 0 at midspan), length ``length_mm/2`` by ``height_mm``,
thickness ``width_mm``; Q4 bilinear quadrilaterals with 2x2 Gauss points, small strain,
vectorised numpy + scipy.sparse (scikit-fem was not needed: the mesh is structured and one
einsum assembles it, which keeps the Newton loop free of per-call overhead). Breakpoints at the
load line and the support so that both lie ON nodes (no slivers; element size <= ``mesh_mm``).

Rollers (``roller``): ``"node"`` (point load / support on one node, default), ``"patch"``
(rigid, non-rotating flat patch of ``patch_mm``: all its nodes share one vertical
displacement; adds a spurious rotational restraint) or ``"hinged"`` (rigid patch free to
rotate about the roller line: v_i = v_c + theta (x_i - x_c), a rotating roller). Loading is
displacement-controlled at the load line; supports have v = 0 at the roller line.

Newton with the consistent tangent of :mod:`vppdic.models.fe_material`. Branch rule (shared
with the fibre beam, :mod:`vppdic.models.jcp_law`): the radius of a point is that of its
converged stress. Eq. 32 makes the stress update discontinuous at I1 = 0 (e.g. shear-yielded
points at the neutral axis), which a global Newton iteration cannot converge through; so each
Newton solve of the sharp switch without prestress keeps the branch of every point frozen
(smooth problem), then reads the branches of the converged stresses and re-solves the step
until they agree (``branch_passes``). Points still disagreeing after the last pass sit on the
discontinuity itself and are counted (``branch_mismatch``). With the prestress offset (where
the boundary hold makes the update continuous) and with a transition band, the rule is
applied inside every iteration.
Material instability and its regularisation: in plane stress a point held on I1 = 0
(prestress) or inside a narrow transition band has an indefinite consistent tangent, and the
inviscid displacement-controlled path can fold there (no nearby equilibrium). Such points are
therefore given a Duvaut-Lions viscoplastic update (:func:`fe_material.viscous_return_map`) with
relaxation time ``viscosity_s``; pseudo-time is load-line travel / crosshead rate (10 mm/min,
paper Sec. II). Default (``viscous_points="fold"``): the inviscid path is followed; if it folds
(a step fails even after cuts), the solver goes back to the last accepted state without any
point of indefinite tangent and follows the path again, a point becoming viscous once its
inviscid tangent is indefinite in an accepted step and staying so. ``"unstable"`` does that
from the start, ``"all"`` regularises every point. Curves that never fold are the inviscid ones
exactly. While any point is viscous the steps are limited to ``max_relaxation`` relaxation
times, which resolves the relaxation in pseudo-time.
Displacement steps follow a fixed graded grid over a reference travel (``ref_mm``, independent
of the requested displacements, so that the load at a displacement does not depend on how far
the curve is asked for), plus the requested points; a step that does not converge is halved.
A drop of load under displacement control is simply followed.
"""
from __future__ import annotations

import logging
import math
import time

import numpy as np
import scipy.sparse.linalg as spla
from scipy.interpolate import PchipInterpolator

from vppdic.mechanics.fourpoint import shear_span_mm
from vppdic.models.fe_assembly import FixedPattern
from vppdic.models.fe_material import (elastic_matrix, indefinite, instability_report,
                                       viscous_return_map)
from vppdic.models.fe_mesh import Mesh, b_matrices, constraints  # noqa: F401  (Mesh re-exported)
from vppdic.models.jcp_law import UniaxialLaw

log = logging.getLogger(__name__)
#: Residual (relative to the load-line force) at which a Newton solve that stalls in its last
#: digits is still accepted (counted in ``loose_steps``).
LOOSE_RTOL = 1e-3
#: Crosshead rate of the tests [mm/s] (10 mm/min, paper Sec. II): converts the load-line travel
#: of a step into the pseudo-time of the Duvaut-Lions regularisation.
CROSSHEAD_RATE_MM_PER_S = 10.0 / 60.0
#: Default Duvaut-Lions relaxation time [s] of the FE material update at materially unstable
#: points (docs/jcp.md): 1 s, i.e. 0.17 mm of crosshead travel at 10 mm/min.
DEFAULT_VISCOSITY_S = 1.0
#: Largest step dt / eta while any point is viscous: resolves the relaxation in pseudo-time.
DEFAULT_MAX_RELAXATION = 1.0
class _Model:
    def __init__(self, law, mesh, thickness, nu, T, g, elastic_only):
        self.law, self.mesh, self.nu, self.T, self.g = law, mesh, nu, T, g
        self.B, self.W, self.XY = b_matrices(mesh, thickness)
        self.BtW = np.ascontiguousarray(self.B.transpose(0, 1, 3, 2) * self.W[..., None, None])
        ne = mesh.elems.shape[0]
        dofs = np.stack([2 * mesh.elems, 2 * mesh.elems + 1], axis=2).reshape(ne, 8)
        self.dofs = dofs
        self.pattern = FixedPattern(np.repeat(dofs, 8, axis=1).ravel(),
                                    np.tile(dofs, (1, 8)).ravel(), mesh.ndof, T)
        self.m = ne * 4
        self.elastic_only = elastic_only
        self.TT = T.T.tocsr()

    def evaluate(self, U, state, weight=None, relaxation=np.inf):
        """Internal forces, tangent and trial state for displacement U from committed ``state``
        (``weight``: frozen tension weights of the points, see :func:`fe_material.return_map`;
        ``relaxation``: dt / eta of the Duvaut-Lions update, inf = inviscid)."""
        ue = U[self.dofs]  # (ne, 8)
        eps = np.matmul(self.B, ue[:, None, :, None])[..., 0].reshape(self.m, 3)
        law = self.law
        if self.elastic_only:
            C = elastic_matrix(law.E_MPa, self.nu)
            st = eps @ C.T
            D = np.broadcast_to(C, (self.m, 3, 3))
            new = (st, state[1], state[2])
            held = np.zeros(self.m, bool)
            inv = (st, D)
        else:
            st, ep, eb, D, _pl, held, inv = viscous_return_map(
                eps, state[1], state[2], law, self.nu, relaxation, weight=weight)
            new = (st, ep, eb)
        ne = self.mesh.elems.shape[0]
        s4 = st.reshape(ne, 4, 3)
        fe = np.matmul(self.BtW, s4[..., None])[..., 0].sum(axis=1)
        f = np.bincount(self.dofs.ravel(), fe.ravel(), minlength=self.mesh.ndof)
        D4 = np.asarray(D).reshape(ne, 4, 3, 3)
        ke = np.matmul(self.BtW, np.matmul(D4, self.B)).sum(axis=1)
        K = self.pattern.global_matrix(ke)
        return f, K, new, eps, held, D, inv


def step_grid(d_max: float, n_steps: int, ref_mm: float = 120.0) -> np.ndarray:
    """Displacement steps (> 0, ending at ``d_max``) of a fixed graded grid.

    ``d_k = ref_mm (k / n_steps)^2`` (fine after first yield, where the response is most
    nonlinear), continued with its last spacing beyond ``ref_mm``; the grid does not depend on
    ``d_max``, which is appended as the last step.
    """
    if not n_steps >= 1:
        raise ValueError(f"n_steps must be >= 1, got {n_steps}")
    if d_max <= 0:
        return np.zeros(0)
    g = ref_mm * (np.arange(1, n_steps + 1) / n_steps) ** 2
    if d_max > ref_mm:
        h = g[-1] - g[-2] if n_steps > 1 else ref_mm
        g = np.concatenate([g, ref_mm + h * np.arange(1, math.ceil((d_max - ref_mm) / h) + 1)])
    g = g[g < d_max * (1 - 1e-12)]
    return np.concatenate([g, [d_max]])


def solve(displacement_mm, law: UniaxialLaw, *, width_mm, height_mm, support_span_mm,
          load_span_mm, mesh_mm=3.0, length_mm=580.0, poisson_ratio=0.3, roller="node",
          patch_mm=6.0, n_steps=30, ref_mm=120.0, branch_passes=3, rtol=1e-8, max_iter=12,
          viscosity_s=DEFAULT_VISCOSITY_S, rate_mm_per_s=CROSSHEAD_RATE_MM_PER_S,
          max_relaxation=DEFAULT_MAX_RELAXATION, viscous_points="fold", elastic_only=False,
          midspan=False, allow_partial=False) -> dict:
    """Displacement-controlled four-point bending; loads [N] at the requested displacements.

    Steps: :func:`step_grid` (``n_steps`` graded steps over ``ref_mm``) plus the requested
    displacements when they are few (``<= n_steps``, or ``midspan``); otherwise the requested
    loads are read from a monotone cubic (PCHIP) through the computed points. While any point
    is viscous a step is at most ``max_relaxation * viscosity_s * rate_mm_per_s`` long.

    Regularisation (module docstring, ``docs/jcp.md``): ``viscosity_s`` is the Duvaut-Lions
    relaxation time [s] (0: inviscid everywhere), ``rate_mm_per_s`` the crosshead rate that maps
    travel to pseudo-time, ``viscous_points`` ``"fold"`` (default: from the last stable state
    before a fold of the inviscid path on, the points whose inviscid tangent has been
    indefinite), ``"unstable"`` (those points from the start) or ``"all"``. Diagnostics of the
    regularisation: ``fold_at_mm`` (where the inviscid path folded), ``regularised_at_mm``
    (the state it was followed again from), ``viscous_points``.

    Returns ``load_N`` plus diagnostics (``steps``, ``iterations``, ``cuts``, ``worst_residual_N``
    of accepted steps, ``loose_steps`` accepted at ``LOOSE_RTOL``, ``branch_mismatch`` = most
    points whose converged branch disagreed with the frozen one after the last pass of a step,
    ``held_points`` = most integration points held on the branch boundary I1 = 0 in an accepted
    step, ``unstable_points`` = most points with an indefinite inviscid material tangent in an
    accepted step (:func:`fe_material.indefinite`), ``viscous_points`` = points with the viscous
    update at the end, ``time_s``, ``n_dof``) and, if ``midspan``, the Fig. 22 through-height
    distribution next to midspan (``midspan``, with ``plastic_strain``). A step that cannot be
    converged even after cuts (with ``viscosity_s = 0``, at a fold of the inviscid path) raises
    ``RuntimeError``, or with ``allow_partial`` ends the curve there: loads beyond are NaN,
    ``stopped_at_mm`` says where and ``stop_reason`` what the last converged state shows (points
    held on I1 = 0 or inside a narrow band with an indefinite tangent, and whether they were
    regularised; ``""`` when the curve is complete).
    """
    if roller not in ("node", "patch", "hinged"):
        raise ValueError(f"roller must be 'node', 'patch' or 'hinged', got {roller!r}")
    if not mesh_mm > 0:
        raise ValueError(f"mesh_mm must be > 0 mm, got {mesh_mm}")
    if not (viscosity_s >= 0 and math.isfinite(viscosity_s)):
        raise ValueError(f"viscosity_s must be a finite relaxation time >= 0 s (0: inviscid), "
                         f"got {viscosity_s}")
    if not rate_mm_per_s > 0:
        raise ValueError(f"rate_mm_per_s must be > 0 mm/s (crosshead rate), got {rate_mm_per_s}")
    if viscous_points not in ("fold", "unstable", "all"):
        raise ValueError(f"viscous_points must be 'fold', 'unstable' or 'all', got "
                         f"{viscous_points!r}")
    relax_mm = viscosity_s * rate_mm_per_s  # crosshead travel per relaxation time
    t0 = time.perf_counter()
    d_req = np.atleast_1d(np.asarray(displacement_mm, float))
    x_load, x_sup = 0.5 * load_span_mm, 0.5 * support_span_mm
    shear_span_mm(support_span_mm, load_span_mm)  # checks the spans
    mesh = Mesh(half_length=0.5 * length_mm, height=height_mm, x_load=x_load,
                x_support=x_sup, h=mesh_mm)
    T, g, load_nodes, _sup = constraints(mesh, x_load, x_sup, height_mm, roller, patch_mm)
    model = _Model(law, mesh, width_mm, poisson_ratio, T, g, elastic_only)
    m = model.m
    state = (np.zeros((m, 3)), np.zeros((m, 3)), np.zeros(m))
    U = np.zeros(mesh.ndof)
    dmax = float(d_req.max(initial=0.0))
    grid = step_grid(dmax, n_steps, ref_mm)
    exact = d_req.size <= n_steps or midspan
    targets = np.unique(np.concatenate([d_req[d_req > 0], grid]) if exact else grid)
    loads = {0.0: 0.0}
    snaps = {}
    d_now = 0.0
    stats = dict(steps=0, iterations=0, cuts=0, worst_residual_N=0.0, held_points=0,
                 branch_mismatch=0, loose_steps=0, unstable_points=0, viscous_points=0,
                 fold_at_mm=np.nan, regularised_at_mm=np.nan, stopped_at_mm=np.nan,
                 stop_reason="")
    # sharp switch without offset: the update is discontinuous at I1 = 0 (shear states at the
    # neutral axis), so freeze the weights per Newton solve; with the prestress offset (boundary
    # hold) or a transition band the update is continuous and the converged-stress rule is
    # applied directly inside the iteration
    freeze = (law.i1_offset_MPa == 0.0 and law.pc_MPa + law.pt_MPa == 0.0
              and not elastic_only)
    weight = law.tension_weight(np.full(m, law.i1_offset_MPa)) if freeze else None
    f, K, *_ = model.evaluate(U, state, weight)
    # points with the viscous update (relaxation time eta): all; or (sticky) those whose
    # inviscid tangent has been indefinite in an accepted step, from the start ("unstable") or
    # from the first fold of the inviscid path on ("fold")
    visc = np.full(m, viscous_points == "all" and relax_mm > 0)
    last = None  # last accepted Newton result (for the diagnosis when a step cannot converge)
    ti = 0
    active = viscous_points != "fold"  # regularising unstable points (from the start or a fold)
    snap = (0.0, 0, U, state, K, weight)  # last accepted state without an unstable point
    step = np.inf
    min_step = 1e-4 * max(dmax, 1e-9) / max(n_steps, 1)
    while ti < targets.size:
        d_next = min(targets[ti], d_now + step)
        if visc.any() and np.isfinite(max_relaxation):  # resolve the relaxation time
            d_next = min(d_next, d_now + max_relaxation * relax_mm)
        res, w_try, mismatch = None, weight, 0
        relaxation = (np.where(visc, (d_next - d_now) / relax_mm, np.inf) if visc.any()
                      else np.inf)
        for _pass in range(branch_passes + 1):
            trial = _newton(model, U, state, K, d_now, d_next, rtol, max_iter, w_try,
                            None if res is None else res["U"], relaxation)
            stats["iterations"] += trial["iterations"]
            if not trial["converged"]:
                break
            res = trial
            if not freeze:
                break
            w_new = _consistent_weight(law, res["inv"][0], res["held"])
            mismatch = int(np.count_nonzero(np.abs(w_new - w_try) > 1e-3))
            if mismatch == 0:
                break
            w_try = w_new
        if res is None:
            stats["cuts"] += 1
            step = 0.5 * (d_next - d_now)
            if step < min_step and relax_mm > 0 and last is not None and not elastic_only:
                if viscous_points == "fold" and not active and snap is not None:
                    # the inviscid path folds: go back to the last state without a materially
                    # unstable point and follow the path from there with the Duvaut-Lions
                    # update at every point whose inviscid tangent turns indefinite
                    active = True
                    d_now, ti, U, state, K, weight = snap
                    for k in [k for k in loads if k > d_now]:
                        del loads[k]
                    for k in [k for k in snaps if k > d_now]:
                        del snaps[k]
                    stats["fold_at_mm"], stats["regularised_at_mm"] = last["d"], d_now
                    log.info("JC-p FE: path folds at d = %.4g mm; restarting at %.4g mm with "
                             "the Duvaut-Lions update at unstable points", last["d"], d_now)
                    last, step = None, np.inf
                    continue
                # regularise the points whose inviscid tangent is indefinite now; stop only if
                # there are none new
                grow = indefinite(last["inv"][1], law.E_MPa) & ~visc
                if grow.any():
                    visc |= grow
                    active = True
                    if np.isnan(stats["regularised_at_mm"]):
                        stats["fold_at_mm"] = stats["regularised_at_mm"] = d_now
                    step = np.inf
                    continue
            if step < min_step:
                if not allow_partial:
                    raise RuntimeError(f"JC-p FE: no convergence at d = {d_next} mm after "
                                       "step cuts")
                stats["stop_reason"] = ("No step was converged." if last is None or elastic_only
                                        else instability_report(law, last["inv"][0],
                                                                last["state"][2], last["held"],
                                                                last["inv"][1]))
                stats["stop_reason"] += (
                    f" {int(visc.sum())} points had the Duvaut-Lions update (relaxation time "
                    f"{viscosity_s:g} s)." if visc.any() else
                    " No point was regularised" + (" (viscosity_s = 0)." if relax_mm == 0
                                                    else "."))
                log.warning("JC-p FE: no convergence beyond d = %.4g mm after step cuts; "
                            "loads beyond are NaN. %s", d_now, stats["stop_reason"])
                stats["stopped_at_mm"] = d_now
                break
            continue
        U, state, K = res["U"], res["state"], res["K"]
        last = {**res, "d": d_next}
        if not elastic_only:
            bad = indefinite(res["inv"][1], law.E_MPa)
            stats["unstable_points"] = max(stats["unstable_points"], int(np.count_nonzero(bad)))
            if relax_mm > 0 and active:
                visc |= bad  # sticky: once viscous, always viscous
        weight = _consistent_weight(law, res["inv"][0], res["held"]) if freeze else None
        stats["branch_mismatch"] = max(stats["branch_mismatch"], mismatch)
        stats["loose_steps"] += int(res["loose"])
        stats["worst_residual_N"] = max(stats["worst_residual_N"], res["residual_N"])
        stats["held_points"] = max(stats["held_points"], int(np.count_nonzero(res["held"])))
        stats["steps"] += 1
        d_now = d_next
        loads[d_now] = 2.0 * float(g @ res["f"])
        if midspan and np.any(np.isclose(d_req, d_now)):
            snaps[d_now] = (state[0][:, 0].copy(), res["eps"][:, 0].copy(), state[2].copy())
        if np.isclose(d_now, targets[ti]):
            ti += 1
            step = np.inf
        else:
            step *= 2.0
        if not active and not elastic_only and not bad.any():
            snap = (d_now, ti, U, state, K, weight)
    dk = np.array(sorted(loads))
    pk = np.array([loads[k] for k in dk])
    P_req = np.interp(d_req, dk, pk) if exact or dk.size < 3 else PchipInterpolator(dk, pk)(d_req)
    P_req = np.where(d_req <= d_now * (1 + 1e-12), P_req, np.nan)
    stats["viscous_points"] = int(np.count_nonzero(visc))
    out = {"load_N": P_req, "n_dof": mesh.ndof,
           "time_s": time.perf_counter() - t0, **stats}
    if midspan:
        out["midspan"] = _midspan(model, d_req, snaps, out["load_N"])
    return out


def _consistent_weight(law: UniaxialLaw, stress, held):
    """Tension weight of converged stresses (held on I1 = 0: the tension branch they left)."""
    w = law.tension_weight(stress[:, 0] + stress[:, 1] + law.i1_offset_MPa)
    return np.where(held, 1.0, w)


def _newton(model: _Model, U0, state0, K0, d0, d1, rtol, max_iter, weight=None, guess=None,
            relaxation=np.inf):
    T, TT, g = model.T, model.TT, model.g
    dd = d1 - d0
    if guess is not None:  # re-solve with updated weights from the previous pass
        U = guess
    else:  # tangent predictor from the last converged state
        Kzz = model.pattern.reduced(K0)
        U = U0 + g * dd + T @ spla.spsolve(Kzz, -(TT @ (K0 @ (g * dd))))
    prev, dU, best = np.inf, None, None
    for it in range(1, max_iter + 1):
        f, K, state, eps, held, D, inv = model.evaluate(U, state0, weight, relaxation)
        R = TT @ f
        scale = max(abs(float(g @ f)), 1e-9 * model.law.E_MPa * 1.0)
        rnorm = float(np.linalg.norm(R))
        if not np.isfinite(rnorm):
            return {"converged": False, "iterations": it}
        rmax = float(np.max(np.abs(R), initial=0.0))
        out = {"converged": True, "iterations": it, "U": U, "state": state, "K": K, "f": f,
               "eps": eps, "residual_N": rmax, "held": held, "D": D, "inv": inv,
               "loose": False}
        if rmax <= rtol * scale:
            return out
        if rmax <= LOOSE_RTOL * scale and (best is None or rmax < best["residual_N"]):
            best = out
        if rnorm > prev and dU is not None and it < max_iter - 1:
            # backtracking: the full Newton step raised the residual (a point crossed between
            # elastic and plastic, or between branches): retry half of it
            dU *= 0.5
            U = U - dU
            continue
        prev = rnorm
        Kzz = model.pattern.reduced(K)
        dU = T @ spla.spsolve(Kzz, -R)
        U = U + dU
    if best is not None:
        # points entering and leaving the boundary hold I1 = 0 can make the last digits flicker:
        # accept the best iterate when its residual is below LOOSE_RTOL of the load
        return {**best, "iterations": max_iter, "loose": True}
    return {"converged": False, "iterations": max_iter}


def _midspan(model: _Model, d_req, snaps, load_N):
    mesh = model.mesh
    ny = mesh.ny - 1
    first_col = np.arange(ny)  # elements i = 0 (adjacent to midspan), all rows
    gp = (first_col[:, None] * 4 + np.arange(4)[None]).reshape(-1)
    y = model.XY.reshape(-1, 2)[gp, 1]
    order = np.argsort(y, kind="stable")
    yy = y[order].reshape(-1, 2).mean(axis=1)  # pairs of points at the same height
    stress = np.full((d_req.size, yy.size), np.nan)
    strain, ebar = np.full_like(stress, np.nan), np.full_like(stress, np.nan)
    for k, d in enumerate(d_req):
        if d == 0:
            stress[k] = strain[k] = ebar[k] = 0.0
            continue
        key = min(snaps, key=lambda s: abs(s - d)) if snaps else None
        if key is None or not np.isclose(key, d):
            continue
        for out, v in zip((stress, strain, ebar), snaps[key]):  # sxx, exx, ebar
            out[k] = v[gp][order].reshape(-1, 2).mean(axis=1)
    kappa = np.full(d_req.size, np.nan)
    na = np.full(d_req.size, np.nan)
    for k in range(d_req.size):
        if np.all(np.isfinite(strain[k])) and np.ptp(strain[k]) > 0:
            slope, icpt = np.polyfit(yy, strain[k], 1)
            kappa[k] = -slope
            na[k] = icpt / kappa[k]
    return {"y_mm": yy, "stress_MPa": stress, "strain": strain, "plastic_strain": ebar,
            "load_N": load_N, "curvature_per_mm": kappa, "neutral_axis_mm": na}

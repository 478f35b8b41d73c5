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

Newton with the consistent tangent of :mod:`vppdic.models.fe_material`; the tension/compression
branch of each point is frozen from its last converged stress during a step and the step is
re-solved (up to ``branch_passes`` times) when converged stresses disagree with it; automatic
step cutting on non-convergence.
"""
from __future__ import annotations

import logging
import math
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.interpolate import PchipInterpolator

from vppdic.mechanics.fourpoint import shear_span_mm
from vppdic.models.fe_material import elastic_matrix, return_map
from vppdic.models.jcp import UniaxialLaw, branch_sign

log = logging.getLogger(__name__)
_GP = np.array([-1.0, 1.0]) / math.sqrt(3.0)


def _axis(breaks, h):
    pts = [np.array([breaks[0]])]
    for x0, x1 in zip(breaks[:-1], breaks[1:]):
        m = max(1, math.ceil((x1 - x0) / h - 1e-9))
        pts.append(np.linspace(x0, x1, m + 1)[1:])
    return np.concatenate(pts)


class Mesh:
    """Structured Q4 mesh of the half side plane with nodes on the load and support lines."""

    def __init__(self, *, half_length, height, x_load, x_support, h):
        if not 0 < x_load < x_support <= half_length:
            raise ValueError("need 0 < load line < support line <= half length (check spans)")
        breaks = sorted({0.0, x_load, x_support, half_length})
        self.x = _axis(breaks, h)
        self.y = _axis([-0.5 * height, 0.5 * height], h)
        nx, ny = self.x.size, self.y.size
        X, Y = np.meshgrid(self.x, self.y, indexing="ij")
        self.nodes = np.stack([X.ravel(), Y.ravel()], axis=1)  # node id = i * ny + j
        ii, jj = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), indexing="ij")
        n0 = (ii * ny + jj).ravel()
        self.elems = np.stack([n0, n0 + ny, n0 + ny + 1, n0 + 1], axis=1)  # ccw
        self.ny, self.nx = ny, nx
        self.ndof = 2 * self.nodes.shape[0]

    def node_at(self, x, y):
        return int(np.argmin(np.hypot(self.nodes[:, 0] - x, self.nodes[:, 1] - y)))


def _b_matrices(mesh: Mesh, thickness: float):
    """B (ne, 4, 3, 8), weights detJ*t (ne, 4), Gauss point coordinates (ne, 4, 2)."""
    xy = mesh.nodes[mesh.elems]  # (ne, 4, 2)
    xi_n = np.array([-1, 1, 1, -1.0])
    eta_n = np.array([-1, -1, 1, 1.0])
    B, W, XY = [], [], []
    for eta in _GP:
        for xi in _GP:
            N = 0.25 * (1 + xi * xi_n) * (1 + eta * eta_n)
            dxi = 0.25 * xi_n * (1 + eta * eta_n)
            deta = 0.25 * eta_n * (1 + xi * xi_n)
            J = np.stack([dxi @ xy, deta @ xy], axis=1)  # (ne, 2, 2)
            det = np.linalg.det(J)
            Ji = np.linalg.inv(J)
            dN = Ji @ np.stack([np.broadcast_to(dxi, (xy.shape[0], 4)),
                                np.broadcast_to(deta, (xy.shape[0], 4))], axis=1)
            b = np.zeros((xy.shape[0], 3, 8))
            b[:, 0, 0::2] = dN[:, 0]
            b[:, 1, 1::2] = dN[:, 1]
            b[:, 2, 0::2] = dN[:, 1]
            b[:, 2, 1::2] = dN[:, 0]
            B.append(b)
            W.append(det * thickness)
            XY.append(N @ xy)
    return np.stack(B, 1), np.stack(W, 1), np.stack(XY, 1)


def _constraints(mesh: Mesh, x_load, x_support, height, roller, patch_mm):
    """T (ndof x nz) and g (ndof): U = T z + g d (d = downward load-line displacement)."""
    top, bot = 0.5 * height, -0.5 * height
    nodes = mesh.nodes
    ndof = mesh.ndof

    def patch(xc, yc):
        if roller == "node":
            return np.array([mesh.node_at(xc, yc)])
        sel = np.flatnonzero((np.abs(nodes[:, 1] - yc) < 1e-9)
                             & (np.abs(nodes[:, 0] - xc) <= 0.5 * patch_mm + 1e-9))
        return sel if sel.size else np.array([mesh.node_at(xc, yc)])

    load_nodes, sup_nodes = patch(x_load, top), patch(x_support, bot)
    fixed = np.zeros(ndof, bool)
    fixed[2 * np.flatnonzero(np.abs(nodes[:, 0]) < 1e-9)] = True  # symmetry u = 0
    fixed[2 * load_nodes + 1] = True
    fixed[2 * sup_nodes + 1] = True
    free = np.flatnonzero(~fixed)
    rows, cols, vals = list(free), list(range(free.size)), [1.0] * free.size
    nz = free.size
    if roller == "hinged":
        for pn, xc in ((load_nodes, x_load), (sup_nodes, x_support)):
            if pn.size < 2:  # a one-node patch is the point roller: nothing to rotate
                continue
            rows += list(2 * pn + 1)
            cols += [nz] * pn.size
            vals += list(nodes[pn, 0] - xc)
            nz += 1
    T = sp.csr_matrix((vals, (rows, cols)), shape=(ndof, nz))
    g = np.zeros(ndof)
    g[2 * load_nodes + 1] = -1.0
    return T, g, load_nodes, sup_nodes


class _Model:
    def __init__(self, law, mesh, thickness, nu, T, g, elastic_only):
        self.law, self.mesh, self.nu, self.T, self.g = law, mesh, nu, T, g
        self.B, self.W, self.XY = _b_matrices(mesh, thickness)
        self.BtW = np.ascontiguousarray(self.B.transpose(0, 1, 3, 2) * self.W[..., None, None])
        ne = mesh.elems.shape[0]
        dofs = np.stack([2 * mesh.elems, 2 * mesh.elems + 1], axis=2).reshape(ne, 8)
        self.dofs = dofs
        self.rows = np.repeat(dofs, 8, axis=1).ravel()
        self.cols = np.tile(dofs, (1, 8)).ravel()
        self.m = ne * 4
        self.elastic_only = elastic_only
        self.TT = T.T.tocsr()

    def evaluate(self, U, state, sign):
        """Internal forces, tangent and trial state for displacement U and frozen branches."""
        ue = U[self.dofs]  # (ne, 8)
        eps = np.matmul(self.B, ue[:, None, :, None])[..., 0].reshape(self.m, 3)
        law = self.law
        if self.elastic_only:
            C = elastic_matrix(law.E_MPa, self.nu)
            st = eps @ C.T
            D = np.broadcast_to(C, (self.m, 3, 3))
            new = (st, state[1], state[2])
        else:
            A, Bc, n = law.branch_arrays(sign)
            st, ep, eb, D, _pl = return_map(eps, state[1], state[2], A, Bc, n, law.E_MPa, self.nu)
            new = (st, ep, eb)
        ne = self.mesh.elems.shape[0]
        s4 = st.reshape(ne, 4, 3)
        fe = np.matmul(self.BtW, s4[..., None])[..., 0].sum(axis=1)
        f = np.bincount(self.dofs.ravel(), fe.ravel(), minlength=self.mesh.ndof)
        D4 = np.asarray(D).reshape(ne, 4, 3, 3)
        ke = np.matmul(self.BtW, np.matmul(D4, self.B)).sum(axis=1)
        K = sp.csr_matrix((ke.ravel(), (self.rows, self.cols)), shape=(self.mesh.ndof,) * 2)
        return f, K, new, eps


def solve(displacement_mm, law: UniaxialLaw, *, width_mm, height_mm, support_span_mm,
          load_span_mm, mesh_mm=3.0, length_mm=580.0, poisson_ratio=0.3, roller="node",
          patch_mm=6.0, n_steps=30, branch_passes=1, rtol=1e-8, max_iter=25,
          elastic_only=False, midspan=False) -> dict:
    """Displacement-controlled four-point bending; loads [N] at the requested displacements.

    Returns ``load_N`` plus diagnostics (``steps``, ``iterations``, ``cuts``,
    ``worst_residual_N`` of accepted steps, ``branch_mismatch`` = points whose converged I1
    sign disagreed with their frozen branch at acceptance, ``time_s``, ``n_dof``) and, if
    ``midspan``, the Fig. 22 through-height distribution next to midspan.
    """
    if roller not in ("node", "patch", "hinged"):
        raise ValueError(f"roller must be 'node', 'patch' or 'hinged', got {roller!r}")
    if not mesh_mm > 0:
        raise ValueError(f"mesh_mm must be > 0 mm, got {mesh_mm}")
    t0 = time.perf_counter()
    d_req = np.atleast_1d(np.asarray(displacement_mm, float))
    a = shear_span_mm(support_span_mm, load_span_mm)
    x_load, x_sup = 0.5 * load_span_mm, 0.5 * support_span_mm
    mesh = Mesh(half_length=0.5 * length_mm, height=height_mm, x_load=x_load,
                x_support=x_sup, h=mesh_mm)
    T, g, load_nodes, _sup = _constraints(mesh, x_load, x_sup, height_mm, roller, patch_mm)
    model = _Model(law, mesh, width_mm, poisson_ratio, T, g, elastic_only)
    m = model.m
    state = (np.zeros((m, 3)), np.zeros((m, 3)), np.zeros(m))
    U = np.zeros(mesh.ndof)
    sign = branch_sign(np.zeros(m) + law.i1_offset_MPa)
    dmax = float(d_req.max(initial=0.0))
    # graded steps (the response is most nonlinear just after first yield); requested points are
    # added as exact targets when they are few, else read from a monotone cubic (PCHIP) of the
    # computed curve (measured on the fibre curve: < 0.2 % with 30 graded steps)
    grid = dmax * np.linspace(0.0, 1.0, n_steps + 1)[1:] ** 2
    exact = d_req.size <= n_steps or midspan
    targets = np.unique(np.concatenate([d_req[d_req > 0], grid]) if exact else grid)
    loads = {0.0: 0.0}
    snaps = {}
    d_now, nominal = 0.0, 2.0 * dmax / n_steps if dmax > 0 else 1.0
    stats = dict(steps=0, iterations=0, cuts=0, worst_residual_N=0.0, branch_mismatch=0)
    f, K, _, _ = model.evaluate(U, state, sign)
    ti = 0
    step = nominal
    while ti < targets.size:
        d_next = min(targets[ti], d_now + step)
        good, sgn, guess, mismatch = None, sign, None, 0
        for _pass in range(branch_passes + 1):
            res = _newton(model, U, state, sgn, K, d_now, d_next, rtol, max_iter, guess)
            stats["iterations"] += res["iterations"]
            if not res["converged"]:
                break  # keep the last converged pass, if any
            new_sign = branch_sign(res["state"][0][:, 0] + res["state"][0][:, 1]
                                   + law.i1_offset_MPa)
            good, mismatch = res, int(np.count_nonzero(new_sign != sgn))
            if mismatch == 0 or elastic_only:
                break
            sgn, guess = new_sign, res["U"]
        res = good
        if res is None:
            stats["cuts"] += 1
            step *= 0.5
            if step < 1e-6 * max(nominal, 1e-12):
                raise RuntimeError(f"JC-p FE: no convergence at d = {d_next} mm after step cuts")
            continue
        U, state, K = res["U"], res["state"], res["K"]
        stats["branch_mismatch"] = max(stats["branch_mismatch"], mismatch if not elastic_only else 0)
        stats["worst_residual_N"] = max(stats["worst_residual_N"], res["residual_N"])
        sign = branch_sign(state[0][:, 0] + state[0][:, 1] + law.i1_offset_MPa)
        stats["steps"] += 1
        d_now = d_next
        loads[d_now] = 2.0 * float(g @ res["f"])
        if midspan and np.any(np.isclose(d_req, d_now)):
            snaps[d_now] = (state[0][:, 0].copy(), res["eps"][:, 0].copy())
        if np.isclose(d_now, targets[ti]):
            ti += 1
        step = min(nominal, step * 2.0)
    dk = np.array(sorted(loads))
    pk = np.array([loads[k] for k in dk])
    P_req = np.interp(d_req, dk, pk) if exact or dk.size < 3 else PchipInterpolator(dk, pk)(d_req)
    out = {"load_N": P_req, "n_dof": mesh.ndof,
           "time_s": time.perf_counter() - t0, **stats}
    if midspan:
        out["midspan"] = _midspan(model, d_req, snaps, out["load_N"])
    return out


def _newton(model: _Model, U0, state0, sign, K0, d0, d1, rtol, max_iter, guess=None):
    T, TT, g = model.T, model.TT, model.g
    dd = d1 - d0
    if guess is not None:  # re-solve with updated branches from the last converged pass
        U = guess
    else:  # tangent predictor from the last converged state
        Kzz = (TT @ K0 @ T).tocsc()
        U = U0 + g * dd + T @ spla.spsolve(Kzz, -(TT @ (K0 @ (g * dd))))
    for it in range(1, max_iter + 1):
        f, K, state, eps = model.evaluate(U, state0, sign)
        R = TT @ f
        scale = max(abs(float(g @ f)), 1e-9 * model.law.E_MPa * 1.0)
        rnorm = float(np.max(np.abs(R), initial=0.0))
        if not np.isfinite(rnorm):
            return {"converged": False, "iterations": it}
        if rnorm <= rtol * scale:
            return {"converged": True, "iterations": it, "U": U, "state": state, "K": K, "f": f,
                    "eps": eps, "residual_N": rnorm}
        Kzz = (TT @ K @ T).tocsc()
        U = U + T @ spla.spsolve(Kzz, -R)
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
    strain = np.full_like(stress, np.nan)
    for k, d in enumerate(d_req):
        if d == 0:
            stress[k] = strain[k] = 0.0
            continue
        key = min(snaps, key=lambda s: abs(s - d)) if snaps else None
        if key is None or not np.isclose(key, d):
            continue
        sx, ex = snaps[key]
        stress[k] = sx[gp][order].reshape(-1, 2).mean(axis=1)
        strain[k] = ex[gp][order].reshape(-1, 2).mean(axis=1)
    kappa = np.full(d_req.size, np.nan)
    na = np.full(d_req.size, np.nan)
    for k in range(d_req.size):
        if np.all(np.isfinite(strain[k])) and np.ptp(strain[k]) > 0:
            slope, icpt = np.polyfit(yy, strain[k], 1)
            kappa[k] = -slope
            na[k] = icpt / kappa[k]
    return {"y_mm": yy, "stress_MPa": stress, "strain": strain, "load_N": load_N,
            "curvature_per_mm": kappa, "neutral_axis_mm": na}

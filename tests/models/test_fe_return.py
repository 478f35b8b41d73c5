"""The compiled scalar solves of the plane-stress JC-p return (vppdic.models.fe_return)
against equations with a known root, and the return map built on them against the yield
surface (Eq. 31) point by point."""
import numpy as np
import pytest

from vppdic.models import fe_material, fe_return, jcp

CARD = jcp.load_card()
NU = 0.3
E52 = 5.0


def _path(rng, m, E=E52, nu=NU):
    """Random return paths: trial-stress coordinates a1, a2, a3 [MPa] and the constants."""
    a1, a2, a3 = rng.uniform(-0.4, 0.4, (3, m))
    return a1, a1 * a1 / 3.0, a2 * a2 + 2.0 * a3 * a3, E / (3 * (1 - nu)), E / (1 + nu)


def _q(dg, w1, w2, c1, c2):
    """q(dg) written out independently of the kernel (von Mises of the scaled trial stress)."""
    f1, f2 = 1 / (1 + c1 * dg), 1 / (1 + c2 * dg)
    return np.sqrt(1.5 * (w1 * f1**2 + w2 * f2**2))


def test_branch_root_recovers_a_planted_root():
    # choose dg*, then the plastic strain at the start of the step that makes G(dg*) = 0
    rng = np.random.default_rng(1)
    m = 300
    _a1, w1, w2, c1, c2 = _path(rng, m)
    dg_true = rng.uniform(1e-4, 0.2, m)
    q_true = _q(dg_true, w1, w2, c1, c2)
    A = q_true * rng.uniform(0.3, 0.9, m)
    B = rng.uniform(0.05, 0.5, m)
    n = rng.uniform(0.2, 1.0, m)
    ebn = ((q_true - A) / B) ** (1 / n) - (2 / 3) * dg_true * q_true
    keep = ebn >= 0
    k = np.flatnonzero(keep)
    lo, hi = np.zeros(k.size), np.full(k.size, 1.0)
    dg = fe_return.branch_roots(k, w1, w2, c1, c2, ebn, A, B, n, lo, hi, 1e-13, 80)
    assert k.size > 100
    np.testing.assert_allclose(dg, dg_true[k], rtol=1e-9)
    # G changes sign at the root: negative a little below it, positive a little above
    sub = (w1[k], w2[k], c1, c2, ebn[k], A[k], B[k], n[k])
    assert np.all(fe_return.branch_G(dg_true[k] * (1 - 1e-6), *sub) < 0)
    assert np.all(fe_return.branch_G(dg_true[k] * (1 + 1e-6), *sub) > 0)
    np.testing.assert_allclose(fe_return.branch_G(dg_true[k], *sub), 0.0, atol=1e-12)


def test_q_values_follow_the_scaled_trial_stress():
    rng = np.random.default_rng(7)
    _a1, w1, w2, c1, c2 = _path(rng, 200)
    dg = rng.uniform(0.0, 0.3, 200)
    np.testing.assert_allclose(fe_return.q_values(dg, w1, w2, c1, c2), _q(dg, w1, w2, c1, c2),
                               rtol=1e-14)


@pytest.mark.parametrize("frozen", [False, True])
def test_band_root_recovers_a_planted_root(frozen):
    # a wide band (its radius rises along the return path): shift both branches' A so that
    # phi(dg*) = q(dg*) - R(ebar(dg*), I1(dg*)) = 0 for a chosen dg*
    rng = np.random.default_rng(2 + frozen)
    m = 300
    a1, w1, w2, c1, c2 = _path(rng, m)
    law = jcp.UniaxialLaw.at(52.0, E52, card=CARD, transition_kPa=(100.0, 250.0))
    At, Bt, nt, Ac, Bc, nc, off, pc, pt = law.constants
    dg_true = rng.uniform(1e-4, 0.05, m)
    q_true = _q(dg_true, w1, w2, c1, c2)
    ebn = rng.uniform(0.0, 0.05, m)
    e = ebn + (2 / 3) * dg_true * q_true
    w = rng.uniform(0, 1, m) if frozen else law.tension_weight(
        np.sqrt(2) * a1 / (1 + c1 * dg_true) + off)
    r0 = w * (Bt * e**nt) + (1 - w) * (Bc * e**nc)
    out = np.empty(m)
    gap = Ac - At
    for k in range(m):
        # one planted law per point: A+ and A- moved so that R = q at dg*, their gap kept
        shift = q_true[k] - r0[k]
        consts = (shift - (1 - w[k]) * gap, Bt, nt, shift + w[k] * gap, Bc, nc, off, pc, pt)
        out[k] = fe_return.band_roots(w1[k:k + 1], w2[k:k + 1], c1, c2, ebn[k:k + 1],
                                      a1[k:k + 1], off, np.array([1.0]), w[k:k + 1], frozen,
                                      consts, 1e-13, 320)[0]
    np.testing.assert_allclose(out, dg_true, rtol=1e-8)


@pytest.mark.parametrize("option", [dict(), dict(prestress=True), dict(transition_kPa=(2.0, 5.0)),
                                    dict(prestress=True, transition_kPa=(100.0, 250.0))])
def test_batch_return_is_the_return_of_each_point_alone(option):
    # 400 points in one call: every point's result is that of the point alone (no state
    # shared between points; the array arithmetic around the solves, e.g. the SIMD power and
    # the small matrix products, may round a 1-row array differently in the last bit), and
    # every plastic point not held lies on Eq. 31's surface
    law = jcp.UniaxialLaw.at(52.0, E52, card=CARD, **option)
    rng = np.random.default_rng(4)
    m = 400
    eps = rng.uniform(-0.05, 0.05, (m, 3))
    eb0 = rng.choice([0.0, 1e-4, 0.02], m)
    stress, ep, eb, tan, pl, held = fe_material.return_map(eps, np.zeros((m, 3)), eb0, law, NU)
    assert pl.sum() > m // 2
    for k in rng.choice(m, 40, replace=False):
        one = fe_material.return_map(eps[k:k + 1], np.zeros((1, 3)), eb0[k:k + 1], law, NU)
        for a, b in zip(one, (stress, ep, eb, tan, pl, held)):
            np.testing.assert_allclose(a[0], b[k], rtol=1e-12, atol=1e-16)
    free = pl & ~held
    q = fe_material.von_mises(stress[free])
    radius = law.radius(eb[free], stress[free, 0] + stress[free, 1] + law.i1_offset_MPa)
    np.testing.assert_allclose(q, radius, rtol=1e-9)


def test_frozen_weight_return_lies_on_the_blended_surface():
    # the FE driver's frozen tension weights: q = w R+ + (1 - w) R- with w as given
    law = jcp.UniaxialLaw.at(52.0, E52, card=CARD, transition_kPa=(2.0, 5.0))
    At, Bt, nt, Ac, Bc, nc, *_ = law.constants
    rng = np.random.default_rng(5)
    m = 300
    eps = rng.uniform(-0.05, 0.05, (m, 3))
    w = rng.uniform(0, 1, m)
    stress, _ep, eb, _tan, pl, _held = fe_material.return_map(
        eps, np.zeros((m, 3)), np.zeros(m), law, NU, weight=w)
    assert pl.sum() > m // 2
    q = fe_material.von_mises(stress[pl])
    e = eb[pl]
    np.testing.assert_allclose(q, w[pl] * (At + Bt * e**nt) + (1 - w[pl]) * (Ac + Bc * e**nc),
                               rtol=1e-9)

"""Hard cases of the JC-p law, the fibre beam and the FE: branch switch, grids, vacuum edges
(docs/design.md §7, docs/jcp.md)."""
from functools import partial

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vppdic.models import fe, fe_material, fibre, jcp

CARD = jcp.load_card()
yield_stress_derivative = partial(jcp.yield_stress_derivative, card=CARD)
yield_stress = partial(jcp.yield_stress, card=CARD)
law_constants = partial(jcp.law_constants, card=CARD)
law_at = partial(jcp.UniaxialLaw.at, card=CARD)
load_displacement = partial(jcp.load_displacement, card=CARD)
midspan_distribution = partial(jcp.midspan_distribution, card=CARD)

pytestmark = pytest.mark.stability
E91 = 68e5 / 6.4e5
GEOM = dict(width_mm=120.0, height_mm=40.0, support_span_mm=480.0, load_span_mm=240.0)


@pytest.mark.parametrize("eps_p", [0.0, 1e-300])
@pytest.mark.parametrize("sign", ["+", "-"])
def test_yield_at_zero_and_denormal_plastic_strain(eps_p, sign):
    A, B, n = law_constants(91, sign)
    s = yield_stress(eps_p, 91, sign)
    assert np.isfinite(s) and s == pytest.approx(A + B * eps_p**n, rel=1e-15)
    d = yield_stress_derivative(eps_p, 91, sign)
    assert d == np.inf if eps_p == 0 else (np.isfinite(d) and d > 1e50)


@pytest.mark.parametrize("vac", [0.0, 101.0, 101.325])
def test_vacuum_edges_are_valid(vac):
    for sign in "+-":
        _A, _B, n = law_constants(vac, sign)
        assert 0 < n < 1
        assert np.isfinite(yield_stress([0.0, 0.1], vac, sign)).all()


@pytest.mark.parametrize("vac", [101.33, 185.5, 200.0, 1e6])
def test_vacuum_beyond_atmosphere_or_exponent_zero_raises(vac):
    with pytest.raises(ValueError, match="vacuum_kPa"):
        law_constants(vac, "+")


def test_tie_rule_zero_invariant_is_the_closed_boundary():
    # I1 = 0 lies on the boundary of the branches: admissible up to the larger radius
    assert jcp.branch_sign(0.0) == -1 and jcp.branch_sign(-0.0) == -1
    assert jcp.branch_sign(1e-300) == 1
    law = law_at(91, E91)
    e = np.array([0.0, 1e-3, 0.05])
    R0 = law.radius(e, np.zeros(3))
    np.testing.assert_array_equal(R0, np.maximum(yield_stress(e, 91, "+"), yield_stress(e, 91, "-")))


def _exact_reversal(law, eps_a, eps_b):
    """Closed-form 1D path: tension yield at eps_a, then straight to eps_b (compression)."""
    st, ep, eb, _ = jcp.uniaxial_update(np.zeros(1), np.array([eps_a]), np.zeros(1), np.zeros(1),
                                        law, max_strain_increment=1.0)
    return st, ep, eb


def test_fibre_passing_from_tension_to_compression_within_a_step():
    law = law_at(91, E91)
    st, ep, eb = _exact_reversal(law, 0.01, None)
    one = jcp.uniaxial_update(np.array([0.01]), np.array([-0.01]), ep, eb, law,
                              max_strain_increment=1.0)
    many = jcp.uniaxial_update(np.array([0.01]), np.array([-0.01]), ep, eb, law,
                               max_strain_increment=1e-5)
    s1, ep1, eb1, _ = one
    assert s1[0] < 0  # now on the compression branch
    assert -s1[0] == pytest.approx(yield_stress(eb1, 91, "-")[0], rel=1e-10)
    assert -0.01 == pytest.approx(s1[0] / E91 + ep1[0], rel=1e-10)
    # uniaxial backward Euler is exact for a monotone increment: sub-steps agree
    np.testing.assert_allclose(many[0], s1, rtol=1e-9)
    np.testing.assert_allclose(many[2], eb1, rtol=1e-9)


def test_large_step_is_substepped_and_agrees():
    law = law_at(75, 7.5)
    big = jcp.uniaxial_update(np.zeros(3), np.array([0.5, -0.5, 0.2]), np.zeros(3), np.zeros(3),
                              law, max_strain_increment=0.01)  # 50 sub-steps
    one = jcp.uniaxial_update(np.zeros(3), np.array([0.5, -0.5, 0.2]), np.zeros(3), np.zeros(3),
                              law, max_strain_increment=10.0)
    for a, b in zip(big, one):
        np.testing.assert_allclose(a, b, rtol=1e-9)
    assert np.all(np.isfinite(big[0]))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-0.05, 0.05), min_size=1, max_size=25),
       st.sampled_from([0.0, 23.0, 52.0, 91.0, 101.0]), st.booleans(),
       st.sampled_from([(0.0, 0.0), (2.0, 5.0)]))
def test_property_converged_stress_rule_1d(path, vac, prestress, band):
    law = law_at(vac, 5.0, prestress=prestress, transition_kPa=band)
    off = law.i1_offset_MPa
    e_old = np.zeros(1)
    ep, eb = np.zeros(1), np.zeros(1)
    for e_new in path:
        e_new = np.array([e_new])
        st_, ep2, eb2, tan = jcp.uniaxial_update(e_old, e_new, ep, eb, law,
                                                 max_strain_increment=1.0)
        trial = 5.0 * (e_new[0] - ep[0])
        i1 = st_[0] + off  # Eq. 32 on the converged stress
        radius = float(law.radius(eb2[0], i1))
        assert abs(st_[0]) <= radius * (1 + 1e-10) + 1e-15
        assert eb2[0] >= eb[0]
        assert st_[0] * (ep2[0] - ep[0]) >= -1e-18  # dissipation of the step >= 0
        assert e_new[0] == pytest.approx(st_[0] / 5.0 + ep2[0], rel=1e-9, abs=1e-15)
        if eb2[0] > eb[0]:
            held = i1 == 0.0 and band == (0.0, 0.0)
            if not held:  # on the surface of the converged stress's own branch
                assert abs(st_[0]) == pytest.approx(radius, rel=1e-9)
            else:  # held on the boundary, between the two radii
                lo = min(yield_stress(eb2, vac, "+")[0], yield_stress(eb2, vac, "-")[0])
                assert lo * (1 - 1e-12) <= abs(st_[0]) <= radius * (1 + 1e-12)
            assert np.sign(st_[0]) == np.sign(trial)  # the return never flips the stress
        else:
            assert st_[0] == pytest.approx(trial, rel=1e-14, abs=1e-18)
        assert 0 <= tan[0] <= 5.0
        e_old, ep, eb = e_new, ep2, eb2


def test_prestressed_fibre_is_held_at_i1_zero_closed_form():
    # uniaxial tension with prestress at 91 kPa: I1 = s - 3p < 0 first, so the fibre yields on
    # the compression radius, hardens until R-(ebar) = 3p, then stays exactly at s = 3p (I1 = 0)
    law = law_at(91, E91, prestress=True)
    three_p = 3 * 0.091
    A, B, n = law_constants(91, "-")
    eb_star = ((three_p - A) / B) ** (1 / n)
    for eps in (0.01, 0.05, eb_star + three_p / E91 + 0.02, 0.3):
        st_, ep, eb, tan = jcp.uniaxial_update(np.zeros(1), np.array([eps]), np.zeros(1),
                                               np.zeros(1), law, max_strain_increment=1e-3)
        if eb[0] < eb_star:
            assert st_[0] == pytest.approx(A + B * eb[0] ** n, rel=1e-9)
        else:
            assert st_[0] == three_p and tan[0] == 0.0
        assert eps == pytest.approx(st_[0] / E91 + ep[0], rel=1e-10)


@settings(max_examples=40, deadline=None)
@given(st.floats(-0.05, 0.05), st.floats(-0.05, 0.05), st.floats(-0.05, 0.05),
       st.sampled_from([0.0, 1e-300, 1e-4, 0.02]), st.booleans(),
       st.sampled_from([(0.0, 0.0), (2.0, 5.0)]))
def test_property_plane_stress_return_on_surface(ex, ey, gxy, ebar, prestress, band):
    law = law_at(91, E91, prestress=prestress, transition_kPa=band)
    stress, _ep, eb, tan, pl, held = fe_material.return_map(
        np.array([[ex, ey, gxy]]), np.zeros((1, 3)), np.array([ebar]), law, 0.3)
    q = fe_material.von_mises(stress)[0]
    i1 = stress[0, 0] + stress[0, 1] + law.i1_offset_MPa
    radius = float(law.radius(eb[0], i1))
    assert q <= radius * (1 + 1e-9) + 1e-15
    if pl[0] and not held[0]:
        assert q == pytest.approx(radius, rel=1e-9) and eb[0] > ebar
    if held[0]:
        assert abs(i1) <= 1e-12 and q >= float(law.radius(eb[0], 1.0)) * (1 - 1e-9)
    assert np.all(np.isfinite(tan))


def test_fibre_root_at_large_curvature_from_a_single_step():
    law = law_at(91, E91)
    sec = fibre.Section(law, 120, 40, 200)
    M = sec.advance(1.2e-2)
    assert np.isfinite(M) and M > 0 and abs(sec.eps0 / 1.2e-2) < 20
    assert abs(np.sum(sec.stress)) * sec.area < 1e-9 * M / 20


def test_zero_vacuum_midspan_is_zero_not_nan():
    m = midspan_distribution([0.0, 30.0], E_MPa=E91, vacuum_kPa=0.0, **GEOM)
    assert np.all(m["stress_MPa"] == 0) and np.all(m["load_N"] == 0)
    P = load_displacement([0.0, 30.0], E_MPa=E91, vacuum_kPa=0.0, solver="fe", **GEOM)
    np.testing.assert_array_equal(P, 0.0)


def test_fe_single_huge_step_matches_stepped_solution():
    law = law_at(91, E91)
    one = fe.solve([20.0], law, mesh_mm=8.0, n_steps=1, **GEOM)  # one 20 mm step (line search)
    many = fe.solve([20.0], law, mesh_mm=8.0, n_steps=8, **GEOM)
    assert one["steps"] >= 1 and many["steps"] > one["steps"]
    assert one["load_N"][0] == pytest.approx(many["load_N"][0], rel=0.01)
    for r in (one, many):  # worst accepted Newton residual is stored and small
        assert r["worst_residual_N"] <= 1e-8 * 2 * r["load_N"][0] + 1e-12


def test_fe_tension_compression_switch_with_prestress_offset():
    # prestress: I1 = sxx + syy - 3p, so nearly all points start on the compression branch
    law = law_at(91, E91, prestress=True)
    r = fe.solve([5.0], law, mesh_mm=8.0, n_steps=3, **GEOM)
    base = fe.solve([5.0], law_at(91, E91), mesh_mm=8.0, n_steps=3, **GEOM)
    assert np.isfinite(r["load_N"]).all() and r["load_N"][0] > base["load_N"][0]


# --- the branch switch past 79-90 mm (prestress), grids, vacua and spans -----------------------

E_AT = {1.0: 2.0, 23.0: 2.5, 52.0: 5.0, 75.0: 7.5, 91.0: 68e5 / 6.4e5, 101.0: 11.5}
#: a transition band above its stability limit 2 (R- - R+)/3 at every plastic strain of these
#: curves (<= 329 kPa, L = 400 mm, 101 kPa, 120 mm) and one far below it (7 kPa; docs/jcp.md)
WIDE, NARROW = (100.0, 250.0), (2.0, 5.0)
OPTIONS = [dict(), dict(prestress=True), dict(transition_kPa=WIDE),
           dict(prestress=True, transition_kPa=WIDE), dict(transition_kPa=NARROW),
           dict(prestress=True, transition_kPa=NARROW)]
WELL_POSED = range(4)
D120 = np.linspace(0.0, 120.0, 41)


def _geom(span):
    return dict(width_mm=120.0, height_mm=40.0, support_span_mm=span, load_span_mm=span / 2)


@pytest.mark.parametrize("span", [400.0, 480.0])
@pytest.mark.parametrize("vac", [23.0, 75.0, 91.0, 101.0])
def test_fibre_follows_the_branch_switch_to_120_mm(vac, span):
    # with prestress the bottom fibres reach I1 = 0 at ~55-90 mm; the curve must go on,
    # without a drop (the stress is held at 3p, not dropped to the tension radius)
    kw = dict(E_MPa=E_AT[vac], vacuum_kPa=vac, prestress=True, **_geom(span))
    P = load_displacement(D120, **kw)
    assert np.all(np.isfinite(P)) and np.all(np.diff(P) > 0)
    m = midspan_distribution([120.0], **kw)
    bottom = m["stress_MPa"][0, 0]
    assert bottom == pytest.approx(3 * vac / 1000, rel=1e-6)  # held on I1 = 0: net tension 2p


@pytest.mark.parametrize("vac", [75.0, 91.0])
def test_fe_follows_the_branch_switch_to_120_mm(vac):
    # L = 480: the bottom row reaches I1 = 0 and is held there; the curve goes on to 120 mm,
    # although the held points have an indefinite tangent (an unstable path, followed here)
    law = law_at(vac, E_AT[vac], prestress=True)
    d = [60.0, 90.0, 120.0]
    r = fe.solve(d, law, mesh_mm=6.0, n_steps=15, **GEOM)
    P_f = fibre.load_displacement(d, law, **GEOM)
    assert np.all(np.isfinite(r["load_N"])) and r["held_points"] > 0
    assert 0 < r["unstable_points"] <= r["held_points"]
    np.testing.assert_allclose(r["load_N"], P_f, rtol=0.02)


def _plane_stress_held_tangent(law, strain, nu):
    """Closed form of the tangent of a point held on I1 = 0 (prestress), from a virgin state.

    Common eigenbasis of C and P: a = M^T C eps (a1 in-plane mean, a2, a3 deviatoric). The J2
    return scales a1 by 1/(1 + c1 dg) and a2, a3 by 1/(1 + c2 dg); the hold fixes
    b1 = 3p/sqrt(2), so 1 + c2 dg = 1 + kappa (a1/b1 - 1) (kappa = c2/c1) and
    d b2/d a1 = -kappa a2 / (b1 den^2), d b2/d a2 = 1/den (a3 alike), d b1/d a = 0.
    """
    E = law.E_MPa
    c1, c2 = E / (3 * (1 - nu)), E / (1 + nu)
    kappa = c2 / c1
    r2 = np.sqrt(2.0)
    M = np.array([[1 / r2, -1 / r2, 0.0], [1 / r2, 1 / r2, 0.0], [0.0, 0.0, 1.0]])
    C = fe_material.elastic_matrix(E, nu)
    a = M.T @ (C @ strain)
    b1 = -law.i1_offset_MPa / r2
    den = 1 + kappa * (a[0] / b1 - 1)
    J = np.array([[0.0, 0.0, 0.0], [-kappa * a[1] / (b1 * den**2), 1 / den, 0.0],
                  [-kappa * a[2] / (b1 * den**2), 0.0, 1 / den]])
    return M @ np.array([b1, a[1] / den, a[2] / den]), M @ J @ M.T @ C


@pytest.mark.parametrize("strain", [[0.04, -0.012, 0.0], [0.04, -0.012, 0.02]])
def test_held_point_tangent_is_indefinite_in_plane_stress(strain):
    # a point held on I1 = 0 absorbs in-plane stretch by deviatoric flow, which relaxes its
    # deviatoric stress: negative second-order work (the 1D fibre, where q = |s|, has tangent 0)
    law = law_at(91, E91, prestress=True)
    eps = np.array(strain)
    st_, _ep, _eb, D, pl, held = fe_material.return_map(eps[None], np.zeros((1, 3)),
                                                        np.array([0.05]), law, 0.3)
    assert pl[0] and held[0]
    s_ref, D_ref = _plane_stress_held_tangent(law, eps, 0.3)
    np.testing.assert_allclose(st_[0], s_ref, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(D[0], D_ref, rtol=1e-9, atol=1e-12 * law.E_MPa)
    np.testing.assert_allclose(np.array([1.0, 1.0, 0.0]) @ D_ref, 0.0, atol=1e-12)  # I1 held
    lam = np.linalg.eigvalsh(0.5 * (D_ref + D_ref.T))
    assert lam[0] < -0.1 * law.E_MPa and fe_material.indefinite(D, law.E_MPa)[0]


def test_band_tangent_indefinite_below_the_stability_limit_not_above():
    # inside a band the radius falls by R- - R+ over PC + PT: far below the stability limit
    # 2 (R- - R+)/3 (66 kPa at 52 kPa, ebar = 0.05) the tangent is indefinite; above it stable
    eps, eb = np.array([[0.002, -0.001, 0.03]]), np.array([0.05])
    gap = yield_stress(eb, 52, "-")[0] - yield_stress(eb, 52, "+")[0]
    assert 2e3 * gap / 3 == pytest.approx(66.2, abs=0.1)
    for band, unstable in (((2.0, 5.0), True), ((100.0, 250.0), False)):
        law = law_at(52, 5.0, transition_kPa=band)
        st_, _ep, eb2, D, pl, _h = fe_material.return_map(eps, np.zeros((1, 3)), eb, law, 0.3)
        w = float(law.tension_weight(st_[0, 0] + st_[0, 1]))
        assert pl[0] and 0 < w < 1  # plastic, inside the band
        assert fe_material.indefinite(D, law.E_MPa)[0] == unstable


@pytest.mark.parametrize("opt", range(len(OPTIONS)))
@pytest.mark.parametrize("span", [400.0, 480.0, 560.0])
@pytest.mark.parametrize("vac", [1.0, 23.0, 52.0, 75.0, 91.0, 101.0])
def test_fibre_finite_to_120_mm_every_vacuum_span_option(vac, span, opt):
    P = load_displacement(D120, E_MPa=E_AT[vac], vacuum_kPa=vac, length_mm=580.0,
                          **OPTIONS[opt], **_geom(span))
    assert np.all(np.isfinite(P)) and P[0] == 0 and np.all(P[1:] > 0)


@pytest.mark.parametrize("vac, opt", [(1.0, 0), (1.0, 2), (1.0, 3), (1.0, 4), (1.0, 5),
                                      (101.0, 0), (101.0, 1), (101.0, 2), (101.0, 3),
                                      (101.0, 4), (101.0, 5)])
def test_fe_finite_to_120_mm_at_the_vacuum_edges(vac, opt):
    P = load_displacement([30.0, 120.0], E_MPa=E_AT[vac], vacuum_kPa=vac, solver="fe",
                          mesh_mm=10.0, **OPTIONS[opt], **_geom(560.0))
    assert np.all(np.isfinite(P)) and np.all(P > 0)


@pytest.mark.parametrize("opt", range(len(OPTIONS)))
def test_fibre_p90_independent_of_requested_grid_and_converged_in_steps(opt):
    kw = dict(E_MPa=E91, vacuum_kPa=91.0, **OPTIONS[opt], **GEOM)
    law = law_at(91.0, E91, **OPTIONS[opt])
    grids = [np.array([90.0]), np.linspace(0, 90, 200), np.linspace(0, 120, 121),
             np.array([0.0, 45.0, 90.0, 150.0])]
    p90 = [float(load_displacement(g, **kw)[np.argmin(np.abs(g - 90.0))]) for g in grids]
    np.testing.assert_allclose(p90, p90[0], rtol=1e-12)  # one path, whatever the request
    coarse = np.linspace(0, 150, 7)  # 90 mm read between 75 and 100 mm
    assert np.interp(90.0, coarse, load_displacement(coarse, **kw)) == pytest.approx(
        p90[0], rel=0.01)
    steps = [fibre.load_displacement([90.0], law, n_steps=n, **GEOM)[0] for n in (160, 320, 640)]
    assert abs(steps[0] / steps[-1] - 1) < 0.005 and abs(steps[1] / steps[-1] - 1) < 0.002


@pytest.mark.parametrize("opt", WELL_POSED)
def test_fe_p90_independent_of_requested_grid_and_converged_in_steps(opt):
    law = law_at(91.0, E91, **OPTIONS[opt])
    kw = dict(mesh_mm=8.0, **GEOM)
    a = fe.solve([90.0], law, n_steps=12, **kw)["load_N"][0]
    b = fe.solve([30.0, 90.0, 100.0], law, n_steps=12, **kw)["load_N"][1]
    c = fe.solve(np.linspace(0, 100, 51), law, n_steps=12, **kw)["load_N"][45]  # PCHIP
    assert b == pytest.approx(a, rel=0.005) and c == pytest.approx(a, rel=0.01)
    fine = fe.solve([90.0], law, n_steps=24, **kw)["load_N"][0]
    assert a == pytest.approx(fine, rel=0.005)


@pytest.mark.parametrize("vac, span", [(23.0, 480.0), (52.0, 480.0), (75.0, 480.0),
                                       (91.0, 480.0), (52.0, 400.0), (52.0, 560.0)])
def test_fe_with_a_well_posed_band_is_step_converged_and_agrees_with_fibre(vac, span):
    # a band above its stability limit: no point softens, the FE path never folds (inviscid,
    # no relaxation time involved), P(90) is converged in steps to 0.5 % and within 2 % of
    # the fibre beam
    law = law_at(vac, E_AT[vac], transition_kPa=WIDE)
    kw = dict(mesh_mm=8.0, **_geom(span))
    a = fe.solve([30.0, 90.0], law, n_steps=12, **kw)
    fine = fe.solve([30.0, 90.0], law, n_steps=24, **kw)
    assert a["unstable_points"] == 0 and a["viscous_points"] == 0 and np.isnan(a["fold_at_mm"])
    np.testing.assert_allclose(a["load_N"], fine["load_N"], rtol=0.005)
    P_f = fibre.load_displacement([30.0, 90.0], law, **_geom(span))
    np.testing.assert_allclose(fine["load_N"], P_f, rtol=0.02)


def test_fe_with_a_narrow_band_is_finite_grid_independent_and_warned():
    # the hard case: a 7 kPa band at 52 kPa, L = 480 mm (limit 2 (R- - R+)/3 ~ 180 kPa at the
    # plastic strain reached). The law is warned; the inviscid path folds and the regularised
    # one (a viscous path past the fold, which depends on the relaxation time: not compared
    # with the fibre beam) reaches 120 mm with finite loads, whatever displacements are asked
    law = law_at(52.0, 5.0, transition_kPa=NARROW)
    eb = fibre.midspan_distribution([120.0], law, **GEOM)["plastic_strain"].max()
    warning = jcp.band_warnings(law, eb)
    assert len(warning) == 1 and jcp.band_stability_limit_kPa(law, eb) > 20 * 7.0
    kw = dict(mesh_mm=10.0, n_steps=15, allow_partial=True, **GEOM)
    a = fe.solve([90.0, 120.0], law, **kw)
    b = fe.solve([30.0, 90.0, 100.0, 120.0], law, **kw)
    for r in (a, b):
        assert r["fold_at_mm"] < 90.0 and r["viscous_points"] > 0 and r["stop_reason"] == ""
        assert np.all(np.isfinite(r["load_N"])) and np.all(r["load_N"] > 0)
    assert b["load_N"][1] == pytest.approx(a["load_N"][0], rel=0.01)
    assert b["load_N"][3] == pytest.approx(a["load_N"][1], rel=0.01)


def test_deflection_path_follows_a_moment_drop_exactly():
    # a path that rises, drops 10 % and rises again; the moment-area integral with elastic
    # unloading of the shear spans, evaluated by brute force over x, must match the closed form
    L, a, EI = 480.0, 120.0, 7e6
    kap = np.array([0.0, 1e-4, 5e-4, 1e-3, 1.5e-3, 2e-3, 3e-3])
    M = np.array([0.0, 700.0, 2000.0, 2500.0, 2250.0, 2400.0, 2700.0])
    d = fibre.deflection_path(kap, M, L, a, EI)
    x = np.linspace(0, a, 20001)
    assert d[0] == 0.0
    for i in range(1, kap.size):
        env = M[: i + 1].max()
        # loading curve kappa_L(m): first curvature at which the path reaches m
        mm = np.linspace(0, env, 4001)
        kl = np.array([np.interp(v, *_first_reach(kap[: i + 1], M[: i + 1], v)) for v in mm])
        m_max, m_now = env * x / a, M[i] * x / a
        k_x = np.interp(m_max, mm, kl) - (m_max - m_now) / EI
        ref = np.trapezoid(k_x * x, x) + kap[i] * a * (L / 2 - a)
        assert d[i] == pytest.approx(ref, rel=2e-4, abs=1e-9)


def _first_reach(kap, M, v):
    j = int(np.argmax(M >= v - 1e-12))
    j = max(j, 1)
    return [M[j - 1], M[j]], [kap[j - 1], kap[j]]


def test_range_warning_outside_table_v_fit():
    assert jcp.range_warnings(52.0, CARD) == [] and jcp.range_warnings(34.0, CARD) == []
    for vac in (23.0, 1.0, 101.3):
        w = jcp.range_warnings(vac, CARD)
        assert len(w) == 1 and "34-101 kPa" in w[0] and f"{vac:g} kPa" in w[0]


def test_fe_past_a_fold_is_step_converged_and_grid_independent():
    # prestress, L = 400 mm, 91 kPa: the inviscid path folds (~80 mm); the regularised path
    # (Duvaut-Lions at the unstable points from the last stable state on, steps of at most one
    # relaxation time) goes on, and P(90) neither depends on the step grid (steps doubled) nor
    # on the requested displacements
    law = law_at(91.0, E91, prestress=True)
    kw = dict(mesh_mm=10.0, allow_partial=True, **_geom(400.0))
    a = fe.solve([90.0], law, n_steps=15, **kw)
    assert a["fold_at_mm"] < 90.0 and a["regularised_at_mm"] < a["fold_at_mm"]
    assert np.isfinite(a["load_N"][0]) and a["stop_reason"] == ""
    fine = fe.solve([90.0], law, n_steps=30, **kw)
    assert fine["load_N"][0] == pytest.approx(a["load_N"][0], rel=0.005)
    grid = fe.solve([30.0, 90.0], law, n_steps=15, **kw)
    assert grid["load_N"][1] == pytest.approx(a["load_N"][0], rel=0.01)

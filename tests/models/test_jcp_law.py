"""JC-p law (Eq. 33 without rate/temperature, Table V) and its uniaxial update."""
from functools import partial

import numpy as np
import pytest

from vppdic.models import jcp

CARD = jcp.load_card()
yield_stress_derivative = partial(jcp.yield_stress_derivative, card=CARD)
yield_stress = partial(jcp.yield_stress, card=CARD)
law_constants = partial(jcp.law_constants, card=CARD)
law_at = partial(jcp.UniaxialLaw.at, card=CARD)

# Table V of the paper, typed from the table (independent of the shipped card vppdic/cards/jcp.yaml)
TABLE_V = {"-": (0.000085, 0.204, 0.16, 16.4, 0.8, 0.76),
           "+": (0.0027, 0.024, 0.03, 0.84, 0.87, 4.69)}
E91 = 68e5 / 6.4e5  # Table II EI_i / I at 91 kPa [MPa]


def eq33(eps_p, p_MPa, sign):
    al, be, Ps, ga, Up, ch = TABLE_V[sign]
    return al + be * p_MPa + (Ps + ga * p_MPa) * eps_p ** (Up - ch * p_MPa)


@pytest.mark.parametrize("sign", ["+", "-"])
@pytest.mark.parametrize("vac", [23.0, 52.0, 75.0, 91.0, 101.0])
def test_yield_stress_is_eq33_with_table_v(sign, vac):
    e = np.array([0.0, 1e-6, 1e-3, 0.02, 0.3])
    np.testing.assert_allclose(yield_stress(e, vac, sign), eq33(e, vac / 1000, sign),
                               rtol=1e-14, atol=0)
    s = 1 if sign == "+" else -1
    np.testing.assert_array_equal(yield_stress(e, vac, s), yield_stress(e, vac, sign))


def test_pressure_in_mpa_gives_plausible_initial_yield_and_positive_exponents():
    # p in MPa: ~19 kPa compression, ~5 kPa tension at 91 kPa (Sec. IV); kPa would give n < 0
    assert yield_stress(0.0, 91, "-") * 1000 == pytest.approx(18.649, abs=1e-3)
    assert yield_stress(0.0, 91, "+") * 1000 == pytest.approx(4.884, abs=1e-3)
    for sign in "+-":
        _A, _B, n = law_constants(91, sign)
        assert 0 < n < 1
        Up, ch = TABLE_V[sign][4:]
        assert Up - ch * 91 < -17  # what kPa would do
    card = CARD
    assert "Table V" in card.source


def test_derivative_matches_finite_difference_and_is_infinite_at_zero():
    for sign in "+-":
        e = np.array([1e-5, 1e-3, 0.05])
        h = 1e-6 * e
        fd = (yield_stress(e + h, 91, sign) - yield_stress(e - h, 91, sign)) / (2 * h)
        np.testing.assert_allclose(yield_stress_derivative(e, 91, sign), fd, rtol=1e-6)
        assert yield_stress_derivative(0.0, 91, sign) == np.inf


@pytest.mark.parametrize("bad", [-1.0, 101.4, 185.5, 500.0])
def test_vacuum_outside_physical_range_raises(bad):
    with pytest.raises(ValueError, match="vacuum_kPa"):
        yield_stress(0.0, bad, "+")


def test_bad_sign_and_negative_plastic_strain_raise():
    with pytest.raises(ValueError, match="sign"):
        yield_stress(0.0, 50, "t")
    with pytest.raises(ValueError, match="plastic_strain"):
        yield_stress(-1e-3, 50, "+")


def test_first_yield_from_virgin_state_satisfies_additive_split_to_1e10():
    law = law_at(91, E91)
    for eps in (6e-4, 2e-3, 0.05, -2e-3, -0.05):
        st, ep, eb, _t = jcp.uniaxial_update(np.zeros(1), np.array([eps]), np.zeros(1),
                                             np.zeros(1), law)
        sign = "+" if eps > 0 else "-"
        assert eb[0] > 0 and abs(ep[0]) == eb[0]
        assert abs(st[0]) == pytest.approx(yield_stress(eb, 91, sign)[0], rel=1e-10)
        assert eps == pytest.approx(st[0] / E91 + ep[0], rel=1e-10, abs=1e-16)


def test_elastic_below_yield_and_consistent_tangent():
    law = law_at(52, 5.0)
    A_t = yield_stress(0.0, 52, "+")
    eps = 0.5 * A_t / 5.0
    st, ep, eb, tan = jcp.uniaxial_update(np.zeros(1), np.array([eps]), np.zeros(1), np.zeros(1), law)
    assert st[0] == pytest.approx(5.0 * eps, rel=1e-15) and ep[0] == 0 and tan[0] == 5.0
    # tangent of a plastic fibre = d sigma / d eps by finite differences
    e0 = np.array([0.01])
    s1 = jcp.uniaxial_update(np.zeros(1), e0 * (1 + 1e-7), np.zeros(1), np.zeros(1), law)[0]
    s0 = jcp.uniaxial_update(np.zeros(1), e0 * (1 - 1e-7), np.zeros(1), np.zeros(1), law)[0]
    t = jcp.uniaxial_update(np.zeros(1), e0, np.zeros(1), np.zeros(1), law)[3]
    assert t[0] == pytest.approx(((s1 - s0) / (2e-9))[0], rel=1e-5)


def test_unloading_after_yield_is_elastic():
    law = law_at(91, E91)
    st, ep, eb, _ = jcp.uniaxial_update(np.zeros(1), np.array([-0.02]), np.zeros(1), np.zeros(1), law)
    st2, ep2, eb2, tan = jcp.uniaxial_update(np.array([-0.02]), np.array([-0.0199]), ep, eb, law)
    assert ep2[0] == ep[0] and eb2[0] == eb[0] and tan[0] == E91
    assert st2[0] - st[0] == pytest.approx(E91 * 1e-4, rel=1e-12)


def test_transition_band_blends_radii_linearly_in_mean_stress():
    # mat_124-style band: full compression radius at I1/3 <= -pc, tension at I1/3 >= pt
    law = law_at(91, E91, transition_kPa=(2.0, 6.0))
    pc, pt = 2e-3, 6e-3
    e = 0.01
    Rt, Rc = yield_stress(e, 91, "+"), yield_stress(e, 91, "-")
    for sm, w in ((-3 * pc, 0.0), (-pc, 0.0), (0.0, 0.25), (2e-3, 0.5), (pt, 1.0), (1.0, 1.0)):
        i1 = 3 * sm
        assert float(law.tension_weight(i1)) == pytest.approx(w, abs=1e-12)
        assert float(law.radius(e, i1)) == pytest.approx(w * Rt + (1 - w) * Rc, rel=1e-12)
    sharp = law_at(91, E91)
    assert float(sharp.radius(e, 1e-9)) == Rt and float(sharp.radius(e, -1e-9)) == Rc
    with pytest.raises(ValueError, match="transition_kPa"):
        law_at(91, E91, transition_kPa=(-1.0, 0.0))


def _perfectly_plastic(pc_kPa, pt_kPa, At=0.005, Ac=0.035):
    """Both radii constant (B = 0): R- - R+ = 30 kPa at every plastic strain."""
    return jcp.UniaxialLaw(5.0, (At, Ac), (0.0, 0.0), (1.0, 1.0), 0.0, pc_kPa / 1e3, pt_kPa / 1e3)


def test_band_stability_limit_is_where_the_return_stops_being_unique():
    # on the compression side of the band the return moves I1 towards 0 and the radius falls;
    # the residual q - R must fall along the return for a unique root. Equibiaxial plane
    # stress (q = |I1|/2, the worst state): d(q - R)/ds = -1 + 2 (R- - R+) / (3 (PC + PT)),
    # so the limit is 2 (R- - R+)/3 = 20 kPa; uniaxial (q = |I1|): half of it
    from vppdic.models.fe_material import von_mises
    limit = 2e3 * (0.035 - 0.005) / 3
    assert jcp.band_stability_limit_kPa(_perfectly_plastic(10, 10), 0.3) == pytest.approx(
        limit, rel=1e-12)
    for state, need in (("equibiaxial", limit), ("uniaxial", limit / 2)):
        for width, unique in ((1.01 * need, True), (0.99 * need, False)):
            law = _perfectly_plastic(0.5 * width, 0.5 * width)
            n_dir = (1.0, 1.0) if state == "equibiaxial" else (1.0, 0.0)
            s = np.linspace(-3 * law.pc_MPa / sum(n_dir), 0.0, 201)[:-1]  # I1/3 in [-pc, 0)
            stress = np.stack([s * n_dir[0], s * n_dir[1], 0 * s], axis=1)
            phi = von_mises(stress) - law.radius(0.0, stress[:, 0] + stress[:, 1])
            assert np.all(np.diff(phi) < 0) == unique  # s rises towards 0 along the return
    # Table V: 2/3 of the largest gap over 0 ... ebar (the gap grows with plastic strain)
    law = law_at(52, 5.0, transition_kPa=(2.0, 5.0))
    gap = yield_stress(0.05, 52, "-") - yield_stress(0.05, 52, "+")
    assert jcp.band_stability_limit_kPa(law, 0.05) == pytest.approx(2e3 * gap / 3, rel=1e-12)
    assert jcp.band_stability_limit_kPa(law_at(1.0, 2.0), 1e-4) == 0.0  # R+ > R- at 1 kPa
    with pytest.raises(ValueError, match="plastic_strain"):
        jcp.band_stability_limit_kPa(law, -0.1)


def test_band_warning_only_below_the_stability_limit():
    warn = jcp.band_warnings(law_at(52, 5.0, transition_kPa=(2.0, 5.0)), 0.05)
    assert len(warn) == 1 and "PC + PT = 7 kPa" in warn[0] and "66.2 kPa" in warn[0]
    assert jcp.band_warnings(law_at(52, 5.0, transition_kPa=(100.0, 250.0)), 0.2) == []
    assert jcp.band_warnings(law_at(52, 5.0), 0.2) == []  # no band, Eq. 32 as printed


def test_band_return_lands_on_the_blended_radius_of_the_converged_stress():
    law = law_at(52, 5.0, transition_kPa=(5.0, 5.0))
    for eps in (0.004, 0.02, -0.003, -0.03):
        st, ep, eb, _t = jcp.uniaxial_update(np.zeros(1), np.array([eps]), np.zeros(1),
                                             np.zeros(1), law)
        assert abs(st[0]) == pytest.approx(float(law.radius(eb[0], st[0])), rel=1e-10)
        assert eps == pytest.approx(st[0] / 5.0 + ep[0], rel=1e-10)


def test_card_carries_fitted_range_and_is_passed_not_read():
    assert CARD.fitted_vacuum_kPa == (34.0, 101.0)
    assert jcp.range_warnings(75.0, CARD) == []
    import inspect
    from vppdic.models import fe, fibre, jcp_law
    for mod in (jcp_law, fibre, fe, jcp):  # no hidden card reads in the numeric core
        src = inspect.getsource(mod)
        assert src.count("load_card(") <= (2 if mod is jcp_law else 0), mod.__name__

"""JC-p 2D plane-stress FE (solver B): elastic branch, fibre agreement, rollers, mesh.

Coarse meshes and few steps only (CI budget); the fine studies are in
``python -m vppdic.bench jcp``.
"""
from functools import partial

import numpy as np
import pytest

from vppdic.mechanics import fourpoint
from vppdic.models import fe, fibre, jcp

CARD = jcp.load_card()
law_at = partial(jcp.UniaxialLaw.at, card=CARD)
load_displacement = partial(jcp.load_displacement, card=CARD)

GEOM = dict(width_mm=120.0, height_mm=40.0, support_span_mm=480.0, load_span_mm=240.0)
E91 = 68e5 / 6.4e5
I = 120 * 40**3 / 12


@pytest.fixture(scope="module")
def law():
    return law_at(91, E91)


def test_mesh_has_nodes_on_load_and_support_lines_and_no_slivers():
    for h in (6.0, 4.0, 3.0, 2.0, 1.5):
        m = fe.Mesh(half_length=290, height=40, x_load=120, x_support=240, h=h)
        assert np.any(np.isclose(m.x, 120)) and np.any(np.isclose(m.x, 240))
        dx, dy = np.diff(m.x), np.diff(m.y)
        assert dx.max() <= h + 1e-9 and dy.max() <= h + 1e-9
        assert dx.min() >= 0.5 * h and dy.min() >= 0.5 * h


def test_elastic_branch_vs_euler_bernoulli_and_timoshenko(law):
    # elastic FE at 3 mm: Euler-Bernoulli ignores shear; Timoshenko (k = 5/6, nu = 0.3)
    # adds 6 E I / (k G A a (3L - 4a)) = 2.17 % load-point flexibility
    d = 0.5
    r = fe.solve([d], law, mesh_mm=3.0, elastic_only=True, n_steps=1, **GEOM)
    P_eb = d / float(fourpoint.elastic_load_point_deflection(1.0, E91 * I, 480, 120))
    nu, a, L = 0.3, 120.0, 480.0
    G, A = E91 / (2 * (1 + nu)), 120 * 40.0
    shear = 6 * E91 * I / (5 / 6 * G * A * a * (3 * L - 4 * a))
    assert shear == pytest.approx(0.0217, abs=2e-4)
    P_timo = P_eb / (1 + shear)
    assert r["load_N"][0] < P_eb
    assert r["load_N"][0] == pytest.approx(P_timo, rel=5e-3)


E_AT = {23.0: 2.5, 52.0: 5.0, 75.0: 7.5, 91.0: E91}  # Table II EI_i / I [MPa]
#: A transition band above its stability limit 2 (R- - R+)/3 at every plastic strain these
#: curves reach (<= 0.19 at L = 480 mm, limit <= 216 kPa); docs/jcp.md
WIDE = (100.0, 250.0)
#: A band far below it (7 kPa against 56-307 kPa): the hard case of the last test
NARROW = (2.0, 5.0)
OPTIONS = {"eq32": dict(), "prestress": dict(prestress=True),
           "band": dict(transition_kPa=WIDE),
           "prestress+band": dict(prestress=True, transition_kPa=WIDE)}
CASES = [(v, o) for v in (23.0, 52.0, 75.0, 91.0) for o in OPTIONS]


@pytest.mark.parametrize("vac, option", CASES)
def test_fe_agrees_with_fibre_within_2_percent(vac, option):
    # two independent structural models of the same law (plane sections vs 2D plane stress,
    # shear flexibility and load introduction included): 6 mm mesh, 3-90 mm
    law = law_at(vac, E_AT[vac], **OPTIONS[option])
    d = [3.0, 10.0, 30.0, 60.0, 90.0]
    r = fe.solve(d, law, mesh_mm=6.0, n_steps=15, **GEOM)
    P_f = fibre.load_displacement(d, law, **GEOM)
    np.testing.assert_allclose(r["load_N"], P_f, rtol=0.02)
    assert r["worst_residual_N"] < 1e-3 * max(P_f)  # Newton residual stored and bounded
    if option.endswith("band"):  # a well-posed band: no softening point, no warning
        assert r["unstable_points"] == 0 and np.isnan(r["fold_at_mm"])
        eb = fibre.midspan_distribution([90.0], law, **GEOM)["plastic_strain"].max()
        assert jcp.band_warnings(law, eb) == []


def test_roller_model_sensitivity_is_bounded(law):
    kw = dict(mesh_mm=6.0, n_steps=3, patch_mm=13.0, **GEOM)  # 3-node patches
    node = fe.solve([10.0], law, roller="node", **kw)["load_N"][0]
    hinged = fe.solve([10.0], law, roller="hinged", **kw)["load_N"][0]
    patch = fe.solve([10.0], law, roller="patch", **kw)["load_N"][0]
    # a rotating roller spreads the load without a moment: within 1 % of the point roller
    assert hinged == pytest.approx(node, rel=0.01)
    # a rigid non-rotating patch adds a spurious rotational restraint (stiffer; docs/design.md §6.5)
    assert patch > 1.1 * node


def test_mesh_refinement_changes_load_little(law):
    p6 = fe.solve([30.0], law, mesh_mm=6.0, n_steps=4, **GEOM)["load_N"][0]
    p4 = fe.solve([30.0], law, mesh_mm=4.0, n_steps=4, **GEOM)["load_N"][0]
    assert p4 < p6 and p4 == pytest.approx(p6, rel=0.02)


def test_midspan_distribution_neutral_axis_up(law):
    r = fe.solve([10.0, 40.0], law, mesh_mm=6.0, n_steps=4, midspan=True, **GEOM)
    m = r["midspan"]
    assert m["stress_MPa"].shape == (2, m["y_mm"].size)
    assert 0 < m["neutral_axis_mm"][0] < m["neutral_axis_mm"][1] < 20
    assert np.all(-m["stress_MPa"].min(axis=1) > m["stress_MPa"].max(axis=1))


def test_public_api_fe_solver(law):
    P = load_displacement([0.0, 5.0], E_MPa=E91, vacuum_kPa=91, solver="fe", mesh_mm=8.0,
                              **GEOM)
    assert P[0] == 0 and 5 < P[1] < 20
    with pytest.raises(ValueError, match="roller"):
        fe.solve([1.0], law, roller="cylinder", **GEOM)


def test_fe_narrow_band_inviscid_stops_and_the_regularised_path_goes_on():
    # a band narrower than 2 (R- - R+)/3 makes the return non-unique for some plane-stress
    # states (the radius falls faster than the stress as the point moves towards tension): the
    # law is warned, the inviscid FE path folds and ends (NaN beyond); the loads before it
    # still agree with the fibre beam
    law = law_at(52.0, 5.0, transition_kPa=NARROW)
    d = [3.0, 10.0, 60.0]
    kw = dict(mesh_mm=6.0, n_steps=15, allow_partial=True, **GEOM)
    r = fe.solve(d, law, viscosity_s=0.0, **kw)
    P_f = fibre.load_displacement(d, law, **GEOM)
    eb = fibre.midspan_distribution([60.0], law, **GEOM)["plastic_strain"].max()
    assert len(jcp.band_warnings(law, eb)) == 1
    assert 10.0 < r["stopped_at_mm"] < 60.0 and np.isnan(r["load_N"][2])
    np.testing.assert_allclose(r["load_N"][:2], P_f[:2], rtol=0.02)
    # the stop names its cause: band points whose material tangent is indefinite
    assert r["unstable_points"] > 0
    assert "inside the transition band" in r["stop_reason"] and "(R- - R+)/3" in r["stop_reason"]
    assert "No point was regularised" in r["stop_reason"]
    # default: where the inviscid path folds, the solver goes back to the last state without an
    # unstable point and follows the path from there with the Duvaut-Lions update at unstable
    # points: the same path bit for bit before that state, then on to 60 mm, finite and rising
    v = fe.solve(d, law, **kw)
    assert v["fold_at_mm"] == r["stopped_at_mm"] and np.isnan(v["stopped_at_mm"])
    assert 3.0 <= v["regularised_at_mm"] < v["fold_at_mm"]
    assert v["load_N"][0] == r["load_N"][0]
    assert v["viscous_points"] > 0 and v["stop_reason"] == ""
    assert np.all(np.isfinite(v["load_N"])) and v["load_N"][2] > v["load_N"][1]

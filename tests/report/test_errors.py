import numpy as np
import pytest

from vppdic.report.errors import error_start_mm, loading_branch, relative_error_curve
from vppdic.report.table_vi import build_table_vi, table_vi_rows


def _test_log():
    """Loading to 90 mm (P = 50 tanh(d/30)), a hold, then unloading: exact closed form."""
    d_up = np.linspace(0, 90, 901)
    d = np.concatenate([d_up, np.full(50, 90.0), np.linspace(90, 60, 300)])
    p = np.concatenate([50 * np.tanh(d_up / 30), np.full(50, 50 * np.tanh(3.0)),
                        50 * np.tanh(3.0) - 2.0 * (90 - np.linspace(90, 60, 300))])
    return d, p


def test_loading_branch_drops_hold_and_unloading():
    d, p = _test_log()
    db, pb = loading_branch(d, p)
    assert db[-1] == 90.0 and np.all(np.diff(db) > 0)
    assert db.size == 901


def test_constant_relative_offset_is_recovered_exactly():
    d, p = _test_log()
    dm = np.linspace(0, 95, 400)
    pm = 1.1 * 50 * np.tanh(dm / 30)  # a model 10% stiffer everywhere
    c = relative_error_curve(d, p, dm, pm, n_points=80)
    # linear interpolation of tanh on these grids errs < 1e-4 relative
    np.testing.assert_allclose(c.relative_error, 0.10, atol=2e-4)
    assert c.average_abs_pct == pytest.approx(10.0, abs=0.02)
    assert c.maximum_abs_pct == pytest.approx(10.0, abs=0.02)
    assert c.displacement_mm[-1] == 90.0


def test_threshold_rule_for_curve_starting_at_zero_load():
    d = np.linspace(0, 50, 501)
    p = np.where(d < 5, 0.0, (d - 5) * 2.0)  # seating toe: exactly zero load up to 5 mm
    start = error_start_mm(d, p, threshold_mm=2.0, threshold_fraction_of_peak=0.1)
    # peak 90 N -> 9 N reached at d = 9.5 mm
    assert start == pytest.approx(9.5, abs=0.1 + 1e-9)
    c = relative_error_curve(d, p, d, p * 0.95)
    assert np.all(np.isfinite(c.relative_error))
    np.testing.assert_allclose(c.relative_error, -0.05, atol=1e-9)


def test_zero_test_load_everywhere_is_an_error():
    d = np.linspace(0, 10, 11)
    with pytest.raises(ValueError, match="never rises above zero"):
        relative_error_curve(d, np.zeros(11), d, d)


def test_table_vi_recomputed_independently():
    d, p = _test_log()
    dm = np.linspace(0, 95, 400)
    curves, vac = {}, {}
    for k, (test, v, f) in enumerate([("a", 23.0, 1.2), ("b", 23.0, 1.1), ("c", 91.0, 0.9)]):
        curves[("VPPB", test)] = relative_error_curve(d, p, dm, f * 50 * np.tanh(dm / 30))
        curves[("JC-p", test)] = relative_error_curve(d, p, dm, (f - 0.05) * 50 * np.tanh(dm / 30))
        vac[test] = v
    t = build_table_vi(curves, vac)
    assert t.models == ("JC-p", "VPPB") and list(t.vacuum_kPa) == [23.0, 91.0]
    i = t.models.index("VPPB")
    assert t.average_error_pct[i, 0] == pytest.approx(15.0, abs=0.05)  # mean of 20 % and 10 %
    assert t.average_error_std_pct[i, 0] == pytest.approx(np.std([20, 10], ddof=1), abs=0.05)
    assert t.maximum_error_pct[i, 1] == pytest.approx(10.0, abs=0.05)
    assert t.n_tests[i, 0] == 2 and t.n_tests[i, 1] == 1
    rows = table_vi_rows(t)
    assert len(rows) == 4 and {r["model"] for r in rows} == {"VPPB", "JC-p"}

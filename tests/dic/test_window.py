"""Warm-started frames prepare only the window their subsets can reach; the result must be
the one the whole frame gives (to rounding of the B-spline prefilter at the window edge)."""
import numpy as np
import pytest

from vppdic.dic import Correlator, engine
from vppdic.status import Status
from vppdic.testing import dic_images as T

SHAPE = (400, 640)
ROI = {"x_min_px": 220, "x_max_px": 420, "y_min_px": 170, "y_max_px": 230}


def _sequence(ref, frames, whole, monkeypatch):
    monkeypatch.setattr(engine, "WINDOW_MAX_FRACTION", -1.0 if whole else 0.8)
    c = Correlator(ref, roi=ROI)
    prev, out, windows = None, [], []
    orig = c._prepare_current

    def spy(current, window=None):
        windows.append(window)
        return orig(current, window)
    c._prepare_current = spy
    for fr in frames:
        r = c.run(fr, prev)
        prev = c.to_dataset(r)
        out.append(r)
    return out, windows


@pytest.fixture(scope="module")
def ref():
    return T.render(SHAPE, seed=5)


def _compare(a, b):
    for ra, rb in zip(a, b):
        assert np.array_equal(ra.status, rb.status)
        ok = ra.status == Status.OK
        assert ok.mean() > 0.95
        assert np.max(np.abs(ra.params[ok] - rb.params[ok])) < 1e-11


def test_windowed_frames_equal_whole_frames(ref, monkeypatch):
    fields = [T.affine(0.4 * k, 1e-3 * k, 0.0, 1.5 * k, 0.0, -5e-4 * k, 320, 200)
              for k in range(1, 4)]
    frames = [T.render(SHAPE, f, seed=5, noise=0.01) for f in fields]
    win, used = _sequence(ref, frames, False, monkeypatch)
    whole, _ = _sequence(ref, frames, True, monkeypatch)
    assert used[0] is None and all(w is not None for w in used[1:])  # first frame: no prior
    y0, y1, x0, x1 = used[-1]
    assert (y1 - y0) * (x1 - x0) < 0.5 * SHAPE[0] * SHAPE[1]
    _compare(win, whole)


def test_a_jump_past_the_window_falls_back_to_the_whole_frame(ref, monkeypatch):
    """The second frame moves 60 px beyond the first one's prediction: the warm start fails,
    the window is abandoned, and the seed search on the whole frame finds the motion."""
    frames = [T.render(SHAPE, T.translation(1.3, 0.6), seed=5),
              T.render(SHAPE, T.translation(61.3, -20.4), seed=5)]
    win, used = _sequence(ref, frames, False, monkeypatch)
    whole, _ = _sequence(ref, frames, True, monkeypatch)
    assert used[1] is not None and used[2] is None  # window tried, then the whole frame
    _compare(win, whole)
    ok = win[1].status == Status.OK
    assert np.allclose(win[1].params[ok, 0], 61.3, atol=0.01)
    assert np.allclose(win[1].params[ok, 3], -20.4, atol=0.01)

"""Shared analytic speckle scenes for the DIC tests and the DIC hard cases (rendered once per
pytest run; exact Gaussian-dot truth, no interpolated images)."""
import pytest

from vppdic.testing import dic_images as T

SHAPE = (160, 200)


@pytest.fixture(scope="session")
def reference():
    return T.render(SHAPE, seed=3)


@pytest.fixture(scope="session")
def render():
    def _render(field, **kw):
        return T.render(SHAPE, field, seed=3, **kw)
    return _render


def pytest_collection_modifyitems(config, items):
    """Run the slow end-to-end tests first: under ``-n 2`` (pytest-xdist) they then overlap
    with the many short tests instead of forming the tail of the run."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)

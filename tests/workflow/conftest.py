"""Fixtures for the workflow tests (helpers live in wfhelpers.py)."""
import pytest
from wfhelpers import copy_repo


@pytest.fixture
def workspace(tmp_path):
    """A throw-away copy of the repository to run Snakemake in."""
    return copy_repo(tmp_path / "repo")

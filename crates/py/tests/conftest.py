"""Shared by the Python tests: `need` for the optional packages of the `test` extra."""

import os

import pytest


def need(module):
    """The module, or a skip — a failure where MCA_PY_REQUIRE_EXTRAS is set (.ci/run sets it:
    there every test runs)."""
    if os.environ.get("MCA_PY_REQUIRE_EXTRAS"):
        return __import__(module)
    return pytest.importorskip(module)

import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent


@pytest.fixture
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture
def small():
    """A quick valid transport scenario (6 robots, 2 s)."""
    import coop
    from coop.paper import berman

    return berman.scenario(2, duration_s=2.0)

import pytest
from synthetic_walk import Walker


@pytest.fixture
def walker():
    """The `Walker` class: a Controller fed with synthetic walking."""
    return Walker

import numpy as np
import pytest

import handeye as he


@pytest.fixture(scope="session")
def paper():
    return he.load_paper()


@pytest.fixture(scope="session")
def report(paper):
    return he.build_report(paper)


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)

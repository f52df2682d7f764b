import os

import pytest

# Keep BLAS single-threaded in tests: the kernels are single-core and the CI box has 2 cores.
os.environ.setdefault("OMP_NUM_THREADS", "1")


@pytest.fixture(scope="session")
def params():
    """The article's model (the defaults with its floating seat, no shoulder friction):
    the model most highfi tests were written against (its loose ring rattles, floats and
    slides at the calibrated G 40). Tests of the toolkit's default seat say so."""
    from highfi.replication.plan import article_params

    return article_params()


@pytest.fixture(scope="session")
def reference():
    """The shipped reference surrogate (loaded and integrity-checked once per session)."""
    from surrogate import load_reference

    return load_reference()

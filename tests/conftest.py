import os

import pytest

# Keep BLAS single-threaded in tests: the kernels are single-core and the CI box has 2 cores.
os.environ.setdefault("OMP_NUM_THREADS", "1")


@pytest.fixture(scope="session")
def params():
    from highfi import ModelParams

    return ModelParams()


@pytest.fixture(scope="session")
def reference():
    """The shipped reference surrogate (loaded and integrity-checked once per session)."""
    from surrogate import load_reference

    return load_reference()

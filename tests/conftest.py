import os
import shutil
import tempfile

os.environ.setdefault("MPLBACKEND", "Agg")

# A fresh numba cache for every run of the suite, shared by its xdist workers (they inherit
# the environment of the controlling process, which sets it before they start): no test can
# pass on machine code compiled from an older text of the sources.
_CACHE_MARK = "HIPEXO_TEST_NUMBA_CACHE_DIR"
_OWN_CACHE = _CACHE_MARK not in os.environ
if _OWN_CACHE:
    os.environ[_CACHE_MARK] = tempfile.mkdtemp(prefix="hipexo-numba-")
os.environ["NUMBA_CACHE_DIR"] = os.environ[_CACHE_MARK]


def pytest_unconfigure(config):
    if _OWN_CACHE and not hasattr(config, "workerinput"):
        shutil.rmtree(os.environ[_CACHE_MARK], ignore_errors=True)

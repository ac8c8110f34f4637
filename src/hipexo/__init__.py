"""hipexo: a hip exoskeleton study, end to end.

Temporal force-tracking control of a bilateral semi-rigid hip exoskeleton, its digital twin,
tuning, metabolic and biomechanical evaluation, and statistics.
"""

__version__ = "0.1.0"

# Before any submodule compiles: numba's cache keyed on the compiled sources' digest, so that
# compiled code can never be older than its sources (hipexo.control.jit_cache).
from hipexo.control import jit_cache as _jit_cache  # noqa: E402

_jit_cache.configure()

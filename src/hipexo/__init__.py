"""hipexo: a hip exoskeleton study, end to end.

Temporal force-tracking control of a bilateral semi-rigid hip exoskeleton, its digital twin,
tuning, metabolic and biomechanical evaluation, and statistics.
"""

__version__ = "0.1.0"

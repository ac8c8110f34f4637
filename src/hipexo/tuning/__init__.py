"""Tuning: the paper's series-spring and PID-gain sweeps, scored by torque-tracking metrics."""

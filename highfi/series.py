"""Reading a run's recorded series: the sample interval a spectrum is built on.

The kernel records every ``record_every(dt)``-th step (:func:`highfi.simulation.record_every`);
the interval between two samples is that stride times the step, an exact product of two
numbers the run was given. Read from the recorded times instead (``t[1] - t[0]``), it
carries the rounding of the time accumulation, which differs by CPU: a sweep's spectra then
came out on two frequency grids (19.999999999993875 and 20.000000000007756 Hz on an
AVX-512 machine, issue #35).
"""
from __future__ import annotations


def sample_interval_s(res) -> float:
    """Interval between two recorded samples of the run ``res`` (s): the record stride
    times the step, the same on every CPU."""
    from .simulation import record_every

    return float(record_every(res.dt_s) * res.dt_s)

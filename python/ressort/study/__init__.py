"""Runnable studies that reproduce the lecture's slides with the engine.

* :mod:`ressort.study.integrators`: §2, the integrators (free fall, convergence orders, energy behaviour,
  the stability threshold of explicit Euler, adaptive step doubling). ``run(out_dir)`` writes the figures
  and ``study.json``. Its problems are :mod:`ressort.study.problems`, its figures :mod:`ressort.study.plots`.
"""

from ressort.study.integrators import run

__all__ = ["run"]

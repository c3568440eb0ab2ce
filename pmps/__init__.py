"""pmps: a parallel MPS (Moving Particle Semi-implicit) solver for free-surface flow.

Run a case:  mpirun -n 2 python -m pmps cases/hydrostatic.yaml
"""
__version__ = "0.1.0"

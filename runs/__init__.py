"""Cases, simulation driver, analysis, sweeps, report and tools; the Python API (runs.api) and
the command line (`python -m runs`)."""
import os

# One OpenBLAS thread, set before numpy and scipy load theirs: the runs make only small BLAS
# calls, between which more threads spin on the core of the pool's other worker, and their
# default number (the machine's cores) changes round-off from one machine to the next
# (docs/speed.md). A value the caller set is kept.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

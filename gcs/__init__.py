"""The ground station: the ``gcs`` command, the MAVLink links and the fleet it flies."""

import os

# The station does no large linear algebra, and OpenBLAS's worker threads cost numpy's import
# ~40 ms to start (then spin on the other core). Set before any gcs module imports numpy;
# a value the user set wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

"""Studies: one base scenario along axes and seeds, run on any executor (this process, threads,
processes, a Dask cluster), into one table — :class:`Study`; from a file, :func:`load_study`
and ``python -m coop study``."""

from __future__ import annotations

from .file import load_study
from .spec import RunSpec, run_key
from .study import Row, Study

__all__ = ["Study", "Row", "RunSpec", "load_study", "run_key"]

"""pgk: the 6-PGK parallel robot's kinematics and dynamics, generated from its Lagrangian.

``pgk.Robot`` evaluates the checked model over numpy arrays (one state of shape (6,) or a
batch (N, 6)); ``pgk.simulate``, ``pgk.paper`` and ``pgk.study`` run what the ``pgk``
command runs, writing the same files, and return the rows as a polars DataFrame;
``pgk.study(..., client=...)`` runs a study's shards as Dask tasks. Units are SI (m, kg,
s, N, rad). See docs/python.md.
"""

from ._pgk import (
    BATCH_BLOCK,
    STATUS,
    CheckError,
    Error,
    FileError,
    InputError,
    ModelError,
    Robot,
    __version__,
)
from .runs import PgkWarning, paper, read_results, simulate, study, study_merge

__all__ = [
    "BATCH_BLOCK",
    "STATUS",
    "CheckError",
    "Error",
    "FileError",
    "InputError",
    "ModelError",
    "PgkWarning",
    "Robot",
    "__version__",
    "paper",
    "read_results",
    "simulate",
    "study",
    "study_merge",
]

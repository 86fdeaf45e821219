"""Type stubs of pgk's native module (pgk-py/src)."""

from collections.abc import Sequence
from os import PathLike
from typing import Any, Literal, final, overload

import numpy as np
import numpy.typing as npt

_Path = str | PathLike[str]
_Array = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike
_Errors = Literal["raise", "status"]

__all__ = [
    "Robot",
    "Error",
    "ModelError",
    "InputError",
    "FileError",
    "CheckError",
    "STATUS",
    "BATCH_BLOCK",
    "simulate",
    "paper",
    "study",
    "study_merge",
    "study_designs",
    "__version__",
]

__version__: str
STATUS: list[str]
BATCH_BLOCK: int

class Error(Exception): ...
class ModelError(Error): ...
class InputError(Error): ...
class FileError(Error): ...
class CheckError(Error): ...

@final
class Robot:
    @staticmethod
    def from_file(path: _Path, *, convention: Literal["rpy", "zxz"] = "rpy") -> Robot: ...
    @staticmethod
    def default(*, convention: Literal["rpy", "zxz"] = "rpy") -> Robot: ...
    @staticmethod
    def from_params(
        params: dict[str, Any], *, convention: Literal["rpy", "zxz"] = "rpy"
    ) -> Robot: ...
    @property
    def name(self) -> str: ...
    @property
    def convention(self) -> Literal["rpy", "zxz"]: ...
    @property
    def params(self) -> dict[str, Any]: ...
    def to_toml(self) -> str: ...
    @overload
    def q(
        self, x: _ArrayLike, *, out: _Array | None = None, errors: Literal["raise"] = "raise"
    ) -> _Array: ...
    @overload
    def q(
        self, x: _ArrayLike, *, out: _Array | None = None, errors: Literal["status"]
    ) -> tuple[_Array, Any]: ...
    def inverse_jacobian(
        self, x: _ArrayLike, *, out: _Array | None = None, errors: _Errors = "raise"
    ) -> Any: ...
    def mass_matrix(
        self, x: _ArrayLike, *, out: _Array | None = None, errors: _Errors = "raise"
    ) -> Any: ...
    def generalized_forces(
        self,
        x: _ArrayLike,
        xd: _ArrayLike | None = None,
        xdd: _ArrayLike | None = None,
        wrench: _ArrayLike | None = None,
        *,
        out: _Array | None = None,
        errors: _Errors = "raise",
    ) -> Any: ...
    def actuator_forces(
        self,
        x: _ArrayLike,
        xd: _ArrayLike | None = None,
        xdd: _ArrayLike | None = None,
        wrench: _ArrayLike | None = None,
        *,
        out: _Array | None = None,
        errors: _Errors = "raise",
    ) -> Any: ...
    def actuator_force_derivatives(
        self,
        x: _ArrayLike,
        xd: _ArrayLike | None = None,
        xdd: _ArrayLike | None = None,
        wrench: _ArrayLike | None = None,
        *,
        out: _Array | None = None,
        errors: _Errors = "raise",
    ) -> Any: ...
    def forward_dynamics(
        self,
        x: _ArrayLike,
        xd: _ArrayLike,
        tau: _ArrayLike,
        wrench: _ArrayLike | None = None,
        *,
        out: _Array | None = None,
        errors: _Errors = "raise",
    ) -> Any: ...
    def forward_dynamics_derivatives(
        self,
        x: _ArrayLike,
        xd: _ArrayLike,
        tau: _ArrayLike,
        wrench: _ArrayLike | None = None,
        *,
        out: _Array | None = None,
        errors: _Errors = "raise",
    ) -> Any: ...
    def time_actuator_forces_batch(
        self, x: _ArrayLike, xd: _ArrayLike, xdd: _ArrayLike, wrench: _ArrayLike
    ) -> float: ...
    def forward_kinematics(
        self,
        q: _ArrayLike,
        guess: _ArrayLike | None = None,
        *,
        out: _Array | None = None,
        errors: _Errors = "raise",
    ) -> Any: ...
    def stiffness_matrix(
        self, x: _ArrayLike, *, out: _Array | None = None, errors: _Errors = "raise"
    ) -> Any: ...
    def min_translational_stiffness(
        self, x: _ArrayLike, *, out: _Array | None = None, errors: _Errors = "raise"
    ) -> Any: ...
    def clearances(
        self, x: _ArrayLike, *, out: _Array | None = None, errors: _Errors = "raise"
    ) -> Any: ...

def simulate(
    out: _Path,
    *,
    robot: _Path | None = None,
    motion: _Path | None = None,
    trajectory: _Path | None = None,
    config: dict[str, Any] | None = None,
    force: bool = False,
    command: Sequence[str] | None = None,
) -> tuple[str, list[str], list[str], list[str]]: ...
def paper(
    out: _Path,
    *,
    robot: _Path | None = None,
    force: bool = False,
    command: Sequence[str] | None = None,
) -> tuple[str, list[str], list[str], list[str]]: ...
def study(
    path: _Path,
    out: _Path,
    *,
    shard: tuple[int, int] | None = None,
    force: bool = False,
    resume: bool = False,
    restart: bool = False,
    progress: bool = False,
    command: Sequence[str] | None = None,
) -> tuple[int, int, bool]: ...
def study_merge(
    path: _Path,
    shards: Sequence[_Path],
    out: _Path,
    *,
    force: bool = False,
    command: Sequence[str] | None = None,
) -> None: ...
def study_designs(path: _Path) -> int: ...

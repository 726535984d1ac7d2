# Type stub of the asmc package (python/asmc/__init__.py), for editors.
import os
from typing import Any, Callable, Mapping, Sequence, Union

import numpy as np
import numpy.typing as npt

PathOrDict = Union[str, os.PathLike[str], Mapping[str, Any]]
Sets = Union[Mapping[str, Any], Sequence[str], str, None]
Progress = Callable[[str, int, int], None] | None

__version__: str
LOG_COLUMNS: list[str]

class InputError(ValueError): ...

class Run:
    log: npt.NDArray[np.float64]
    columns: list[str]
    metrics: dict[str, Any]
    document: dict[str, Any]
    def __getitem__(self, column: str) -> npt.NDArray[np.float64]: ...
    @property
    def diverged(self) -> bool: ...
    def csv(self) -> str: ...
    def to_frame(self) -> Any: ...

class Evaluation:
    objective: npt.NDArray[np.float64]
    cost: npt.NDArray[np.float64]
    metrics: dict[str, npt.NDArray[Any]]
    members: list[str]
    spec: str

def simulate(scenario: PathOrDict = ..., gains: PathOrDict | None = ..., set: Sets = ...,
             conditions: str | None = ..., progress: Progress = ...) -> Run: ...
def evaluate(gain_sets: Sequence[PathOrDict] | npt.ArrayLike, scenario: PathOrDict | None = ...,
             config: PathOrDict | None = ..., ensemble: int | None = ..., seed: int = ..., threads: int = ...,
             variables: Sequence[str] | None = ..., controller: str | None = ..., set: Sets = ...,
             progress: Progress = ...) -> Evaluation: ...
def tune(scenario: PathOrDict | None = ..., config: PathOrDict | None = ..., gains: PathOrDict | None = ...,
         set: Sets = ..., progress: Progress = ..., **options: Any) -> dict[str, Any]: ...
def validate(gains: PathOrDict, seed: int, scenario: PathOrDict | None = ..., set: Sets = ...,
             conditions: str | None = ..., progress: Progress = ..., **options: Any) -> dict[str, Any]: ...
def stress(gains: PathOrDict, config: PathOrDict | None = ..., scenario: PathOrDict | None = ..., set: Sets = ...,
           progress: Progress = ..., **options: Any) -> dict[str, Any]: ...
def identify(logs: Any, config: PathOrDict | None = ..., scenario: PathOrDict | None = ..., set: Sets = ...,
             progress: Progress = ..., **options: Any) -> dict[str, Any]: ...
def export(gains: PathOrDict, out: str | os.PathLike[str], scenario: PathOrDict | None = ..., set: Sets = ...,
           conditions: str | None = ..., **options: Any) -> list[str]: ...
def scenarios() -> list[str]: ...

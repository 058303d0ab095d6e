"""Type stubs of ppctl: see docs/python.md."""

import os
from typing import Any, Dict, Iterator, List, Mapping, NamedTuple, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
METRICS: Tuple[str, ...]

Scenario = Union[str, os.PathLike[str], Mapping[str, Any]]
Overrides = Union[None, Mapping[str, Any], List[str], str]
FloatArray = npt.NDArray[np.float64]

class Problem(NamedTuple):
    key: str
    value: str
    message: str

class ScenarioError(ValueError):
    file: Optional[str]
    key: Optional[str]
    value: Optional[str]
    message: str
    problems: List[Problem]
    line: Optional[int]
    column: Optional[int]

class FunnelViolated(Exception):
    t: Optional[float]
    stage: Optional[int]
    error: Optional[float]
    lower: Optional[float]
    upper: Optional[float]
    run: Optional[Run]

class SimulationError(RuntimeError): ...

class Run:
    columns: List[str]
    metrics: Optional[Dict[str, Optional[float]]]
    outcome: str
    reason: Optional[str]
    funnel_left_at: Optional[float]
    ended_at: Optional[float]
    stage: Optional[int]
    provenance: Dict[str, Any]
    scenario: Dict[str, Any]
    ts: Optional[float]
    final_band: Tuple[float, float]
    steps: int
    origin: str
    def __getitem__(self, name: str) -> FloatArray: ...
    def __contains__(self, name: object) -> bool: ...
    def __len__(self) -> int: ...
    def __iter__(self) -> Iterator[str]: ...
    @property
    def n(self) -> int: ...
    @property
    def complete(self) -> bool: ...
    @property
    def kept(self) -> bool: ...
    @property
    def t(self) -> FloatArray: ...
    @property
    def x(self) -> FloatArray: ...
    @property
    def yd(self) -> FloatArray: ...
    @property
    def e(self) -> FloatArray: ...
    @property
    def lower(self) -> FloatArray: ...
    @property
    def upper(self) -> FloatArray: ...
    @property
    def mu(self) -> FloatArray: ...
    @property
    def u(self) -> FloatArray: ...
    @property
    def fbar(self) -> FloatArray: ...
    @property
    def fhat(self) -> Optional[FloatArray]: ...
    def to_dict(self) -> Dict[str, FloatArray]: ...
    def to_pandas(self) -> Any: ...
    def to_polars(self) -> Any: ...
    def plot(self, path: Optional[Union[str, os.PathLike[str]]] = ...) -> Any: ...

def run(
    scenario: Scenario,
    set: Overrides = ...,
    integrator: Optional[str] = ...,
    raise_on_violation: bool = ...,
) -> Run: ...
def check(scenario: Scenario, set: Overrides = ...) -> Dict[str, Any]: ...
def to_toml(scenario: Scenario, set: Overrides = ...) -> str: ...
def compare(
    scenario: Scenario,
    controllers: Optional[List[str]] = ...,
    set: Overrides = ...,
    out: Optional[Union[str, os.PathLike[str]]] = ...,
    plots: bool = ...,
    tune: Optional[int] = ...,
) -> Any: ...
def study(
    study: Union[str, os.PathLike[str]],
    threads: Optional[int] = ...,
    set: Overrides = ...,
    out: Optional[Union[str, os.PathLike[str]]] = ...,
    plots: bool = ...,
    client: Optional[Any] = ...,
    shards: Optional[int] = ...,
) -> Tuple[Any, Dict[str, Any]]: ...
def certify(
    file: Union[str, os.PathLike[str]],
    threads: Optional[int] = ...,
    set: Overrides = ...,
    out: Optional[Union[str, os.PathLike[str]]] = ...,
    plots: bool = ...,
    client: Optional[Any] = ...,
    shards: Optional[int] = ...,
) -> Tuple[Dict[str, Any], Any]: ...
def tune(
    file: Union[str, os.PathLike[str]],
    budget: Optional[int] = ...,
    threads: Optional[int] = ...,
    set: Overrides = ...,
    out: Optional[Union[str, os.PathLike[str]]] = ...,
    plots: bool = ...,
    seed: Optional[int] = ...,
) -> Tuple[Any, Dict[str, Any]]: ...
def falsify(
    file: Union[str, os.PathLike[str]],
    budget: Optional[int] = ...,
    threads: Optional[int] = ...,
    set: Overrides = ...,
    out: Optional[Union[str, os.PathLike[str]]] = ...,
    plots: bool = ...,
    seed: Optional[int] = ...,
) -> Tuple[Any, Dict[str, Any]]: ...
def reproduce(out: Union[str, os.PathLike[str]] = ...) -> str: ...

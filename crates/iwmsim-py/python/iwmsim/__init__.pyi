from typing import Any, Mapping, Optional, Sequence

import numpy as np

class ScenarioError(ValueError):
    field: str
    value: str
    allowed: str
    def __init__(self, message: str, field: str = ..., value: str = ..., allowed: str = ...) -> None: ...

class Result:
    summary: dict
    metrics: dict
    scenario: dict
    status: str
    stop_reason: str
    warnings: list
    timeseries: dict[str, np.ndarray]
    units: dict[str, str]
    def to_pandas(self) -> Any: ...
    def to_polars(self) -> Any: ...

class Simulation:
    scenario: dict
    units: dict[str, str]
    def __init__(self, scenario: Any = ..., *, preset: Optional[str] = ..., set: Optional[Mapping[str, Any]] = ...) -> None: ...
    def step(self) -> None: ...
    def advance_to(self, t: float) -> None: ...
    @property
    def time(self) -> float: ...
    @property
    def done(self) -> bool: ...
    @property
    def outputs(self) -> dict[str, float]: ...
    @property
    def inputs(self) -> dict[str, Optional[float]]: ...
    @inputs.setter
    def inputs(self, values: Mapping[str, Any]) -> None: ...
    def abs_settings(self) -> Optional[dict]: ...
    def finish(self) -> dict: ...

def run(scenario: Any = ..., *, preset: Optional[str] = ..., set: Optional[Mapping[str, Any]] = ..., timeseries: bool = ...) -> Result: ...
def sweep(
    base: Any = ...,
    *,
    preset: Optional[str] = ...,
    set: Optional[Mapping[str, Any]] = ...,
    grid: Mapping[str, Sequence[Any]],
    seeds: Sequence[int] = ...,
    jobs: Optional[int] = ...,
    out: Optional[str] = ...,
) -> Any: ...
def params() -> list[dict]: ...
def presets() -> dict[str, str]: ...
def paper(
    out: str = ...,
    *,
    seeds: Optional[int] = ...,
    speeds: Optional[Sequence[float]] = ...,
    quick: bool = ...,
    set: Optional[Mapping[str, Any]] = ...,
    jobs: Optional[int] = ...,
) -> dict: ...
def plot(run_dir: str, *, out: Optional[str] = ..., channels: Optional[Sequence[str]] = ...) -> list[str]: ...
def compare(*runs: str, out: str = ...) -> dict: ...
def srm_map(
    scenario: Any = ..., *, preset: Optional[str] = ..., set: Optional[Mapping[str, Any]] = ..., out: str = ..., speed_kmh: float = ..., dt: float = ...
) -> dict: ...
def stability(
    scenario: Any = ...,
    *,
    preset: Optional[str] = ...,
    set: Optional[Mapping[str, Any]] = ...,
    out: str = ...,
    from_kmh: float = ...,
    to_kmh: float = ...,
    step_kmh: float = ...,
) -> dict: ...

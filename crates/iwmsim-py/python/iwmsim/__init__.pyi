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
    def __init__(self, raw: dict) -> None: ...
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
    def input_vars(self) -> list[tuple[str, str, str]]: ...
    def energy(self) -> dict[str, dict[str, float]]: ...
    def abs_settings(self) -> Optional[dict]: ...
    def finish(self) -> dict: ...

def run(scenario: Any = ..., *, preset: Optional[str] = ..., set: Optional[Mapping[str, Any]] = ..., timeseries: bool = ...) -> Result: ...
def sweep(
    base: Any = ...,
    *,
    preset: Optional[str] = ...,
    set: Optional[Mapping[str, Any]] = ...,
    grid: Optional[Mapping[str, Sequence[Any]]] = ...,
    seeds: Any = ...,
    zip: Optional[Mapping[str, Sequence[Any]]] = ...,
    sample: Optional[Mapping[str, Any]] = ...,
    jobs: Optional[int] = ...,
    out: Optional[str] = ...,
) -> Any: ...
def params() -> list[dict]: ...
def presets() -> dict[str, str]: ...
def paper(
    out: Optional[str] = ...,
    *,
    scenario: Any = ...,
    preset: Optional[str] = ...,
    seeds: Optional[int] = ...,
    speeds: Optional[Sequence[float]] = ...,
    quick: bool = ...,
    extended: bool = ...,
    set: Optional[Mapping[str, Any]] = ...,
    jobs: Optional[int] = ...,
    force: bool = ...,
) -> dict: ...
def vehicle_study(
    out: Optional[str] = ...,
    *,
    scenario: Any = ...,
    preset: Optional[str] = ...,
    seeds: Optional[int] = ...,
    quick: bool = ...,
    eccentricity: Optional[float] = ...,
    set: Optional[Mapping[str, Any]] = ...,
    jobs: Optional[int] = ...,
    force: bool = ...,
) -> dict: ...
def plot(run_dir: str, *, out: Optional[str] = ..., channels: Optional[Sequence[str]] = ..., lead_in: bool = ...) -> list[str]: ...
def compare(*runs: str, out: str = ..., lead_in: bool = ...) -> dict: ...
def stats(results: str, *, by: Sequence[str] = ..., metrics: Sequence[str] = ..., out: Optional[str] = ...) -> list[str]: ...
def sensitivity(results: str, metric: str, *, resamples: int = ..., out: Optional[str] = ...) -> dict: ...
def modes(scenario: Any = ..., *, preset: Optional[str] = ..., set: Optional[Mapping[str, Any]] = ..., out: Optional[str] = ..., speed_kmh: Optional[float] = ..., force: bool = ...) -> dict: ...
def tire(file: str, *, out: Optional[str] = ..., force: bool = ...) -> dict: ...
def frf(
    scenario: Any = ..., *, preset: Optional[str] = ..., set: Optional[Mapping[str, Any]] = ..., out: Optional[str] = ..., speed_kmh: Optional[float] = ...,
    iso_class: Optional[str] = ..., uemf: bool = ..., from_hz: float = ..., to_hz: float = ..., points: int = ..., force: bool = ...,
) -> dict: ...
def optimize(problem: Any, *, out: Optional[str] = ..., jobs: Optional[int] = ..., force: bool = ...) -> dict: ...
def srm_map(
    scenario: Any = ..., *, preset: Optional[str] = ..., set: Optional[Mapping[str, Any]] = ..., out: Optional[str] = ..., speed_kmh: float = ..., dt: float = ..., force: bool = ...
) -> dict: ...
def stability(
    scenario: Any = ...,
    *,
    preset: Optional[str] = ...,
    set: Optional[Mapping[str, Any]] = ...,
    out: Optional[str] = ...,
    from_kmh: float = ...,
    to_kmh: float = ...,
    step_kmh: float = ...,
    mode: str = ...,
    force: bool = ...,
) -> dict: ...

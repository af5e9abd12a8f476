"""Sweeps on a Dask ``distributed`` cluster.

Every case runs on a worker through the same engine as the local sweep and is recorded in
``out/cases/<id>/summary.json`` exactly as the local sweep records it; the driver then reads
every record back and writes the same ``results.csv``. The workers must see ``out`` (a local
cluster does; on a real cluster give a shared folder), and have iwmsim installed.
"""

from __future__ import annotations

import tempfile
from typing import Any, Mapping, Optional, Sequence

from . import _call, _native, _read_table, _source, _sweep_spec

__all__ = ["sweep"]


def _run_case(spec: str, folder: str, index: int, source: dict) -> str:
    from iwmsim import _native as native  # imported on the worker

    return native.sweep_case(spec, folder, index, **source)


def sweep(
    client,
    base: Any = None,
    *,
    preset: Optional[str] = None,
    set: Optional[Mapping[str, Any]] = None,
    grid: Optional[Mapping[str, Sequence[Any]]] = None,
    seeds: Any = (1,),
    zip: Optional[Mapping[str, Sequence[Any]]] = None,
    sample: Optional[Mapping[str, Any]] = None,
    out: Optional[str] = None,
):
    """Like :func:`iwmsim.sweep` (the same designs: grid, zip, sample, seeds), with the cases
    spread over the workers of ``client`` (a ``distributed.Client``); returns the same table.
    With ``out`` it is resumable there."""
    spec = _sweep_spec(set, grid, seeds, zip, sample)
    source = _source(base, preset)
    n = _call(_native.sweep_size, spec)
    with tempfile.TemporaryDirectory() as tmp:
        folder = out or tmp
        futures = client.map(_run_case, [spec] * n, [folder] * n, list(range(n)), [source] * n, pure=False)
        client.gather(futures)
        # Every case is recorded: this reads them back and writes the table.
        return _read_table(_call(_native.sweep, spec, folder, **source))

"""The table formats read back by the tools a user reads them with: a run's time series as
Parquet (pandas, polars, pyarrow) and as MATLAB .mat (scipy.io.loadmat) equal its CSV exactly,
units included; a sweep's results table too."""

import json
import os
import subprocess

import numpy as np
import pandas as pd
import polars as pl
import pyarrow.parquet as pq
import scipy.io

BIN = os.environ.get("IWMSIM_BIN", "iwmsim")


def cli(*args, cwd):
    done = subprocess.run([BIN, *args], cwd=cwd, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done


def runs(tmp_path):
    for f in ["csv", "parquet", "mat"]:
        cli("run", "--set", "manoeuvre.speed_kmh=30", "--set", "manoeuvre.lead_in_s=0.3", "--format", f, "--out", f, "-q", cwd=tmp_path)
    return pd.read_csv(tmp_path / "csv" / "timeseries.csv")


def test_parquet_time_series_reads_in_pandas_polars_and_pyarrow(tmp_path):
    csv = runs(tmp_path)
    path = tmp_path / "parquet" / "timeseries.parquet"
    assert not (tmp_path / "parquet" / "timeseries.csv").exists()
    df = pd.read_parquet(path)
    assert list(df.columns) == list(csv.columns)
    assert np.array_equal(df.to_numpy(), csv.to_numpy())
    assert pl.read_parquet(path).shape == csv.shape
    table = pq.read_table(path)
    units = json.loads(table.schema.metadata[b"iwmsim.units"])
    assert units["v [m/s]"] == "m/s" and units["sma [m/s^2]"] == "m/s^2"


def test_mat_time_series_reads_in_scipy_with_its_units(tmp_path):
    csv = runs(tmp_path)
    m = scipy.io.loadmat(tmp_path / "mat" / "timeseries.mat", squeeze_me=True)
    ts, units = m["timeseries"], m["timeseries_units"]
    for header in csv.columns:
        name, unit = header.split(" [")
        assert np.array_equal(ts[name].item(), csv[header].to_numpy()), name
        assert units[name].item() == unit.rstrip("]"), name


def test_a_sweep_table_as_parquet_and_mat(tmp_path):
    (tmp_path / "s.toml").write_text('seeds = [1, 2]\ntimeseries = false\n[set]\n"manoeuvre.lead_in_s" = 0.1\n[grid]\n"manoeuvre.speed_kmh" = [20.0, 30.0]\n')
    cli("sweep", "s.toml", "--out", "sw", "--format", "parquet", "-q", cwd=tmp_path)
    cli("sweep", "s.toml", "--out", "sw", "--format", "mat", "-q", cwd=tmp_path)
    csv = pd.read_csv(tmp_path / "sw" / "results.csv", keep_default_na=False)
    df = pd.read_parquet(tmp_path / "sw" / "results.parquet")
    assert list(df.columns) == list(csv.columns) and len(df) == 4
    for c in csv.columns:
        if not pd.api.types.is_numeric_dtype(df[c]):
            assert list(df[c]) == [str(x) for x in csv[c]], c
        else:
            assert np.allclose(df[c].to_numpy(float), pd.to_numeric(csv[c], errors="coerce").to_numpy(float), equal_nan=True, rtol=0, atol=0), c
    m = scipy.io.loadmat(tmp_path / "sw" / "results.mat", squeeze_me=True)
    assert sorted(m["results"]["braking_distance_m"].item()) == sorted(csv["braking_distance_m"])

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


def test_stats_match_a_direct_computation_on_the_results_table(tmp_path):
    (tmp_path / "s.toml").write_text('seeds = 3\ntimeseries = false\n[set]\n"manoeuvre.lead_in_s" = 0.1\n[grid]\n"manoeuvre.speed_kmh" = [20.0, 30.0]\n')
    cli("sweep", "s.toml", "--out", "sw", "-q", cwd=tmp_path)
    cli("stats", "sw/results.csv", "--by", "manoeuvre.speed_kmh", "--metric", "braking_distance_m,sma_rms_m_s2", "--out", "st", cwd=tmp_path)
    got = pd.read_csv(tmp_path / "st" / "stats.csv")
    res = pd.read_csv(tmp_path / "sw" / "results.csv")
    assert len(got) == 4
    for _, row in got.iterrows():
        x = res[res["manoeuvre.speed_kmh"] == row["manoeuvre.speed_kmh"]][row["metric"]].to_numpy()
        assert row["count"] == len(x) == 3 and row["failed"] == 0
        assert np.isclose(row["mean"], x.mean(), rtol=1e-14) and np.isclose(row["std"], x.std(ddof=1), rtol=1e-12)
        assert np.allclose([row["q05"], row["q50"], row["q95"]], np.quantile(x, [0.05, 0.5, 0.95]), rtol=1e-14)
        assert row["min"] == x.min() and row["max"] == x.max()
    assert (tmp_path / "st" / "ecdf_braking_distance_m.png").is_file()


def test_a_sampled_sweep_stats_and_sensitivity_from_python(tmp_path):
    import iwmsim

    fast = {"manoeuvre.lead_in_s": 0.05, "manoeuvre.speed_kmh": 15.0}
    sample = {"n": 16, "method": "saltelli", "motor.eccentricity.static_x": "uniform(0, 0.4)", "quarter_car.m_b": "uniform(300, 360)"}
    table = iwmsim.sweep(set=fast, sample=sample, out=str(tmp_path / "sw"))
    assert len(table) == 16 * 4 and list(table["saltelli"][:2]) == ["A", "B"]
    s = iwmsim.sensitivity(str(tmp_path / "sw" / "results.csv"), "braking_distance_m", resamples=100)
    assert s["kind"] == "sobol" and set(s["indices"]) == {"motor.eccentricity.static_x", "quarter_car.m_b"}
    for name, x in s["indices"].items():
        lo, hi = x["s1_ci"]
        assert (x["implausible"] is not None) == (hi < 0 or lo > 1 or x["st_ci"][1] < 0 or x["st_ci"][0] > 1), name
    files = iwmsim.stats(str(tmp_path / "sw" / "results.csv"), metrics=["braking_distance_m"])
    got = pd.read_csv([f for f in files if f.endswith("stats.csv")][0])
    assert got["count"][0] == 64 and np.isclose(got["mean"][0], table["braking_distance_m"].mean(), rtol=1e-14)
    # seeds = N and zip through Python.
    t = iwmsim.sweep(set={"manoeuvre.lead_in_s": 0.05}, zip={"manoeuvre.speed_kmh": [15.0, 20.0], "quarter_car.m_b": [300.0, 340.0]}, seeds=2)
    assert len(t) == 4 and sorted(t["seed"].tolist()) == [1, 1, 2, 2]

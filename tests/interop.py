"""Read stride outputs with pyarrow, polars and DuckDB (the interop test that .ci/run runs).

Usage: python3 tests/interop.py SHIPPED_DIR MC_DIR
  SHIPPED_DIR  output folder of a shipped study (row counts, column types, provenance)
  MC_DIR       output folder of tests/data/mc-crowd.yaml (summary == statistics of runs)
Exit code 0 when every check passes; prints one line per check.
"""
import json
import math
import sys

import duckdb
import polars as pl
import pyarrow.parquet as pq

failures = 0


def check(what, ok, detail=""):
    global failures
    print(("ok   " if ok else "FAIL ") + what + (f"  ({detail})" if detail else ""))
    failures += 0 if ok else 1


def shipped(d):
    manifest = json.load(open(f"{d}/manifest.json"))
    runs_pa = pq.read_table(f"{d}/runs")
    runs_pl = pl.read_parquet(f"{d}/runs/")
    n_duck = duckdb.sql(f"select count(*) from read_parquet('{d}/runs/*.parquet')").fetchall()[0][0]
    check("pyarrow row count = manifest runs", runs_pa.num_rows == manifest["runs"], f"{runs_pa.num_rows}")
    check("polars row count = manifest runs", runs_pl.height == manifest["runs"])
    check("duckdb row count = manifest runs", n_duck == manifest["runs"])
    schema = runs_pa.schema
    for col, ty in [("run_id", "string"), ("scenario", "string"), ("sample", "uint32"), ("seed", "uint64"), ("status", "string")]:
        check(f"column {col} is {ty}", str(schema.field(col).type) == ty, str(schema.field(col).type))
    a_cols = [c for c in schema.names if c.startswith("a_max_")]
    check("a_max_* columns are float64", a_cols and all(str(schema.field(c).type) == "double" for c in a_cols), ",".join(a_cols))
    check("polars sees a_max as Float64", all(runs_pl.schema[c] == pl.Float64 for c in a_cols))
    part = sorted(__import__("glob").glob(f"{d}/runs/*.parquet"))[0]
    kv = {k.decode(): v.decode() for k, v in (pq.read_metadata(part).metadata or {}).items()}
    check("pyarrow footer has stride.study_sha256", kv.get("stride.study_sha256") == manifest["study_sha256"])
    check("pyarrow footer has stride.version", kv.get("stride.version") == manifest["stride_version"])
    duck_kv = {
        (k.decode() if isinstance(k, bytes) else k): (v.decode() if isinstance(v, bytes) else v)
        for k, v in duckdb.sql(f"select key, value from parquet_kv_metadata('{part}')").fetchall()
    }
    check("duckdb parquet_kv_metadata has the provenance", duck_kv.get("stride.seed") == str(manifest["seed"]))
    peds = pl.read_parquet(f"{d}/pedestrians/")
    check("pedestrians join runs on run_id", peds.join(runs_pl, on="run_id").height == peds.height, f"{peds.height}")


def close(a, b):
    if a is None or b is None:
        return a is None and b is None
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)


def mc(d):
    runs = pl.read_parquet(f"{d}/runs/")
    summary = pl.read_parquet(f"{d}/summary.parquet")
    keys = ["scenario", "structures.bridge.modes.0.damping", "scenarios.walk.pedestrians.0.count"]
    for metric in ["a_max_mid", "a_rms_mid", "a_rms_1s_max_mid"]:
        ours = summary.filter(pl.col("metric") == metric).sort(keys)
        theirs = duckdb.sql(
            f"""select "{keys[0]}", "{keys[1]}", "{keys[2]}", count({metric}) n, avg({metric}) mean,
                   stddev_samp({metric}) std, min({metric}) mn, quantile_cont({metric}, 0.05) p05,
                   quantile_cont({metric}, 0.5) p50, quantile_cont({metric}, 0.95) p95, max({metric}) mx,
                   avg(case when {metric} > 1.0 then 1.0 else 0.0 end) p1
                from runs group by all order by all"""
        ).pl()
        check(f"{metric}: one summary row per group", ours.height == theirs.height == 4, f"{ours.height} vs {theirs.height}")
        ok = True
        for a, b in zip(ours.iter_rows(named=True), theirs.iter_rows(named=True)):
            for x, y in [("count", "n"), ("mean", "mean"), ("std", "std"), ("min", "mn"), ("p05", "p05"), ("p50", "p50"), ("p95", "p95"), ("max", "mx")]:
                ok &= close(float(a[x]), float(b[y]))
            if metric == "a_max_mid":
                ok &= close(a["p_exceed_1_0"], b["p1"])
        check(f"{metric}: summary = DuckDB statistics of runs", ok)
        pol = runs.group_by(keys).agg(pl.col(metric).mean().alias("mean"), pl.col(metric).quantile(0.95, interpolation="linear").alias("p95")).sort(keys)
        check(
            f"{metric}: summary = polars statistics of runs",
            all(close(a["mean"], b["mean"]) and close(a["p95"], b["p95"]) for a, b in zip(ours.iter_rows(named=True), pol.iter_rows(named=True))),
        )


def mc_pedestrians(d):
    """Pedestrian metrics are summarised as `pedestrians.<column>`, pooled over the group."""
    runs = pl.read_parquet(f"{d}/runs/")
    peds = pl.read_parquet(f"{d}/pedestrians/")
    summary = pl.read_parquet(f"{d}/summary.parquet")
    keys = ["scenario", "structures.bridge.modes.0.damping", "scenarios.walk.pedestrians.0.count"]
    for column in ["fs", "body_a_max"]:
        ours = summary.filter(pl.col("metric") == f"pedestrians.{column}").sort(keys)
        theirs = duckdb.sql(
            f"""select r."{keys[0]}", r."{keys[1]}", r."{keys[2]}", count(p.{column}) n,
                   avg(p.{column}) mean, stddev_samp(p.{column}) std, quantile_cont(p.{column}, 0.95) p95
                from runs r join peds p using (run_id) group by all order by all"""
        ).pl()
        ok = ours.height == theirs.height == 4
        for a, b in zip(ours.iter_rows(named=True), theirs.iter_rows(named=True)):
            for x, y in [("count", "n"), ("mean", "mean"), ("std", "std"), ("p95", "p95")]:
                ok &= close(float(a[x]), float(b[y]))
        check(f"pedestrians.{column}: summary = DuckDB statistics of the pedestrians table", ok)


shipped(sys.argv[1])
mc(sys.argv[2])
mc_pedestrians(sys.argv[2])
print(f"{failures} failed")
sys.exit(1 if failures else 0)

"""Runs the README's one-liners that read results with polars, pandas and DuckDB, exactly as
the README prints them, and checks what they return against the summary.

    python3 tests/read_results.py README.md

Run it in a folder holding results/speed-dispersion (from `slosh run
studies/speed_dispersion.toml`); `.ci/run` does. Exits non-zero on any mismatch.
"""

import sys


def readme_lines(path):
    """The code lines of the README's ```python block that imports polars."""
    text = open(path, encoding="utf-8").read()
    for block in text.split("```python")[1:]:
        code = block.split("```")[0]
        if "import polars" in code:
            return [l for l in code.strip().splitlines() if l and not l.startswith("#")]
    sys.exit(f"{path}: no ```python block importing polars")


def main():
    lines = readme_lines(sys.argv[1])
    imports, queries = lines[0], lines[1:]
    assert len(queries) == 3, f"expected three one-liners, found {queries}"
    scope = {}
    exec(imports, scope)
    by_polars, by_pandas, by_duckdb = (eval(q, scope) for q in queries)
    pl = scope["pl"]

    summary = pl.read_parquet("results/speed-dispersion/summary.parquet").sort("cell")
    covs = summary["maneuver.speed_cov"].to_list()

    # polars: one 99th percentile per cell, between the cell's p95 and its max.
    assert by_polars["maneuver.speed_cov"].to_list() == covs, by_polars
    for q99, p95, top in zip(
        by_polars["lltr_max"], summary["lltr_max_p95"], summary["lltr_max_max"]
    ):
        assert p95 - 1e-12 <= q99 <= top + 1e-12, (q99, p95, top)

    # pandas: exactly the summary's cells whose mean passes 0.12.
    want = summary.filter(pl.col("lltr_max_mean") > 0.12)["maneuver.speed_cov"].to_list()
    assert by_pandas["maneuver.speed_cov"].tolist() == want, by_pandas
    assert list(by_pandas.columns) == ["maneuver.speed_cov", "lltr_max_mean", "p_wheel_lift"]

    # DuckDB: every run counted, and the worst run of each cell is the summary's max.
    assert by_duckdb["cov"].tolist() == covs, by_duckdb
    assert by_duckdb["runs"].tolist() == (summary["n"] + summary["n_failed"]).to_list()
    assert by_duckdb["worst"].tolist() == summary["lltr_max_max"].to_list(), by_duckdb

    print(f"read_results: the README's polars, pandas and DuckDB one-liners agree with the summary "
          f"({len(covs)} cells)")


if __name__ == "__main__":
    main()

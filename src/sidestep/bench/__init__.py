"""Methods compared on scenario suites (`sidestep bench`).

`tasks` turns suites, files and built-in names into (scenario, method) tasks; `run` plans them on
a local process pool or a Dask cluster and keeps every finished run in ``runs.jsonl`` (so an
interrupted benchmark resumes); `report` and `figures` write the tables and figures.
"""

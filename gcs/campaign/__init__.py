"""SITL regression campaigns (`gcs campaign`): scenarios × variations flown by `gcs fly` child
processes, locally in parallel or on a Dask cluster, judged against expectations and compared
with a baseline (▶ runs.jsonl, junit.xml)."""

"""Running a campaign's runs on a Dask distributed cluster (the optional ``cluster`` extra).

``tcp://HOST:PORT``: an existing scheduler (`dask scheduler` and one `dask worker` per machine,
each with this project installed and DIR on a shared filesystem); ``local:N``: a LocalCluster
of N single-threaded worker processes started for the campaign and closed after it. Each task
calls the same ``run_one`` as the local pool does, so a run's record does not depend on where it
flew; one task per worker at a time, since each run is a whole flight."""

from __future__ import annotations

from gcs.campaign.run_one import run_one
from gcs.campaign.runner import Progress, in_order, record_of
from gcs.campaign.variations import Run


class ClusterError(ValueError):
    """A --cluster address that names no cluster we can start or reach."""


def parse_address(address: str) -> tuple[str, int | str]:
    """("local", N) or ("remote", address)."""
    if address.startswith("local:"):
        n = address.removeprefix("local:")
        if not n.isdigit() or int(n) < 1:
            raise ClusterError(f"--cluster {address}: local:N needs a number of workers N >= 1")
        return "local", int(n)
    if "://" not in address:
        raise ClusterError(
            f"--cluster {address}: give a scheduler address tcp://HOST:PORT or local:N"
        )
    return "remote", address


def run_cluster(runs: list[Run], out_dir: str, address: str, progress: Progress) -> list[dict]:
    """Every run flown as one Dask task; the records in the runs' order."""
    kind, where = parse_address(address)
    try:
        from distributed import Client, LocalCluster, as_completed
    except ModuleNotFoundError:
        raise ClusterError(
            "--cluster needs Dask distributed: pip install 'uxas-gcs[cluster]'"
        ) from None
    cluster = None
    if kind == "local":
        cluster = LocalCluster(
            n_workers=where,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        )
    try:
        try:
            client = Client(cluster if cluster is not None else where, timeout=30)
        except OSError as exc:
            raise ClusterError(f"--cluster {address}: cannot reach the scheduler: {exc}") from None
        with client:
            futures = {client.submit(run_one, run, out_dir, pure=False): run for run in runs}
            finished = (record_of(f, futures[f], out_dir) for f in as_completed(futures))
            return in_order(runs, finished, progress)
    finally:
        if cluster is not None:
            cluster.close()

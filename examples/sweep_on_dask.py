"""A large flapsim sweep on a Dask cluster: one task per run (the recipe of python/README.md).

Each task takes the base scene (a `flapsim.Scene` pickles as its TOML text) and one run's
edits, runs it in the worker through `flapsim.sweep` with one thread, and returns the row
`runs.jsonl` would hold. Dask schedules, retries and spreads the tasks; flapsim does no
scheduling of its own here. On one machine, `flapsim.sweep(scene, edits, jobs=N)` is simpler.

    python examples/sweep_on_dask.py            # a local cluster of two workers
    python examples/sweep_on_dask.py tcp://scheduler:8786
"""

import sys

import flapsim


def one_run(scene, edits, run_id):
    """One run on a worker: the row of `runs.jsonl`, numbered `run_id`."""
    row = flapsim.sweep(scene, [edits], jobs=1).rows[0]
    row["run"] = run_id
    return row


def sweep_on_dask(client, scene, edits):
    """Runs every dict of `edits` as its own task on `client` (a `dask.distributed.Client`);
    returns the rows in run order."""
    futures = [client.submit(one_run, scene, e, i, pure=False) for i, e in enumerate(edits)]
    return client.gather(futures)


def main(address=None):
    from dask.distributed import Client, LocalCluster

    scene = flapsim.Scene.load("scenes/butterfly_senda.toml").with_edits({"run.cycles": 1.0})
    edits = [{"kinematics.theta_t.constant_deg": a} for a in (10.0, 20.0, 31.0, 40.0)]
    if address is None:
        with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
            rows = sweep_on_dask(client, scene, edits)
    else:
        with Client(address) as client:
            rows = sweep_on_dask(client, scene, edits)
    for r in rows:
        print(r["run"], r["parameters"], r["figures"].get("lift_mean"))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)

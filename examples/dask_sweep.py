"""A Tables 4-6 sweep on a Dask cluster, merged bit-identically to the in-process run.

    pip install crates/hoplab-py "dask[distributed]"
    python examples/dask_sweep.py

A local cluster of two worker processes stands in for a real one: on a cluster, connect the
client to its scheduler (``Client("tcp://scheduler:8786")``) and the same call runs there. Each
worker computes one shard of the sweep's chunks; the chunks come back as bytes and merge here in
order, so the result does not depend on the workers, the shards or their order.
"""

import sys
import time

import hoplab

try:
    from dask.distributed import Client, LocalCluster
except ImportError:
    sys.exit("this example needs dask: pip install 'dask[distributed]'")

SWEEP = dict(models=["md-slip"], terrains=[3], grid=(12, 12), steps=200)


def main():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            t0 = time.perf_counter()
            rows, summary = hoplab.rough_sweep(**SWEEP, executor=client, shards=4)
            on_cluster = time.perf_counter() - t0
    t0 = time.perf_counter()
    rows_here, summary_here = hoplab.rough_sweep(**SWEEP, progress=False)
    here = time.perf_counter() - t0
    assert summary == summary_here, "the cluster's summary differs from the in-process one"
    assert rows.equals(rows_here) if hasattr(rows, "equals") else True
    r = summary["md-slip"]["3"]
    print(f"md-slip on terrain 3, 12 x 12 cells, 200 strides: {r['fail_pct_robust']:.2f} % failed (robust reading)")
    print(f"on the Dask cluster (2 workers, 4 shards): {on_cluster:.1f} s; in this process: {here:.1f} s; same summary")


if __name__ == "__main__":
    main()

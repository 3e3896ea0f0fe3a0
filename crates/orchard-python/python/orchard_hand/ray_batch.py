"""A batch spread over Ray: ``python -m orchard_hand.ray_batch``.

The grid (object x gesture x pose) is split into ``--shards`` shards (shard ``i/n`` holds the
cells whose index is ``i`` modulo ``n``); each shard is one Ray task that calls
:func:`orchard_hand.batch_rows`; the driver merges the rows in cell order and writes them with
the same writer as the single-process batch (``.csv``, ``.jsonl`` or ``.parquet`` by extension). The merged
file equals the single-process batch row for row (up to the per-row ``elapsed_s`` timing).

Runs unchanged on a laptop (``ray.init()``, local) and on a cluster (``--address auto`` or
``--address ray://HEAD:10001``): every node needs the ``orchard_hand`` package installed.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from typing import Any, Dict, List, Optional


def _shard_rows(objects: Optional[str], gestures: List[str], poses: int, seed: int, shard: str,
                threads: Optional[int]) -> List[Dict[str, Any]]:
    if threads:
        os.environ.setdefault("RAYON_NUM_THREADS", str(threads))
    import orchard_hand

    return orchard_hand.batch_rows(objects=objects, gestures=gestures, poses=poses, seed=seed,
                                   shard=shard)


def run(
    out: str,
    objects: Optional[str] = None,
    gestures: Any = "all",
    poses: int = 1,
    seed: int = 0,
    shards: int = 2,
    address: Optional[str] = None,
    num_cpus: Optional[int] = None,
    cpus_per_task: int = 1,
) -> Dict[str, Any]:
    """Runs the batch as ``shards`` Ray tasks and writes the merged rows to ``out``.
    Returns a summary (rows, shards, elapsed_s, rate_per_s)."""
    import ray

    import orchard_hand
    from orchard_hand import _native

    if shards < 1:
        raise orchard_hand.InputError("shards: need at least 1")
    gesture_list = orchard_hand._gesture_list(gestures)
    objects_abs = None if objects is None else os.path.abspath(objects)
    started_here = not ray.is_initialized()
    if started_here:
        if address:
            ray.init(address=address)
        else:
            ray.init(num_cpus=num_cpus, include_dashboard=False)
    start = time.perf_counter()
    task = ray.remote(num_cpus=cpus_per_task)(_shard_rows)
    futures = [
        task.remote(objects_abs, gesture_list, poses, seed, f"{i}/{shards}", cpus_per_task)
        for i in range(shards)
    ]
    rows = [r for part in ray.get(futures) for r in part]
    rows.sort(key=lambda r: r["cell"])
    elapsed = time.perf_counter() - start
    if started_here:
        ray.shutdown()
    _native.write_batch_json(os.fspath(out), json.dumps(rows))
    return {
        "out": os.fspath(out),
        "rows": len(rows),
        "shards": shards,
        "elapsed_s": elapsed,
        "rate_per_s": len(rows) / elapsed if elapsed > 0 else 0.0,
    }


def main(argv: Optional[List[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python -m orchard_hand.ray_batch", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--objects", help="object file (default: the built-in objects)")
    p.add_argument("--gestures", default="all", help="all, or a comma-separated list")
    p.add_argument("--poses", type=int, default=1, help="poses per object and gesture")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--shards", type=int, default=2, help="number of Ray tasks")
    p.add_argument("--address", help="Ray cluster address (default: a local Ray)")
    p.add_argument("--num-cpus", type=int, help="CPUs of the local Ray")
    p.add_argument("--cpus-per-task", type=int, default=1,
                   help="CPUs (and rayon threads) per shard task")
    p.add_argument("--out", required=True, help="output file (.csv, .jsonl or .parquet)")
    a = p.parse_args(argv)
    import orchard_hand

    try:
        summary = run(a.out, a.objects, a.gestures, a.poses, a.seed, a.shards, a.address,
                      a.num_cpus, a.cpus_per_task)
    except orchard_hand.InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())

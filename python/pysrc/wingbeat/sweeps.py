"""Parameter sweeps: a sweep file's cases, locally on all cores or on a
Dask cluster, as one pandas DataFrame.

The sweep file is the one ``wingbeat sweep`` reads (TOML, ``version = 1``;
the guide's sweep page is its reference). Each case's row depends only on
its point, so the cases can run in any grouping, on any machine, any
number of times: the table is the same.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any, Dict, List, Optional, Sequence

from . import _wingbeat

__all__ = ["sweep", "plan", "run_batch"]


def plan(path: "os.PathLike[str] | str") -> Dict[str, Any]:
    """Reads and checks a sweep file, building every case's scenario (a
    value out of a field's range is refused here, naming the case).

    Returns ``text``, ``source``, ``dir`` (absolute), ``cases`` (how many),
    ``fingerprint`` and ``record`` (what ``sweep.json`` holds, as a dict).
    """
    p = _wingbeat.sweep_plan(os.fspath(path))
    p["record"] = json.loads(p["record"])
    return p


def run_batch(text: str, source: str, dir: str, fingerprint: str, ids: Sequence[int]) -> List[Any]:
    """Runs the cases ``ids`` of a planned sweep (the task each Dask worker
    runs; the engine releases the GIL and uses the worker's cores). Returns
    the table's columns as ``[(name, kind, values)]``."""
    return _wingbeat.sweep_batch(text, source, dir, fingerprint, [int(i) for i in ids])


def _frame(parts: List[List[Any]]):
    import pandas as pd

    frames = []
    for part in parts:
        data = {}
        for name, kind, values in part:
            if kind == "float":
                data[name] = pd.array([math.nan if v is None else v for v in values], dtype="float64")
            elif kind == "int":
                data[name] = pd.array(values, dtype="int64")
            else:
                data[name] = pd.array(values, dtype=object)
        frames.append(pd.DataFrame(data))
    df = pd.concat(frames, ignore_index=True) if len(frames) > 1 else frames[0]
    return df.sort_values("case_id", kind="stable").reset_index(drop=True)


def sweep(
    path: "os.PathLike[str] | str",
    client: Optional[Any] = None,
    *,
    batch_size: Optional[int] = None,
    retries: int = 3,
):
    """Runs a sweep file; returns its results table as a pandas DataFrame
    (the columns of ``results.csv``: one per axis, named by its field, then
    ``lift_ratio``, ``impulse_one_wing_y_n_s``, ``mean_force_one_wing_y_n``,
    ``mean_power_w``, the four ``share_*``, ``status`` and ``case_id``;
    missing values are NaN, rows in ``case_id`` order).

    client: None runs every case here, on all cores. A
        ``dask.distributed.Client`` splits the cases into batches, one task
        each (``batch_size`` cases; by default about four batches per
        worker thread), run by the workers with Dask's retries: a batch
        whose worker dies is run again elsewhere, and since a batch's rows
        depend only on its cases, the table is the same. Workers must have
        wingbeat installed and, for a base scenario file, reach it at the
        same absolute path.
    """
    p = plan(path)
    ids = list(range(p["cases"]))
    args = (p["text"], p["source"], p["dir"], p["fingerprint"])
    if client is None:
        return _frame([run_batch(*args, ids)])
    if batch_size is None:
        threads = sum(client.nthreads().values()) or 1
        batch_size = max(1, math.ceil(len(ids) / (4 * threads)))
    if batch_size < 1:
        raise ValueError(f"batch_size must be at least 1, got {batch_size}")
    batches = [ids[i : i + batch_size] for i in range(0, len(ids), batch_size)]
    n = len(batches)
    futures = client.map(
        run_batch,
        [args[0]] * n,
        [args[1]] * n,
        [args[2]] * n,
        [args[3]] * n,
        batches,
        key=[f"wingbeat-sweep-{p['fingerprint'][:16]}-{b[0]}-{b[-1]}" for b in batches],
        retries=retries,
        pure=False,
    )
    return _frame(client.gather(futures))

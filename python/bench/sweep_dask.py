"""Times a sweep file run here (client=None) and on a local Dask cluster
of one and of two worker processes, and checks that the three tables are
equal.

    python python/bench/sweep_dask.py [SWEEP.toml] [--repeat N]

Each worker has one thread, and the engine in each is kept to one core
(RAYON_NUM_THREADS=1, set before the workers start), so that one worker
uses one core and the speed-up from one worker to two is Dask's. The
default sweep is 4,000 cases of the built-in blackbird's coarse marker
mesh (a Latin hypercube over four inputs).
"""

import argparse
import os
import pathlib
import tempfile
import time

SWEEP = """version = 1
base = "blackbird"
case = "coarse_markers"
plan = "latin-hypercube"
samples = 4000
seed = 1

[[axis]]
field = "flight.velocity_m_s[0]"
distribution = { kind = "uniform", low = 3.0, high = 7.0 }

[[axis]]
field = "bird.mass_kg"
distribution = { kind = "uniform", low = 0.035, high = 0.055 }

[[axis]]
field = "bird.feathers[*].length_m"
scale = true
distribution = { kind = "uniform", low = 0.9, high = 1.1 }

[[axis]]
field = "model.thesis_a"
distribution = { kind = "uniform", low = 1.4, high = 1.8 }
"""


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("sweep", nargs="?")
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args()
    path = a.sweep
    if path is None:
        path = pathlib.Path(tempfile.mkdtemp()) / "bench.toml"
        path.write_text(SWEEP)
    os.environ["RAYON_NUM_THREADS"] = "1"
    import pandas as pd
    from dask.distributed import Client, LocalCluster

    import wingbeat

    def best(f):
        times, out = [], None
        for _ in range(a.repeat):
            t = time.perf_counter()
            out = f()
            times.append(time.perf_counter() - t)
        return min(times), out

    n = wingbeat.sweeps.plan(path)["cases"]
    t_local, local = best(lambda: wingbeat.sweep(path))
    print(f"{n} cases, best of {a.repeat}")
    print(f"here, one core (RAYON_NUM_THREADS=1): {t_local:7.2f} s  {n / t_local:8.0f} cases/s")
    times = {}
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as client:
            wingbeat.sweep(path, client=client)  # workers import wingbeat once
            t, df = best(lambda: wingbeat.sweep(path, client=client))
            pd.testing.assert_frame_equal(df, local, check_exact=True)
            times[workers] = t
            print(f"Dask, {workers} worker(s):               {t:7.2f} s  {n / t:8.0f} cases/s")
    print(f"speed-up from one worker to two: {times[1] / times[2]:.2f}; the tables are equal")


if __name__ == "__main__":
    main()

"""Sweeps from Python: locally, against the command line's files, and on
a Dask cluster, also when a worker dies in the middle."""

import os
import pathlib
import signal
import subprocess
import threading
import time

import pandas as pd
import pytest
from dask.distributed import Client, LocalCluster

import wingbeat

from test_wingbeat import cli

# 40 cases of the feathered wing: long enough that a worker can be killed
# while it works.
SLOW = """version = 1
base = "blackbird"
case = "fine_rigid"

[[axis]]
field = "flight.velocity_m_s[0]"
range = { start = 3.0, stop = 7.0, num = 5 }

[[axis]]
field = "wingbeat.period_s"
range = { start = 0.07, stop = 0.1, num = 8 }
"""

FAST = """version = 1
base = "hover"
plan = "latin-hypercube"
samples = 30
seed = 11

[[axis]]
field = "motion.frequency_hz"
distribution = { kind = "uniform", low = 80.0, high = 160.0 }

[[axis]]
field = "wing.length_m"
scale = true
distribution = { kind = "log-uniform", low = 0.5, high = 2.0 }

[[axis]]
field = "flight.velocity_m_s[0]"
distribution = { kind = "log-uniform", low = 1e-3, high = 1e300 }
"""


def spec(tmp_path, text, name="sweep.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_the_local_table_is_the_command_lines_parquet_and_csv(tmp_path):
    p = spec(tmp_path, FAST)
    df = wingbeat.sweep(p)
    out = tmp_path / "out"
    subprocess.run([cli(), "sweep", str(p), "--quiet", "--out", str(out)], check=True)
    parquet = pd.read_parquet(out / "results.parquet")
    assert list(parquet.columns) == list(df.columns)
    pd.testing.assert_frame_equal(parquet, df, check_dtype=False, check_exact=True)
    csv = pd.read_csv(out / "results.csv", keep_default_na=False, na_values=[""])
    pd.testing.assert_frame_equal(csv, df, check_dtype=False, check_exact=True)
    # The huge speeds overflow: those cases carry their error, the others ran.
    failed = df["status"] != "ok"
    assert failed.any() and (~failed).any()
    assert df.loc[failed, "status"].str.startswith("error: ").all()
    assert df.loc[failed, "impulse_one_wing_y_n_s"].isna().all()
    assert df.loc[~failed, "impulse_one_wing_y_n_s"].notna().all()
    assert list(df["case_id"]) == list(range(30))
    assert (df["lift_ratio"].isna() == failed).all()


def test_a_bad_sweep_file_names_the_line_and_field(tmp_path):
    p = spec(tmp_path, FAST.replace("wing.length_m", "wing.lenght_m"))
    with pytest.raises(ValueError, match=r"line 11: axis `wing.lenght_m`.*did you mean `wing.length_m`"):
        wingbeat.sweep(p)
    p = spec(tmp_path, SLOW.replace("start = 0.07", "start = -0.07"))
    with pytest.raises(ValueError, match=r"case 0 \(.*wingbeat.period_s = -0.07\): wingbeat.period_s"):
        wingbeat.sweep(p)


def test_dask_gives_the_local_table_even_when_a_worker_dies(tmp_path):
    p = spec(tmp_path, SLOW)
    local = wingbeat.sweep(p)
    assert (local["status"] == "ok").all()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as client:
        pd.testing.assert_frame_equal(wingbeat.sweep(p, client=client), local, check_exact=True)
        pids = client.run(os.getpid)
        victim = sorted(pids)[0]
        killed = []

        def kill_when_busy():
            deadline = time.time() + 120
            while time.time() < deadline:
                if client.processing().get(victim):
                    time.sleep(0.2)
                    os.kill(pids[victim], signal.SIGKILL)
                    killed.append(victim)
                    return
                time.sleep(0.01)

        t = threading.Thread(target=kill_when_busy)
        t.start()
        df = wingbeat.sweep(p, client=client, batch_size=3)
        t.join()
        assert killed, "the worker was never seen working"
        assert pids[victim] not in client.run(os.getpid).values(), "the killed worker is gone"
    pd.testing.assert_frame_equal(df, local, check_exact=True)


def test_a_trial_with_marker_noise_replicates(tmp_path):
    pigeon = pathlib.Path(__file__).resolve().parents[2] / "examples" / "pigeon" / "pigeon_M15Deg_43424-43636.csv"
    p = spec(
        tmp_path,
        f"""version = 1
replicates = {{ count = 4, noise_mm = 1.0, seed = 3 }}

[base.markers]
file = "{pigeon}"
preset = "pigeon"

[base.markers.flight]
mass = 0.45
flight_velocity = [6.0, 0.0, 0.0]

[[axis]]
field = "flight.mass"
values = [0.45, 0.9]
""",
    )
    df = wingbeat.sweep(p)
    assert list(df["replicate"]) == [0, 1, 2, 3] * 2
    assert (df["status"] == "ok").all()
    light, heavy = df.iloc[:4], df.iloc[4:]
    # The same noise for each mass: the same forces, half the lift ratio.
    assert list(light["impulse_one_wing_y_n_s"]) == list(heavy["impulse_one_wing_y_n_s"])
    assert ((heavy["lift_ratio"].values - light["lift_ratio"].values / 2).__abs__() < 1e-15).all()
    assert light["impulse_one_wing_y_n_s"].nunique() == 4, "each replicate has noise of its own"
    record = wingbeat.sweeps.plan(p)["record"]
    assert record["replicates"] == {"count": 4, "noise_mm": 1.0, "seed": 3}

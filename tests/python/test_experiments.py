"""plan / simulate / sweep against the fmpc command's own files, config errors, the GIL."""

import os
import subprocess
import sys
import threading
import time

import numpy as np
import pandas as pd
import pytest
import yaml

import footstep_mpc as fm

from conftest import read_json, run_fmpc

# Measured times and the config's own path differ between two runs; everything else must not.
def without_times(plan):
    plan = dict(plan)
    plan["solver"] = {k: v for k, v in plan["solver"].items() if k != "solve_time_s"}
    plan.pop("config", None)
    return plan


def test_import_from_the_build_tree(tmp_path):
    # `python3 -c "import footstep_mpc"` from another folder, with only the build tree's
    # python/ on the path.
    build_python = os.path.abspath(os.environ["PYTHONPATH"].split(os.pathsep)[0])
    env = dict(os.environ, PYTHONPATH=build_python)
    r = subprocess.run([sys.executable, "-c", "import footstep_mpc; print(footstep_mpc.__file__)"],
                       capture_output=True, text=True, cwd=tmp_path, env=env)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == os.path.join(build_python, "footstep_mpc", "__init__.py")
    for name in ["solve_qp", "solve_file", "plan", "simulate", "sweep"]:
        assert getattr(fm, name).__doc__, name


def test_plan_matches_fmpc_plan(fmpc, source_dir, tmp_path):
    config = os.path.join(source_dir, "data", "mpc", "plan_1.yaml")
    run_fmpc(fmpc, "plan", config, "--out", str(tmp_path / "cli"), "--no-plot")
    reference = read_json(tmp_path / "cli" / "plan.json")
    r = fm.plan(config)
    assert r.status == "optimal"
    document, timeseries = r
    assert document is r.plan and timeseries is r.timeseries
    assert without_times(r.plan) == without_times(reference)
    ts = r.timeseries
    assert isinstance(ts, pd.DataFrame)
    np.testing.assert_array_equal(ts["t"], reference["dcm"]["t"])
    np.testing.assert_array_equal(ts["dcm_x"], reference["dcm"]["x"])
    np.testing.assert_array_equal(ts["com_y"], reference["com"]["y"])
    # The same config as a dict (relative paths from base_dir) gives the same plan.
    with open(config) as f:
        as_dict = yaml.safe_load(f)
    d = fm.plan(as_dict, base_dir=os.path.dirname(config))
    assert without_times(d.plan) == without_times(reference)


def test_simulate_matches_fmpc_sim_on_a_reduced_order_run(fmpc, source_dir, tmp_path):
    config = os.path.join(source_dir, "data", "sims", "atlas_icp_walk.yaml")
    run_fmpc(fmpc, "sim", config, "--out", str(tmp_path / "cli"), "--no-plot")
    summary = read_json(tmp_path / "cli" / "summary.json")
    r = fm.simulate(config, out=tmp_path / "py")
    assert r.summary == summary
    assert r.summary["fell"] is False
    reference = pd.read_csv(tmp_path / "cli" / "timeseries.csv", float_precision="round_trip")
    assert list(r.timeseries.columns) == list(reference.columns)
    for c in reference.columns:
        np.testing.assert_array_equal(r.timeseries[c].to_numpy(), reference[c].to_numpy(), err_msg=c)
        assert r.timeseries[c].dtype.kind == reference[c].dtype.kind, c
    # The files are those fmpc sim writes.
    with open(tmp_path / "cli" / "timeseries.csv", "rb") as a, open(tmp_path / "py" / "timeseries.csv", "rb") as b:
        assert a.read() == b.read()
    assert r.timings is not None


def test_bad_config_raises_with_file_line_and_key(tmp_path, source_dir):
    bad = tmp_path / "bad_plan.yaml"
    bad.write_text("robot: escher\nplan: {generator: straight, steps: 4, step_length: 0.2,\n"
                   "  step_width: 0.25, swing_time: 1.125, transfer_time: 0.375,\n"
                   "  final_transfer_time: 0.375}\nmpc: {weights: \"table_2_1:1\"}\nspeed: 3\n")
    with pytest.raises(fm.ConfigError, match=r"bad_plan\.yaml:6: speed"):
        fm.plan(str(bad))
    sim = tmp_path / "bad_sim.yaml"
    with open(os.path.join(source_dir, "data", "sims", "atlas_icp_walk.yaml")) as f:
        cfg = yaml.safe_load(f)
    cfg["controller"]["type"] = "nonsense"
    with pytest.raises(fm.ConfigError, match=r"<config dict>:\d+: controller\.type"):
        fm.simulate(cfg, base_dir=os.path.join(source_dir, "data", "sims"))
    with pytest.raises(ValueError):
        fm.plan(str(tmp_path / "missing.yaml"))
    assert issubclass(fm.ConfigError, ValueError)
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".footstep_mpc_")]


SPEC = {
    "name": "pytest_capturability",
    "kind": "capturability",
    "base": {"com_height": 0.95, "max_steps": 3, "foot_radius": 0.05, "icp_offset": 0.3},
    "parameters": {"min_step_time": {"from": 0.3, "to": 0.9, "count": 4},
                   "max_step_length": [0.4, 0.6]},
    "seeds": [1, 2],
}


def test_sweep_matches_fmpc_sweep_and_its_shards(fmpc, tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump(SPEC))
    run_fmpc(fmpc, "sweep", str(spec), "--out", str(tmp_path / "cli"), "--jobs", "1", "--progress", "lines")
    reference = pd.read_csv(tmp_path / "cli" / "results.csv", float_precision="round_trip")
    r = fm.sweep(str(spec), tmp_path / "py", jobs=2)
    assert isinstance(r, pd.DataFrame) and len(r) == 16
    pd.testing.assert_frame_equal(r, reference)
    assert r.attrs["manifest"]["cases"] == 16 and r.attrs["manifest"]["spec"]["name"] == "pytest_capturability"
    with open(tmp_path / "cli" / "results.csv", "rb") as a, open(tmp_path / "py" / "results.csv", "rb") as b:
        assert a.read() == b.read()
    # Two shards, one by K/N and one as task 2 of a Slurm array, merged, give the same table.
    fm.sweep(str(spec), tmp_path / "s1", shard=(1, 2))
    env = {"SLURM_ARRAY_TASK_ID": "2", "SLURM_ARRAY_TASK_COUNT": "2", "SLURM_ARRAY_TASK_MIN": "1",
           "SLURM_ARRAY_TASK_MAX": "2"}
    old = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    try:
        s2 = fm.sweep(str(spec), tmp_path / "s2", shard="slurm")
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k)
            else:
                os.environ[k] = v
    assert s2.attrs["manifest"]["shard"] == {"index": 2, "count": 2}
    run_fmpc(fmpc, "sweep", "merge", "--out", str(tmp_path / "merged"), str(tmp_path / "s1"), str(tmp_path / "s2"))
    with open(tmp_path / "cli" / "results.csv", "rb") as a, open(tmp_path / "merged" / "results.csv", "rb") as b:
        assert a.read() == b.read()
    # resume on a complete folder computes nothing and returns the same table.
    again = fm.sweep(str(spec), tmp_path / "py", resume=True)
    assert "0 cases computed" in again.attrs["log"]
    pd.testing.assert_frame_equal(again, r)


def test_sweep_shard_slurm_without_the_array_variables_is_an_error(tmp_path):
    for k in ["SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT"]:
        assert k not in os.environ
    with pytest.raises(ValueError, match=r"SLURM_ARRAY_TASK_ID"):
        fm.sweep(dict(SPEC), tmp_path / "x", shard="slurm", base_dir=tmp_path)


def test_the_gil_is_released_while_a_simulation_runs(source_dir):
    # While a background simulation runs (a fraction of a second of C++), this thread keeps
    # running Python and stamps the time after each small chunk of work. If the C++ call held
    # the GIL, no stamp could fall inside it: the largest gap between stamps would span the
    # whole C++ part, most of the run. With the GIL released the gaps are scheduler slices.
    # The test compares against the run's own length, so a loaded machine slows both sides.
    config = os.path.join(source_dir, "data", "sims", "atlas_icp_walk.yaml")
    started = threading.Event()
    done = []

    def background():
        started.set()
        done.append(fm.simulate(config))

    t = threading.Thread(target=background)
    t0 = time.perf_counter()
    t.start()
    started.wait()
    stamps = [time.perf_counter()]
    while t.is_alive():
        total = 0
        for i in range(1000):
            total += i
        stamps.append(time.perf_counter())
    t.join()
    run = time.perf_counter() - t0
    largest_gap = max(b - a for a, b in zip(stamps, stamps[1:])) if len(stamps) > 1 else run
    assert done and len(stamps) > 2
    assert largest_gap < 0.5 * run, (
        f"the simulation held the GIL: no Python ran for {largest_gap:.3f} s of a {run:.3f} s run"
    )


@pytest.mark.parametrize("env, shard", [
    ({"SLURM_ARRAY_TASK_ID": "0", "SLURM_ARRAY_TASK_COUNT": "2", "SLURM_ARRAY_TASK_MIN": "0",
      "SLURM_ARRAY_TASK_MAX": "1"}, (1, 2)),           # --array=0-1: task 0 is shard 1/2
    ({"SLURM_ARRAY_TASK_ID": "3", "SLURM_ARRAY_TASK_COUNT": "3"}, (3, 3)),  # MIN/MAX absent
])
def test_fmpc_sweep_shard_slurm_maps_the_array_task_to_its_shard(fmpc, tmp_path, env, shard):
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump(SPEC))
    r = subprocess.run([fmpc, "sweep", str(spec), "--out", str(tmp_path / "o"), "--shard", "slurm",
                        "--jobs", "1", "--progress", "lines"], capture_output=True, text=True,
                       env=dict(os.environ, **env))
    assert r.returncode == 0, r.stderr
    m = read_json(tmp_path / "o" / "manifest.json")
    assert (m["shard"]["index"], m["shard"]["count"]) == shard


def test_fmpc_sweep_shard_slurm_refuses_a_stepped_array(fmpc, tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump(SPEC))
    env = dict(os.environ, SLURM_ARRAY_TASK_ID="3", SLURM_ARRAY_TASK_COUNT="2",
               SLURM_ARRAY_TASK_MIN="1", SLURM_ARRAY_TASK_MAX="3")  # --array=1-3:2
    r = subprocess.run([fmpc, "sweep", str(spec), "--out", str(tmp_path / "o"), "--shard", "slurm"],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 2
    assert "without steps or gaps" in r.stderr

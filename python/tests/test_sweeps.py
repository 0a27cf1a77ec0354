"""Sweeps and regions of attraction from Python: the command line's files, progress, Ctrl-C."""

import os
import signal
import threading

import numpy as np
import pytest

import twip
from conftest import EXAMPLES


def test_sweep_equals_the_cli(cli, tmp_path):
    p = cli("sweep", EXAMPLES / "sweep_robustness.toml", "--runs", "24", "-o", tmp_path / "cli",
            "-q")
    assert p.returncode == 0, p.stderr
    calls = []
    s = twip.sweep(EXAMPLES / "sweep_robustness.toml", tmp_path / "py", runs=24,
                   progress=lambda done, total, elapsed: calls.append((done, total)))
    assert ((tmp_path / "py" / "runs.csv").read_bytes() ==
            (tmp_path / "cli" / "runs.csv").read_bytes())
    assert s.summary["runs"]["finished"] == 24
    runs = s.runs
    assert len(runs["index"]) == 24 and np.all(runs["index"] == np.arange(24))
    assert all(total == 24 and 0 <= done <= 24 for done, total in calls)


def test_roa_equals_the_cli(cli, tmp_path):
    args = ["--gamma-max", "0.8", "--rate-max", "2", "--n", "5"]
    p = cli("roa", EXAMPLES / "balance_lqr.toml", *args, "--set", "simulation.duration=2",
            "-o", tmp_path / "cli", "-q")
    assert p.returncode == 0, p.stderr
    m = twip.roa(EXAMPLES / "balance_lqr.toml", set={"simulation.duration": 2}, gamma_max=0.8,
                 rate_max=2.0, n=5, progress=False)
    m.save(tmp_path / "py")
    assert (tmp_path / "py" / "roa.csv").read_bytes() == (tmp_path / "cli" / "roa.csv").read_bytes()
    assert m.recovered.shape == (5, 5) and m.recovered[2, 2]  # upright at rest recovers
    np.testing.assert_array_equal(m.gamma, np.linspace(-0.8, 0.8, 5))


def test_ctrl_c_stops_a_sweep_and_keeps_the_finished_runs(tmp_path):
    """SIGINT while the sweep runs (its own threads, the GIL released): KeyboardInterrupt, and
    runs.csv holds the runs finished so far, in index order."""
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        twip.sweep(EXAMPLES / "sweep_robustness.toml", tmp_path, runs=200000, progress=False)
    timer.cancel()
    rows = (tmp_path / "runs.csv").read_text().splitlines()
    assert 1 < len(rows) < 200001
    idx = [int(r.split(",")[0]) for r in rows[1:]]
    assert idx == list(range(len(idx)))


def test_a_failing_progress_callback_stops_the_sweep(tmp_path):
    def bad(done, total, elapsed):
        raise RuntimeError("from the callback")

    with pytest.raises(RuntimeError, match="from the callback"):
        twip.sweep(EXAMPLES / "sweep_robustness.toml", tmp_path, runs=100000, progress=bad)


def test_bad_sweep_file_is_a_scenario_error(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text("[sweep]\nscenario = 'nope.toml'\nmode = 'grid'\n")
    with pytest.raises(twip.ScenarioError):
        twip.sweep(f, tmp_path / "out", progress=False)


def test_ctrl_c_stops_a_roa_with_the_finished_cells():
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt) as e:
        twip.roa(EXAMPLES / "balance_lqr.toml", n=301, progress=False)
    timer.cancel()
    m = e.value.partial
    assert m.interrupted and m.recovered.shape == (301, 301)
    assert 0 < m.runs < 301 * 301
    assert 0 < m.run.sum() < 301 * 301 and not m.recovered[~m.run].any()
    assert m.summary["largest_recoverable_pitch_at_zero_rate"] is None

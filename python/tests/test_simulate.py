"""Runs from Python equal the command line's, bit for bit, and write the same run folders."""

import json

import numpy as np
import pytest

import twip
from conftest import EXAMPLES, read_csv

# Open loop, voltage driven, every controller, sensors and estimators, disturbances, series input.
SCENARIOS = [
    "ghaffari2015_table6.toml",
    "appendix_a_voltage_step.toml",
    "balance_lqr.toml",
    "balance_dlqr.toml",
    "balance_place.toml",
    "balance_pid.toml",
    "balance_pid_voltage.toml",
    "balance_lqr_voltage.toml",
    "balance_smc.toml",
    "disturbances.toml",
    "nxtway_gs.toml",
    "path_waypoints.toml",
    "torque_series.toml",
]


def without_wall_time(j):
    if isinstance(j, dict):
        return {k: without_wall_time(v) for k, v in j.items() if "wall_time" not in k}
    if isinstance(j, list):
        return [without_wall_time(v) for v in j]
    return j


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_column_equals_the_cli(name, cli, tmp_path):
    out = tmp_path / "cli"
    p = cli("simulate", EXAMPLES / name, "-o", out, "-q")
    assert p.returncode == 0, p.stderr
    header, rows = read_csv(out / "timeseries.csv")
    r = twip.simulate(EXAMPLES / name)
    assert [f"{c}[{r.units[c]}]" if r.units[c] else c for c in r.columns] == header
    data = np.array(rows)
    for j, c in enumerate(r.columns):
        np.testing.assert_array_equal(r[c], data[:, j], err_msg=c)
    # The same run folder: identical CSV and scenario, the same summary but for the wall time.
    r.save(tmp_path / "py")
    assert (tmp_path / "py" / "timeseries.csv").read_bytes() == (out / "timeseries.csv").read_bytes()
    assert (tmp_path / "py" / "scenario.toml").read_text() == (out / "scenario.toml").read_text()
    a = json.loads((out / "summary.json").read_text())
    assert without_wall_time(r.summary) == without_wall_time(a)


def test_overrides_equal_cli_set(cli, tmp_path):
    sets = {"initial.gamma": 0.3, "model.variant": "conventional", "simulation.duration": 2}
    p = cli("simulate", EXAMPLES / "balance_lqr.toml", "-o", tmp_path, "-q",
            "--set", "initial.gamma=0.3", "--set", "model.variant=conventional",
            "--set", "simulation.duration=2")
    assert p.returncode == 0, p.stderr
    r = twip.simulate(EXAMPLES / "balance_lqr.toml", set=sets)
    _, rows = read_csv(tmp_path / "timeseries.csv")
    data = np.array(rows)
    for j, c in enumerate(r.columns):
        np.testing.assert_array_equal(r[c], data[:, j], err_msg=c)


def test_default_is_table6_and_dict_and_text_agree():
    a = twip.simulate()
    sc = twip.Scenario.load(EXAMPLES / "ghaffari2015_table6.toml")
    b = twip.simulate(twip.Scenario.from_toml(sc.to_toml()))
    c = twip.simulate(sc.to_dict())
    for r in (b, c):
        np.testing.assert_array_equal(a.states, r.states)


def test_scenario_round_trip_with_the_cli(cli, tmp_path):
    """The CLI's scenario.toml reads back into the same scenario, and to_toml writes it."""
    assert cli("simulate", EXAMPLES / "disturbances.toml", "-o", tmp_path, "-q").returncode == 0
    sc = twip.Scenario.load(EXAMPLES / "disturbances.toml")
    assert sc.to_toml() == (tmp_path / "scenario.toml").read_text()
    again = twip.Scenario.load(tmp_path / "scenario.toml")
    body = lambda text: text.split("\n", 1)[1]  # the first line names the source
    assert body(again.to_toml()) == body(sc.to_toml())


def test_compare_equals_cli(cli, tmp_path):
    p = cli("compare", EXAMPLES / "ghaffari2015_table6.toml", "-o", tmp_path / "cli", "-q")
    assert p.returncode == 0, p.stderr
    c = twip.compare(EXAMPLES / "ghaffari2015_table6.toml")
    assert c.summary == json.loads((tmp_path / "cli" / "comparison.json").read_text())
    c.save(tmp_path / "py")
    for v in ("modified", "conventional"):
        assert ((tmp_path / "py" / v / "timeseries.csv").read_bytes() ==
                (tmp_path / "cli" / v / "timeseries.csv").read_bytes())
    assert ((tmp_path / "py" / "comparison.json").read_bytes() ==
            (tmp_path / "cli" / "comparison.json").read_bytes())


def test_report_is_written(tmp_path):
    r = twip.simulate(set={"simulation.duration": 1})
    out = r.report(tmp_path / "r.html")
    html = out.read_text()
    assert html.lstrip().lower().startswith("<!doctype html>")
    assert "gamma" in html


def test_pandas():
    r = twip.simulate(set={"simulation.duration": 0.5})
    df = r.to_pandas()
    assert list(df.columns) == r.columns
    np.testing.assert_array_equal(df["gamma"].to_numpy(), r["gamma"])
    assert df.attrs["units"]["gamma"] == "rad"


def test_unknown_signal_suggests():
    r = twip.simulate(set={"simulation.duration": 0.1})
    with pytest.raises(KeyError, match="did you mean 'gamma'"):
        r["gamm"]


def test_energy_is_conserved_without_friction():
    """The Table 6 run is unforced with b_axle = 0: its mechanical energy is constant; the
    recorded drift is the integrator's, far below 1e-8 at DOPRI5's rtol 1e-10."""
    r = twip.simulate()
    e = r["E_total"]
    assert r.summary["energy"]["max_relative_drift"] < 1e-8
    assert np.max(np.abs(e - e[0])) <= 1e-8 * abs(e[0])

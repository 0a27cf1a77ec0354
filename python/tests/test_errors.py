"""Bad input raises clean exceptions with the command line's messages; the interpreter survives
every bad call (property-based, hypothesis)."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import twip
from conftest import EXAMPLES

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def test_scenario_errors_match_the_cli(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text((EXAMPLES / "balance_lqr.toml").read_text().replace(
        "rate = 200", "rat = 200"))
    p = cli("simulate", bad, "-o", tmp_path / "out")
    assert p.returncode == 2
    with pytest.raises(twip.ScenarioError) as e:
        twip.Scenario.load(bad)
    assert p.stderr.strip() == f"twip: error: {e.value}"
    assert e.value.file == str(bad) and e.value.line > 0 and e.value.key.startswith("controller.")
    with pytest.raises(twip.ScenarioError) as e2:
        twip.Scenario.load(EXAMPLES / "balance_lqr.toml", set={"initial.gama": 0.1})
    assert "did you mean 'gamma'" in str(e2.value)
    assert e2.value.file == "--set"


def test_work_beyond_the_limit_is_refused_by_key():
    """A 1e12 Hz controller would never end: refused when the scenario is read, naming the
    override, the key and the ticks it needs."""
    with pytest.raises(twip.ScenarioError) as e:
        twip.Scenario.load(EXAMPLES / "balance_lqr.toml", set={"controller.rate": 1e12})
    assert e.value.key == "controller.rate" and "1e+13 controller ticks" in str(e.value)


def test_missing_file_and_directory():
    with pytest.raises(twip.ScenarioError, match="cannot read"):
        twip.Scenario.load("/nonexistent/x.toml")
    with pytest.raises(twip.ScenarioError, match="directory"):
        twip.Scenario.load(EXAMPLES)


toml_text = st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=200)


@FAST
@given(toml_text)
def test_any_text_is_a_scenario_or_a_scenario_error(text):
    try:
        twip.Scenario.from_toml(text)
    except twip.ScenarioError as e:
        assert str(e)


numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6))
keys = st.sampled_from(["initial.gamma", "robot.m_ch", "robot.r_w", "simulation.duration",
                        "simulation.output_step", "controller.rate", "controller.q",
                        "sensors.gyro_noise", "robot.I_zz", "model.variant", "nope.key"])


@FAST
@given(keys, st.one_of(numbers, st.text(max_size=8), st.lists(numbers, max_size=7), st.booleans()))
def test_any_override_is_honoured_or_refused(key, value):
    try:
        sc = twip.Scenario.load(EXAMPLES / "balance_lqr.toml", set={key: value})
    except (twip.ScenarioError, TypeError) as e:
        assert str(e)
        return
    assert sc.closed_loop


@FAST
@given(st.lists(st.integers(0, 12), min_size=0, max_size=3),
       st.sampled_from([np.float64, np.float32, np.int32, np.complex128, np.bool_, object]))
def test_any_array_shape_and_dtype(shape, dtype):
    p = twip.preset("ghaffari2015")
    try:
        x = np.zeros(shape, dtype=dtype)
    except (TypeError, ValueError):
        return
    ok_shape = tuple(shape) in {(9,)} or (len(shape) == 2 and shape[1] == 9)
    ok_dtype = dtype in (np.float64, np.float32, np.int32, np.bool_)
    if ok_shape and ok_dtype:
        assert twip.time_derivatives(p, x).shape == x.shape
        return
    with pytest.raises((ValueError, TypeError)):
        twip.time_derivatives(p, x)


@FAST
@given(st.dictionaries(st.sampled_from([f[0] for f in twip.Params.fields()]), numbers,
                       max_size=4))
def test_any_parameters_are_valid_or_named(changes):
    p = twip.preset("ghaffari2015")
    try:
        q = p.replace(**{k: float(v) for k, v in changes.items()})
    except twip.SpecError as e:
        assert e.errors and all(f in twip.Params().to_dict() for f, _ in e.errors)
        return
    assert all(math.isfinite(v) for v in q.to_dict().values())


def test_the_interpreter_survives_bad_calls():
    for call in (lambda: twip.simulate(12), lambda: twip.Scenario.from_toml(b"x"),
                 lambda: twip.linearize(3.0), lambda: twip.VectorEnv(EXAMPLES / "balance_lqr.toml", 0),
                 lambda: twip.rk4(twip.Params(), np.zeros(9)), lambda: twip.preset("nope")):
        with pytest.raises((TypeError, ValueError)):
            call()
    assert twip.simulate(set={"simulation.duration": 0.1}).ok

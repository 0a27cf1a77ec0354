"""Linear analysis against closed forms and the command line."""

import json
import math

import numpy as np
import pytest

import twip


def test_upright_pitch_pole_is_the_closed_form():
    """Torque inputs at rest, b_axle = 0, J_rotor = 0: u' and gamma'' obey
    [m_u, mh; mh, j_g] [u'; gamma''] = [0; m_ch g h gamma], so the pitch poles are
    +-sqrt(m_u m_ch g h / (m_u j_g - (m_ch h)^2)), m_u = m_ch + 2 m_w + 2 I1w / r_w^2,
    j_g = I_yy + m_ch h^2."""
    p = twip.preset("ghaffari2015")
    assert p.b_axle == 0 and p.J_rotor == 0
    sys = twip.linearize(p, input="torque")
    m_u = p.m_ch + 2 * p.m_w + 2 * p.I1w / p.r_w ** 2
    j_g = p.I_yy + p.m_ch * p.h ** 2
    mh = p.m_ch * p.h
    lam = math.sqrt(m_u * mh * p.g / (m_u * j_g - mh ** 2))
    poles = sys.poles()
    real = sorted(z.real for z in poles if abs(z) > 1e-9)
    assert real[0] == pytest.approx(-lam, rel=1e-12)
    assert real[-1] == pytest.approx(lam, rel=1e-12)


def test_matrices_equal_the_cli(cli):
    j = json.loads(cli("linearize", "--preset", "appendix-a", "--json").stdout)
    sys = twip.linearize("appendix-a")
    for name in "ABCD":
        np.testing.assert_array_equal(getattr(sys, name), np.array(j[name]), err_msg=name)
    assert sys.input_names == ["V1", "V2"]
    assert sys.operating_point["x"].shape == (sys.states,)


def test_transfer_function_text_equals_the_cli(cli):
    text = cli("tf", "--preset", "appendix-a", "--inputs", "V1", "--outputs", "gamma").stdout
    tf = twip.linearize("appendix-a").tf("V1", "gamma")
    assert str(tf) in text


def test_double_integrator_lqr_is_analytic():
    """x'' = u, Q = I, R = 1: K = [1, sqrt(3)], poles roots of s^2 + sqrt(3) s + 1."""
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    r = twip.lqr(A, B, np.eye(2), np.eye(1))
    np.testing.assert_allclose(r.K, [[1.0, math.sqrt(3.0)]], rtol=1e-12)
    assert r.residual < 1e-12
    expect = np.roots([1, math.sqrt(3), 1])
    np.testing.assert_allclose(sorted(r.closed_loop_poles, key=lambda z: z.imag),
                               sorted(expect, key=lambda z: z.imag), rtol=1e-12)


def test_dlqr_and_place_and_discretize():
    """On the pitch/speed block (gamma, u, gamma_dot) driven by both wheels together."""
    sys = twip.linearize(input="torque")
    i = [3, 6, 8]
    A = sys.A[np.ix_(i, i)]
    B = sys.B[i, :1] + sys.B[i, 1:]
    Ad, Bd = twip.discretize(A, B, dt=0.01)
    # Ad = exp(A dt): its eigenvalues are exp(poles dt).
    ev = np.sort_complex(np.array(twip.eigenvalues(Ad)))
    np.testing.assert_allclose(ev, np.sort_complex(np.exp(np.linalg.eigvals(A) * 0.01)),
                               atol=1e-12)
    r = twip.dlqr(Ad, Bd, np.diag([10.0, 1.0, 0.1]), np.eye(1))
    assert max(abs(z) for z in r.closed_loop_poles) < 1
    closed = np.linalg.eigvals(Ad - Bd @ r.K)
    np.testing.assert_allclose(np.sort_complex(closed), np.sort_complex(r.closed_loop_poles),
                               atol=1e-12)
    d = twip.place(A, B, [-2, -3, -4])
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(A - B @ d.K).real), [-4, -3, -2],
                               rtol=1e-9)
    np.testing.assert_allclose([z.real for z in d.closed_loop_poles], [-4, -3, -2], rtol=1e-9)


def test_bode_and_step_of_a_first_order_lag():
    """G(s) = 1/(s + 1): |G(j)| = 1/sqrt(2), phase -45 deg; step 1 - exp(-t)."""
    s = twip.StateSpace([[-1.0]], [[1.0]], [[1.0]], [[0.0]], ["x"], ["u"], ["y"])
    b = s.bode("u", "y", [1.0])
    assert b.magnitude[0] == pytest.approx(1 / math.sqrt(2), rel=1e-14)
    assert b.phase_deg[0] == pytest.approx(-45.0, rel=1e-13)
    st = s.step("u", 5.0, 0.01)
    np.testing.assert_allclose(st.y[:, 0], 1 - np.exp(-np.array(st.t)), atol=1e-13)
    assert s.dc_gain()[0, 0] == pytest.approx(1.0, rel=1e-15)
    # 10-90 % of the last sample's value F = 1 - exp(-10): t = -ln(1 - level F); the
    # interpolation between samples 1 ms apart is O(dt^2).
    info = s.step_info("u", "y", 10.0, 1e-3)
    F = 1 - math.exp(-10)
    assert info.rise_time == pytest.approx(math.log(1 - 0.1 * F) - math.log(1 - 0.9 * F), abs=1e-6)
    tf = s.tf("u", "y")
    assert tf.num == [1.0] and tf.den == [1.0, 1.0]


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match="2-D"):
        twip.lqr(np.zeros(2), np.zeros((2, 1)), np.eye(2), np.eye(1))
    with pytest.raises(ValueError):
        twip.lqr(np.eye(2), np.zeros((3, 1)), np.eye(2), np.eye(1))
    with pytest.raises(TypeError, match="dtype"):
        twip.lqr(np.array([["a"]]), np.zeros((1, 1)), np.eye(1), np.eye(1))
    with pytest.raises(ValueError, match="valid|known|unknown"):
        twip.linearize().tf("nope", "gamma")
    with pytest.raises(ValueError, match="voltage inputs need a motor"):
        twip.linearize(twip.preset("ghaffari2015"), input="voltage")

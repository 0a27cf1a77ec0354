"""Parameters: presets, fields with units, replace, validation as exceptions."""

import copy
import pickle

import pytest

import twip


def test_presets_are_the_command_lines(cli):
    out = cli("presets").stdout.split()
    names = [w for w in out if w in twip.presets()]
    assert set(twip.presets()) == set(names)
    # Every field the CLI prints for a preset has the library's value.
    text = cli("presets", "ghaffari2015").stdout
    p = twip.preset("ghaffari2015")
    for name, unit, _ in twip.Params.fields():
        line = next(l for l in text.splitlines() if l.split("=")[0].strip() == name)
        assert float(line.split("=")[1].split("#")[0]) == getattr(p, name)
        assert f"[{unit}]" in line


def test_fields_have_units_and_docs():
    fields = twip.Params.fields()
    assert [f[0] for f in fields][:3] == ["m_ch", "m_w", "I_xx"]
    assert dict((f[0], f[1]) for f in fields)["m_ch"] == "kg"
    assert "[kg]" in twip.Params.m_ch.__doc__


def test_replace_validates_and_names_the_field():
    p = twip.preset("ghaffari2015")
    q = p.replace(m_ch=3.5)
    assert q.m_ch == 3.5 and p.m_ch != 3.5
    with pytest.raises(twip.SpecError) as e:
        p.replace(m_ch=-1.0)
    assert e.value.errors[0][0] == "m_ch"
    assert "m_ch" in str(e.value)
    with pytest.raises(TypeError, match="did you mean 'm_ch'"):
        p.replace(m_chh=1.0)
    with pytest.raises(TypeError, match="m_ch: expected a number, got 'heavy'"):
        p.replace(m_ch="heavy")


def test_inertia_triangle_inequality_is_checked():
    p = twip.preset("ghaffari2015")
    bad = twip.Params(**{**p.to_dict(), "I_zz": p.I_xx + p.I_yy + 1.0})
    assert any(f == "I_zz" or "I_zz" in m for f, m in bad.errors())


def test_copy_pickle_equality():
    p = twip.preset("appendix-a")
    assert pickle.loads(pickle.dumps(p)) == p
    assert copy.deepcopy(p) == p
    m = twip.motor_presets()["appendix-a"]
    m2 = pickle.loads(pickle.dumps(m))
    assert m2 == m and m2.back_emf_side == m.back_emf_side


def test_payload_is_the_parallel_axis_theorem():
    p = twip.preset("ghaffari2015")
    mass, d = 0.5, 0.3
    q = p.with_payload(mass, d)
    h = (p.m_ch * p.h + mass * d) / (p.m_ch + mass)
    assert q.m_ch == pytest.approx(p.m_ch + mass, rel=1e-15)
    assert q.h == pytest.approx(h, rel=1e-15)
    assert q.I_yy == pytest.approx(p.I_yy + p.m_ch * (p.h - h) ** 2 + mass * (d - h) ** 2, rel=1e-14)

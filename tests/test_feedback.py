"""Feedback laws, the reaching-time quadrature and the low-pass filter."""

import numpy as np
import pytest
from scipy import integrate

from wbc.errors import ParameterError
from wbc.feedback import PD, ConstantPower, ConstantRate, SaturatedConstantPower, SlidingMode, VariablePower
from wbc.filters import LowPass
from wbc.reaching_time import reaching_time

S = np.r_[-np.logspace(-4, 1, 60), np.logspace(-4, 1, 60)]
LAWS = [ConstantRate(0.05), ConstantPower(1.95, 0.5), SaturatedConstantPower(1.0, 3.0, 0.6),
        VariablePower(0.001, 7.0, 1.0, 1.0), VariablePower(0.5, 7.0, 1.0, 1.0, q=5.0)]


@pytest.mark.parametrize("law", LAWS, ids=lambda law: type(law).__name__)
def test_reaching_laws_attract_the_surface(law):
    sdot = law(S)
    assert np.all(S * sdot < 0)  # s ṡ < 0 away from s = 0 (Theorem 1)
    assert law(np.array(0.0)) == 0.0


def test_variable_power_exponent_is_bounded():
    law = VariablePower(0.001, 7.0, 1.0, 1.0)
    delta = law.delta(np.linspace(-50, 50, 1001))
    assert delta.min() >= 0.0 and delta.max() <= 7.0
    assert law.delta(0.0) == 0.0 and law.delta(50.0) == pytest.approx(7.0)
    # near the surface it behaves like −k1 sgn(s): the law's discontinuity is k1
    assert law(1e-9) == pytest.approx(-0.001, rel=1e-6)


def test_pd_is_critically_damped_by_default():
    pd = PD(25.0)
    assert pd.kd == pytest.approx(10.0)
    assert pd(np.array([1.0]), np.array([0.0]))[0] == -25.0


def test_sliding_mode_is_eq_38():
    law = SlidingMode(ConstantPower(2.0, 0.5), 1.9)
    e, de = 0.03, -0.1
    s = de + 1.9 * e
    assert law(e, de) == pytest.approx(-2.0 * abs(s) ** 0.5 * np.sign(s) - 1.9 * de)


def test_bad_gains_are_rejected():
    with pytest.raises(ParameterError):
        PD(-1.0)
    with pytest.raises(ParameterError):
        VariablePower(0.0, 7, 1, 1)
    with pytest.raises(ParameterError):
        SlidingMode(lambda s: s, 1.0)


@pytest.mark.parametrize("s0", [0.01, 0.3, 2.0, -1.5])
def test_reaching_time_matches_closed_forms(s0):
    k, rho = 1.95, 0.5
    assert reaching_time(ConstantPower(k, rho), s0) == pytest.approx(abs(s0) ** (1 - rho) / (k * (1 - rho)), rel=1e-6)
    assert reaching_time(ConstantRate(0.05), s0) == pytest.approx(abs(s0) / 0.05, rel=1e-9)
    assert reaching_time(ConstantPower(k, 0.9), s0) == pytest.approx(abs(s0) ** 0.1 / (k * 0.1), rel=1e-3)


def test_reaching_time_of_the_variable_power_law_is_finite():
    law = VariablePower(0.001, 7.0, 1.0, 1.0)
    for s0 in (0.5, 5.0, 50.0):
        t = reaching_time(law, s0)
        reference, _ = integrate.quad(lambda s: 1.0 / abs(law(s)), 0.0, s0, limit=200)
        assert np.isfinite(t) and t == pytest.approx(reference, rel=1e-5)


def test_low_pass_attenuates_and_passes_dc():
    f = LowPass(20.0, 1000.0)
    out = [f(1.0) for _ in range(50)]
    assert out[-1] == pytest.approx(1.0)
    g = LowPass(20.0, 1000.0)
    tone = [g(np.sin(2 * np.pi * 300 * k / 1000)) for k in range(2000)]
    assert max(abs(x) for x in tone[1000:]) < 0.01
    with pytest.raises(ParameterError):
        LowPass(600.0, 1000.0)


def test_low_pass_filters_with_one_design_are_independent():
    """Filters of the same design share its coefficients (designed once, read-only) but not their
    state: a filter made after another has run answers the same inputs as the first did."""
    inputs = [0.0] + [1.0] * 19 + [-2.0] * 10
    f = LowPass(5.0, 1000.0)
    first = [f(x) for x in inputs]
    g = LowPass(5.0, 1000.0)
    assert f.b is g.b and not any(array.flags.writeable for array in (g.b, g.a, g._zi_unit))
    assert [g(x) for x in inputs] == first
    assert LowPass(5.0, 1000.0)(3.0) == pytest.approx(3.0)  # it starts at steady state on its first sample
    assert LowPass(5.0, 500.0).b is not f.b


def test_the_printed_ooura_mori_rule_agrees_where_it_should():
    """Eq. 31–34 on the reaching-time integral mapped to (0, ∞): the closed forms at M = 5,
    tanh-sinh on the variable power law at M = 10 (see wbc.reaching_time on why M matters)."""
    for s0 in (0.8, -0.3, 2.0):
        assert reaching_time(ConstantPower(1.95, 0.5), s0, method="ooura-mori", M=5) == pytest.approx(
            abs(s0) ** 0.5 / (1.95 * 0.5), rel=1e-5)
        assert reaching_time(ConstantRate(0.05), s0, method="ooura-mori", M=5) == pytest.approx(abs(s0) / 0.05, rel=1e-5)
    law = VariablePower(1.0, 7.0, 1.0, 1.0, q=5.0)
    assert reaching_time(law, 0.5, method="ooura-mori", M=10) == pytest.approx(reaching_time(law, 0.5), rel=1e-4)
    with pytest.raises(ParameterError, match="method"):
        reaching_time(law, 0.5, method="simpson")

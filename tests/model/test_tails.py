"""The forecast error's tails (the day-to-day scale mixture): closed forms against quadrature,
the passes against the closed forms, and the exact binomial test against enumeration."""
import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.integrate import quad

from driftsheet import Inputs
from driftsheet.errors import InputError
from driftsheet.model.descent import mean_pass
from driftsheet.model.forecast_error import VectorError, component_variance, forecast_points, vector_error
from driftsheet.model.inputs import SPEC_BY_KEY, paper_example
from driftsheet.model.montecarlo import block_generator, block_size
from driftsheet.model.stats import binomial_test, ellipses
from driftsheet.model.tails import GAUSSIAN, log_density, region_z2, survival

DOFS = (2.5, 4.0, 9.0, GAUSSIAN)


@pytest.mark.parametrize("dof", DOFS)
def test_the_density_survival_and_regions_agree_with_quadrature(dof):
    """P(z² > c) = 1 − ∫ 2π r f(r) dr over the disc of radius √c (unit variance per component):
    the density integrates to 1, its variance per component is 1, and the p region holds p."""
    f = lambda r: 2 * math.pi * r * math.exp(float(log_density(r * r, 1.0, dof)))
    assert quad(f, 0, math.inf)[0] == pytest.approx(1.0, abs=1e-9)
    second = quad(lambda r: 0.5 * r * r * f(r), 0, math.inf, limit=400)[0]   # E x² = E r² / 2
    assert second == pytest.approx(1.0, rel=1e-6)
    for c in (0.5, 2.0, 6.0, 20.0):
        assert float(survival(c, dof)) == pytest.approx(1.0 - quad(f, 0, math.sqrt(c))[0], abs=1e-10)
    for p in (0.5, 0.95, 0.997):
        assert float(survival(region_z2(p, dof), dof)) == pytest.approx(1.0 - p, rel=1e-12)
    # heavier tails put the outer regions further out, the core closer in
    if dof != GAUSSIAN:
        assert region_z2(0.997, dof) > region_z2(0.997, GAUSSIAN) and region_z2(0.5, dof) < region_z2(0.5, GAUSSIAN)


def test_the_gaussian_is_the_limit_of_many_degrees_of_freedom():
    for p in (0.5, 0.95, 0.997):
        assert region_z2(p, 1e7) == pytest.approx(-2 * math.log(1 - p), rel=1e-5)
    assert float(log_density(3.0, 2.0, 1e7)) == pytest.approx(float(log_density(3.0, 2.0, GAUSSIAN)), abs=1e-5)


@pytest.fixture(scope="module")
def prof():
    return mean_pass(Inputs.from_dict(paper_example()))


@pytest.mark.parametrize("dof", (3.0, 6.0))
def test_the_passes_fill_the_tails_regions_and_keep_the_variance(prof, dof):
    err = VectorError(1.5, 2.0, 2000.0, dof)
    n = 200_000
    e, nn = forecast_points(prof, err, n, seed=5)
    var = component_variance(prof, err)
    z2 = ((e - prof.landing_east_m) ** 2 + (nn - prof.landing_north_m) ** 2) / var
    for p in (0.5, 0.95, 0.997):
        share = float(np.mean(z2 <= region_z2(p, dof)))
        assert abs(share - p) < 4 * math.sqrt(p * (1 - p) / n), (p, share)
    # E s² = 1: the sigmas stay RMS errors (the sample variance's noise is large for few dof: 6 standard errors of s²)
    s2 = z2 / 2.0
    assert float(s2.mean()) == pytest.approx(1.0, abs=6 * float(s2.std()) / math.sqrt(n))
    # the ellipses of the scatter are the tails' own: each holds its share of the passes
    for el in ellipses(e, nn, (0.5, 0.95, 0.997), dof=dof):
        assert abs(el.inside_fraction - el.probability) < 4 * math.sqrt(el.probability * (1 - el.probability) / n)


def test_gaussian_passes_are_the_two_normals_a_pass_they_always_were(prof):
    """Without tails no scale is drawn: each block's passes are its generator's first two rows
    of normals, as before the tails existed."""
    err = VectorError(1.5, 2.0, 2000.0)
    n = block_size(prof.n) + 100
    e, nn = forecast_points(prof, err, n, seed=9)
    sd = math.sqrt(component_variance(prof, err))
    z = np.concatenate([block_generator(9, k).standard_normal((2, m)) for k, m in ((0, block_size(prof.n)), (1, 100))],
                       axis=1)
    assert np.array_equal(e, prof.landing_east_m + sd * z[0]) and np.array_equal(nn, prof.landing_north_m + sd * z[1])


def test_the_tails_input_takes_a_number_over_2_or_gaussian():
    base = paper_example()
    assert vector_error(Inputs.from_dict(base)).dof == SPEC_BY_KEY["tail_dof"].default   # calibrated (docs/CALIBRATION.md)
    assert vector_error(Inputs.from_dict(dict(base, tail_dof="Gaussian"))).dof == GAUSSIAN
    assert vector_error(Inputs.from_dict(dict(base, tail_dof="4.5"))).dof == 4.5
    for bad in (2, 1.5, 1001, "heavy"):
        with pytest.raises(InputError, match="tail_dof"):
            Inputs.from_dict(dict(base, tail_dof=bad))


def brute_force_binomial_p(k: int, n: int, p: Fraction) -> Fraction:
    """Every outcome's exact probability as a fraction: the sum of those no likelier than k's."""
    probs = [math.comb(n, j) * p ** j * (1 - p) ** (n - j) for j in range(n + 1)]
    return sum(q for q in probs if q <= probs[k])


@pytest.mark.parametrize("k, n, p", [(35, 40, Fraction(95, 100)), (29, 33, Fraction(95, 100)),
                                     (6, 33, Fraction(1, 2)), (40, 40, Fraction(95, 100)), (28, 29, Fraction(997, 1000)),
                                     (0, 12, Fraction(1, 2)), (16, 33, Fraction(1, 2))])
def test_the_binomial_test_is_the_exact_sum_over_every_outcome(k, n, p):
    assert binomial_test(k, n, float(p)) == pytest.approx(float(brute_force_binomial_p(k, n, p)), rel=1e-9)
    # the figure: 35 of 40 landings inside the 95 % ellipse is p = 0.048
    if (k, n) == (35, 40):
        assert round(binomial_test(k, n, 0.95), 3) == 0.048


def test_the_docs_radii_of_the_regions_at_four_degrees_of_freedom():
    """docs/MODEL.md "Tails": at ν = 4 the 50 % region is 0.77 of the normal's radius, the 99.7 % 1.72."""
    ratio = lambda p: math.sqrt(region_z2(p, 4.0) / region_z2(p, GAUSSIAN))
    assert round(ratio(0.5), 2) == 0.77 and round(ratio(0.997), 2) == 1.72

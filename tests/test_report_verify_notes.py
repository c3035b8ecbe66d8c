"""Notes the final review of the report asked for, each computed from the numbers it explains:

* free flight: a fitted order over errors of which one nears the ceiling of an orientation error (an angle between
  two rotations is at most π) says so, with the slope between the finest steps, where the angle grows freely;
* work precision: the growth table's exponent is said as what the report computes from the counts it ran (the slope
  between N = 100 and 1000), not as the bench's least-squares fit over 100 … 10000.
"""

import math

import pytest

from validation import bench
from validation.report import free_flight
from validation.report import work_precision as wp

# The lecture's Euler on the spinning projectile in the committed report (2 s, dt = 0.01 … 0.00125 s): its
# coarsest error 2.46 rad (0.78 π) is near π, the fit 0.86 against the slopes 0.70, 0.90, 0.98; symplectic_euler's
# errors, 0.36 … 0.046 rad, are far below it (fit 0.99).
EULER_ERRORS = (2.4566064532647243, 1.5167975862963055, 0.8142797692807573, 0.412300256296949)
SYMPLECTIC_EULER_ERRORS = (0.36228797874585755, 0.18395526829669612, 0.09250477141795828, 0.046360178771381884)
DTS = free_flight.ORDER_DTS


def test_a_fit_over_an_error_near_pi_says_so_with_the_finest_slope():
    note = free_flight.ceiling_note("euler", 1, DTS, EULER_ERRORS)
    assert note.startswith("euler's measured order 0.86 (declared 1): its coarsest error 2.46 rad (0.78 π) is near "
                           "the ceiling π (a rotation angle is at most π), where the angle stops growing")
    assert note.endswith("between the two finest steps the slope is 0.98.")
    # far below the ceiling: no note, whatever the order
    assert free_flight.ceiling_note("symplectic_euler", 1, DTS, SYMPLECTIC_EULER_ERRORS) == ""
    assert free_flight.ceiling_note("m", 1, DTS, [0.49 * math.pi * 2 ** -k for k in range(4)]) == ""


def test_the_finest_slope_is_between_errors_below_the_ceiling():
    """Two errors near π are both named; the slope is of the two finest steps below it, and there is none where
    fewer than two are."""
    two = free_flight.ceiling_note("m", 1, DTS, [3.1, 2.0, 0.8, 0.41])
    assert "its errors at dt = 0.01, 0.005 s, 3.10 rad (0.99 π), 2.00 rad (0.64 π), are near the ceiling π" in two
    assert f"the slope is {math.log(0.8 / 0.41) / math.log(2):.2f}." in two
    none = free_flight.ceiling_note("m", 1, DTS, [3.1, 3.0, 2.9, 0.41])
    assert "near the ceiling π" in none and "slope" not in none


def test_the_convergence_table_carries_the_ceiling_note(monkeypatch):
    """Rendered under the table, from the runs: the lecture's Euler at dt = 0.01 s reaches 2.46 rad, symplectic
    Euler stays below π/2 (three steps of the report's, so its coarsest runs)."""
    monkeypatch.setattr(free_flight, "ORDER_DTS", DTS[:3])
    monkeypatch.setattr(free_flight, "ADAPTIVE_RTOLS", (1e-5,))
    monkeypatch.setattr(free_flight, "FIXED_STEP", ("euler", "symplectic_euler"))
    section = free_flight.convergence(lambda message: None)
    table, after = section.markdown.split("| symplectic_euler |")[0], section.markdown.split("{figure:convergence}")[0]
    assert "| euler |" in table
    assert "euler's measured order" in after and "its coarsest error 2.46 rad (0.78 π) is near the ceiling π" in after
    assert "symplectic_euler's measured order" not in after
    import matplotlib.pyplot as plt

    plt.close("all")


def test_the_growth_exponent_is_said_from_the_counts_that_ran():
    """The report's growth exponents are ``bench.fitted_exponent`` over its counts from 100 up: at N = 100 and 1000
    that is the slope between two points, and the text says so; over three counts it is the least-squares fit."""
    two = wp.growth_exponent_sentence({"counts": list(wp.GROWTH_COUNTS)})
    assert wp.GROWTH_COUNTS == (100, 1000)
    assert "the slope of log cost over log N between N = 100 and 1000" in two and "not a least-squares fit" in two
    assert "`rigid bench --only growth` runs N = 1, 10, 100, 1000, 10000 and fits it by least squares over " \
           "N = 100, 1000, 10000" in two
    # the sentence and the number agree: two counts give exactly the two-point slope
    us = [3.0, 45.0]
    assert bench.fitted_exponent(wp.GROWTH_COUNTS, us) == pytest.approx(math.log(us[1] / us[0]) / math.log(10))
    three = wp.growth_exponent_sentence({"counts": [10, 100, 1000, 10000]})
    assert "least-squares slope of log cost over log N over N = 100, 1000, 10000" in three
    assert "rigid bench" not in three  # the bench's own fit: nothing more to say

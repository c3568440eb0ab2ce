"""benchmarks.sections.impact.richardson_order: the observed order from three values."""
import pytest

from benchmarks.sections.impact import richardson_order


def test_richardson_order_of_a_first_and_second_order_sequence():
    # f = 1 + C h^p at h = 4, 2, 1: differences shrink by 2^p
    assert richardson_order(1 + 4.0, 1 + 2.0, 1 + 1.0, 2.0) == pytest.approx(1.0)
    assert richardson_order(1 + 16.0, 1 + 4.0, 1 + 1.0, 2.0) == pytest.approx(2.0)


def test_no_order_where_the_differences_do_not_shrink():
    assert richardson_order(1.0, 2.0, 1.5, 2.0) is None      # changes sign
    assert richardson_order(1.0, 2.0, 4.0, 2.0) is None      # grows
    assert richardson_order(1.0, 1.0, 1.0, 2.0) is None      # converged to round-off

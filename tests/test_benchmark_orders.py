"""benchmarks.sections.impact: the observed order from three values (richardson_order)
and the lattices of one l0 combined (ensemble)."""
import pytest

from benchmarks.sections.impact import FIGURES, ensemble, richardson_order


def test_richardson_order_of_a_first_and_second_order_sequence():
    # f = 1 + C h^p at h = 4, 2, 1: differences shrink by 2^p
    assert richardson_order(1 + 4.0, 1 + 2.0, 1 + 1.0, 2.0) == pytest.approx(1.0)
    assert richardson_order(1 + 16.0, 1 + 4.0, 1 + 1.0, 2.0) == pytest.approx(2.0)


def test_no_order_where_the_differences_do_not_shrink():
    assert richardson_order(1.0, 2.0, 1.5, 2.0) is None      # changes sign
    assert richardson_order(1.0, 2.0, 4.0, 2.0) is None      # grows
    assert richardson_order(1.0, 1.0, 1.0, 2.0) is None      # converged to round-off


def _run(peak, jump, lattice):
    figs = {k: 1.0 for k in FIGURES}
    figs.update(peak=peak, jump=jump)
    return 0.004, lattice, {"P3": (2.0, "ρg2a", figs)}


def test_ensemble_means_the_lattices_and_keeps_their_range_and_worst_jump():
    runs = [_run(2.0, 0.1, None), _run(3.0, 0.5, 1), _run(4.0, 0.3, 2)]
    scale, unit, mean, spread, worst = ensemble(runs)["P3"]
    assert (scale, unit) == (2.0, "ρg2a")
    assert mean["peak"] == pytest.approx(3.0)
    assert spread["peak"] == pytest.approx(2.0 / 3.0)        # (4 - 2) / 3
    assert mean["jump"] == pytest.approx(0.3)
    assert worst == 0.5
    assert mean["t_peak"] == 1.0 and spread["t_peak"] == 0.0


def test_ensemble_of_one_run_is_that_run():
    scale, unit, mean, spread, worst = ensemble([_run(2.5, 0.2, None)])["P3"]
    assert mean["peak"] == 2.5 and spread["peak"] == 0.0 and worst == 0.2

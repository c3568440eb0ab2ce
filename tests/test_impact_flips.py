"""benchmarks.impact_flips: the largest jumps at steps with and without a flag change."""
import numpy as np

from benchmarks.impact_flips import figures


def test_jumps_are_split_by_the_steps_where_a_flag_changed_near_the_sensor():
    # one sensor: 0, 1, 3, 2.5, 4 (peak 4); a fluid flip at step 2, a wall flip at step 4
    v = np.array([[0.0], [1.0], [3.0], [2.5], [4.0]])
    ff = np.array([[0], [0], [1], [0], [0]])
    fw = np.array([[0], [0], [0], [0], [2]])
    ((calm, flipped, share),) = figures(v, ff, fw)
    assert calm == 0.25               # steps 1 and 3: |1 - 0|, |2.5 - 3| over 4
    assert flipped == 0.5             # steps 2 and 4: |3 - 1|, |4 - 2.5| over 4
    assert share == 0.5

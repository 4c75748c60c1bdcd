"""jbopt.profile.ramp_windows: where the optimised ramps of a cycle lie in time (the optimum's
figure and its re-simulation measure the drive torque and the speed there). Exact by
construction: sums of the segments' durations."""
from __future__ import annotations

import pytest

from jbopt.profile import Segment, ramp_windows


def _cycle():
    up = [Segment(0.1, drive_torque=5.0, torque_driven=True),
          Segment(0.2, drive_torque=3.0, torque_driven=True)]
    hold = [Segment(0.5)]  # prescribed speed: not a piece of a ramp
    down = [Segment(0.3, drive_torque=-2.0, torque_driven=True, phase="stopping"),
            Segment(0.4, drive_torque=0.0, torque_driven=True, phase="stopping")]  # coast
    return (*up, *hold, *down)


@pytest.mark.parametrize("phase,pieces,expected", [
    ("start-up", 2, [(0.0, 0.3, "start-up")]),
    ("start-up", 1, [(0.0, 0.1, "start-up")]),
    ("stopping", 1, [(0.8, 1.1, "stopping")]),  # the torque-free rest after it is not the ramp
    ("both", 1, [(0.0, 0.1, "start-up"), (0.8, 1.1, "stopping")]),
    ("both", 2, [(0.0, 0.3, "start-up"), (0.8, 1.5, "stopping")]),
])
def test_the_windows_are_the_first_pieces_of_each_optimised_ramp(phase, pieces, expected):
    got = ramp_windows(_cycle(), phase, pieces)
    assert [ph for *_, ph in got] == [ph for *_, ph in expected]
    for (a, b, _), (a0, b0, _) in zip(got, expected):
        assert a == pytest.approx(a0, abs=1e-15) and b == pytest.approx(b0, abs=1e-15)

"""Plane geometry: the shoelace area and segment intersection, against hand-worked cases."""
from driftsheet.model.plane import segments_meet, signed_area

SQUARE = [(0, 0), (2, 0), (2, 2), (0, 2)]


def test_the_shoelace_area_is_signed_by_the_ring_s_direction_and_ignores_a_closing_point():
    assert signed_area(SQUARE) == 4.0 and signed_area(SQUARE[::-1]) == -4.0
    assert signed_area(SQUARE + SQUARE[:1]) == 4.0
    assert signed_area([(0, 0), (4, 0), (0, 3)]) == 6.0          # a 3-4-5 right triangle
    assert signed_area([(0, 0), (1, 1), (2, 2)]) == 0.0          # on one line


def test_segments_meet_when_they_cross_touch_or_overlap_and_not_otherwise():
    assert segments_meet((0, 0), (2, 2), (0, 2), (2, 0))          # a proper crossing at (1, 1)
    assert segments_meet((0, 0), (2, 0), (2, 0), (3, 5))          # touching at an end
    assert segments_meet((0, 0), (2, 0), (1, 0), (3, 0))          # collinear, overlapping
    assert not segments_meet((0, 0), (2, 0), (3, 0), (4, 0))      # collinear, apart
    assert not segments_meet((0, 0), (2, 0), (0, 1), (2, 1))      # parallel
    assert not segments_meet((0, 0), (1, 1), (2, 0), (3, -5))     # the lines cross, the segments do not

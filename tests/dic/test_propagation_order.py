"""The order of reliability-guided propagation (:func:`vppdic.dic.icgn._priority`): a more
reliable proposer always goes first; within one ZNCC class the grid order decides."""
import heapq

from vppdic.dic import icgn


def _pop_order(entries):
    """Grid indices in the order the propagation heap pops (ZNCC of the proposer, index)."""
    heap = [(icgn._priority(z), q) for z, q in entries]
    heapq.heapify(heap)
    return [heapq.heappop(heap)[1] for _ in range(len(heap))]


def test_higher_zncc_class_pops_first_whatever_the_index():
    assert _pop_order([(0.90, 1), (0.999, 500), (0.95, 2)]) == [500, 2, 1]


def test_within_a_class_the_smaller_grid_index_pops_first():
    lo = 0.995  # one class: [0.995, 1.0)
    assert _pop_order([(lo + 0.0049, 40), (lo + 0.0001, 7), (lo + 0.003, 12)]) == [7, 12, 40]


def test_class_width_separates_proposers_one_class_apart():
    w = icgn.ZNCC_CLASS
    z = 0.9  # proposers one class width apart are ordered by ZNCC, not by index
    assert _pop_order([(z + 1.5 * w, 9), (z + 0.5 * w, 3)]) == [9, 3]

from vppdic.bench.tradeoff import Setting, Study, pareto_front, summary_rows, time_repeated


def test_pareto_front_known_set():
    # (time, error): a=(1,10) b=(2,5) c=(3,6) dominated by b, d=(4,1)
    idx = pareto_front([10, 5, 6, 1], [1, 2, 3, 4])
    assert list(idx) == [0, 1, 3]


def test_summary_rows():
    st = Study("x", "err", "px", [
        Setting("fast", {}, 3.0, 0.1, 0.0), Setting("def", {}, 2.0, 1.0, 0.0, is_default=True),
        Setting("slow", {}, 0.5, 10.0, 0.0)])
    rows = summary_rows(st)
    assert rows["default"].label == "def"
    assert rows["fastest_within_2x"].label == "fast"
    assert rows["most_accurate"].label == "slow"


def test_time_repeated_returns_result_and_positive_times():
    med, iqr, res = time_repeated(lambda: sum(range(1000)), repeats=3)
    assert res == 499500 and med > 0 and iqr >= 0


def test_reference_setting_is_most_accurate():
    st = Study("fe", "err", "1", [Setting("3mm", {}, 0.003, 4.0, 0.0, is_default=True),
                                  Setting("6mm", {}, 0.02, 1.0, 0.0),
                                  Setting("2mm", {}, float("nan"), 12.0, 0.0)])
    rows = summary_rows(st)
    assert rows["most_accurate"].label == "2mm" and rows["fastest_within_2x"].label == "3mm"

"""How the simulator counts a controller's answers, one period per state (landing.sim.deadlines)."""
from landing.sim.deadlines import Deadlines


def _identity(d: Deadlines) -> bool:
    return d.periods == d.on_time + d.late + d.deadline_misses


def test_a_controller_always_more_than_a_period_late_never_answers_on_time():
    # each answer comes 1.5 periods after its state: the state after it is out by then
    d = Deadlines()
    answers = []
    for k in range(10):
        d.close()
        d.open(k)
        if k >= 2:
            answers.append(d.answer(k - 2))
    assert answers == ["late"] * 8 and d.on_time == 0
    assert d.missed_in_a_row == 9  # every period closed unanswered: a loss after sim.lost_periods
    d.close()
    assert (d.periods, d.late, d.deadline_misses) == (10, 8, 2) and _identity(d)


def test_periods_end_on_time_late_or_missed_and_add_up():
    d = Deadlines()
    d.open(0)
    assert d.answer(0) == "on_time" and d.answer(0) is None  # a duplicate answers nothing
    d.open(1)
    d.open(2)  # 1 closes unanswered
    assert d.deadline_misses == 1 and d.answer(1) == "late" and d.deadline_misses == 0
    d.open(3)
    d.open(4)
    assert d.answer(4) == "on_time" and d.missed_in_a_row == 0
    assert d.answer(7) is None  # a state never sent
    d.open(5)  # open and unanswered at the end: not a period yet
    assert (d.periods, d.on_time, d.late, d.deadline_misses) == (5, 2, 1, 2) and _identity(d)
    assert d.metrics() == {"periods": 5, "on_time": 2, "late": 1, "deadline_misses": 2}

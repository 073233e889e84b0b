"""A controller's answers, one control period per state the simulator publishes.

A period opens when its state goes out and closes when the next state of that
vehicle goes out (in lockstep: when the simulator stops waiting, on an answer or a
loss). Each period ends in exactly one of:
  on_time          its command came within the period;
  late             its command came after the period closed;
  deadline_misses  no command ever answered it;
so that periods = on_time + late + deadline_misses. A period still open when the
run ends counts only if it was answered. A command that answers neither the open
period nor an overdue one (a duplicate, or a state never sent) counts nowhere.
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Deadlines:
    published: int = 0  # states sent
    on_time: int = 0
    late: int = 0
    awaiting: int | None = None  # utime (us) of the open period's state, while unanswered
    overdue: set[int] = field(default_factory=set)  # states whose period closed unanswered
    missed_in_a_row: int = 0  # periods closed unanswered since the last on-time answer

    def open(self, utime: int) -> None:
        """A state goes out: the previous period closes."""
        self.close()
        self.published += 1
        self.awaiting = utime

    def close(self) -> None:
        """The open period ends (its state no longer awaited)."""
        if self.awaiting is not None:
            self.overdue.add(self.awaiting)
            self.missed_in_a_row += 1
            self.awaiting = None

    def answer(self, state_utime: int) -> str | None:
        """A command for the state of `state_utime`: "on_time", "late", or None if it answers no period."""
        if state_utime == self.awaiting:
            self.on_time += 1
            self.awaiting = None
            self.missed_in_a_row = 0
            return "on_time"
        if state_utime in self.overdue:
            self.overdue.remove(state_utime)
            self.late += 1
            return "late"
        return None

    @property
    def deadline_misses(self) -> int:
        """Periods closed with no answer so far (an answer that comes later moves one to late)."""
        return len(self.overdue)

    @property
    def periods(self) -> int:
        """Periods that have ended, or were answered: the states sent, but for one open and unanswered."""
        return self.published - (self.awaiting is not None)

    def metrics(self) -> dict[str, int]:
        return {"periods": self.periods, "on_time": self.on_time, "late": self.late,
                "deadline_misses": self.deadline_misses}

"""The simulator's end-of-run record: one definition, which the simulator writes into its
RUN_END event and the summary reads back.

On the bus it is sim_event_t's list of named values: each number of the nested
record under its dotted path, e.g. `uav.periods`, `link.delay_mean`,
`sent.UAV_STATE`, `rejected.UAV_COMMAND.stale`. A field that is None is left out.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

SEPARATOR = "."  # channel names and rejection reasons have none


@dataclass
class VehicleEnd:
    """How the simulator saw one controller: its control periods (landing.sim.deadlines), its losses
    and the commands it applied."""

    periods: int = 0
    on_time: int = 0
    late: int = 0
    deadline_misses: int = 0
    losses: int = 0
    commands: int = 0


@dataclass
class LinkEnd:
    """The goal relay: sent = delivered + dropped + lost + in_flight; the delays (s) of the delivered goals."""

    sent: int = 0
    delivered: int = 0
    dropped: int = 0
    lost: int = 0
    in_flight: int = 0
    delay_min: float | None = None
    delay_mean: float | None = None
    delay_max: float | None = None


@dataclass
class RunEnd:
    sim_time: float  # s
    wall_time: float  # s
    realtime: bool
    uav: VehicleEnd
    usv: VehicleEnd
    link: LinkEnd
    sent: dict[str, int] = field(default_factory=dict)  # channel -> messages the simulator published
    rejected: dict[str, dict[str, int]] = field(default_factory=dict)  # channel -> reason -> messages
    wave_map_update_ms_median: float | None = None  # the learner's wall time per USV state (learned map)
    wave_map_update_ms_max: float | None = None

    def values(self) -> dict[str, float]:
        """The flat form, for sim_event_t's value_names and values."""
        out: dict[str, float] = {}

        def walk(node, path: str) -> None:
            if isinstance(node, dict):
                for key, child in node.items():
                    walk(child, f"{path}{SEPARATOR}{key}" if path else key)
            elif node is not None:
                out[path] = float(node)

        walk(dataclasses.asdict(self), "")
        return out

    @classmethod
    def from_values(cls, names: list[str], values: list[float]) -> RunEnd:
        """The record back from its flat form; a name it does not define is an error naming it."""
        nested: dict = {}
        for name, value in zip(names, values):
            *parents, leaf = name.split(SEPARATOR)
            node = nested
            for part in parents:
                node = node.setdefault(part, {})
            node[leaf] = value
        try:
            return cls(
                sim_time=nested.pop("sim_time"), wall_time=nested.pop("wall_time"),
                realtime=bool(nested.pop("realtime")),
                uav=_typed(VehicleEnd, nested.pop("uav", {})), usv=_typed(VehicleEnd, nested.pop("usv", {})),
                link=_typed(LinkEnd, nested.pop("link", {})),
                sent={channel: int(n) for channel, n in nested.pop("sent", {}).items()},
                rejected={channel: {reason: int(n) for reason, n in reasons.items()}
                          for channel, reasons in nested.pop("rejected", {}).items()},
                **nested)
        except (KeyError, TypeError) as exc:
            raise ValueError(f"RUN_END values do not make a run-end record: {exc}") from None


def _typed(record_type, values: dict):
    hints = {f.name: f.type for f in dataclasses.fields(record_type)}
    unknown = set(values) - set(hints)
    if unknown:
        raise TypeError(f"unknown {record_type.__name__} field(s) {sorted(unknown)}")
    return record_type(**{k: int(v) if hints[k] == "int" else v for k, v in values.items()})

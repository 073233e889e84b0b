"""The log reader on logs written here: a message recorded before what it answers."""
from __future__ import annotations

import lcm

from landing.bus import channels, logs
from landing.bus.messages import multirotor_command_t, multirotor_state_t

STATE, COMMAND = channels.channel("UAV_STATE"), channels.channel("UAV_COMMAND")


def state(utime: int) -> bytes:
    msg = multirotor_state_t()
    msg.utime, msg.quaternion = utime, [1.0, 0.0, 0.0, 0.0]
    return msg.encode()


def command(state_utime: int) -> bytes:
    msg = multirotor_command_t()
    msg.utime = msg.state_utime = state_utime
    msg.thrust = 9.81
    return msg.encode()


def write(path, events) -> None:
    log = lcm.EventLog(str(path), "w", overwrite=True)
    for i, (channel, data) in enumerate(events):
        log.write_event(1_000_000 + 10 * i, channel, data)
    log.close()


def test_an_answer_recorded_before_its_state_is_kept(tmp_path):
    """The log may hold a command before the state it answers, or without it (a datagram UDP
    dropped): the command passes once a state reaches its time."""
    write(tmp_path / "log.lcm", [(STATE, state(0)), (COMMAND, command(0)), (COMMAND, command(20_000)),
                                 (STATE, state(20_000)), (COMMAND, command(60_000)), (STATE, state(40_000)),
                                 (STATE, state(60_000))])
    run = logs.read(tmp_path)
    assert list(run["UAV_COMMAND"]["state_utime"]) == [0, 20_000, 60_000]
    assert run.rejected == {}


def test_an_answer_to_a_state_that_never_comes_is_rejected_as_future(tmp_path):
    far = 10_000_000
    write(tmp_path / "log.lcm", [(STATE, state(0)), (COMMAND, command(far))] +
          [(STATE, state(20_000 * k)) for k in range(1, logs.REORDER_WINDOW + 5)])
    run = logs.read(tmp_path)
    assert len(run["UAV_COMMAND"]) == 0
    assert run.rejected == {COMMAND: {"future": 1}}

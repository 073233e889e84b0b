"""The end-of-run record the simulator writes into RUN_END and the summary reads (landing.bus.run_end)."""
import pytest

from landing.bus.run_end import LinkEnd, RunEnd, VehicleEnd


def _record(**changes) -> RunEnd:
    fields = dict(sim_time=32.46, wall_time=13.3, realtime=False,
                  uav=VehicleEnd(periods=1624, on_time=1620, late=3, deadline_misses=1, losses=1, commands=1623),
                  usv=VehicleEnd(periods=325, on_time=325, commands=325),
                  link=LinkEnd(sent=1949, delivered=1945, in_flight=4, delay_min=0.0, delay_mean=0.0, delay_max=0.0),
                  sent={"UAV_STATE": 1624, "SIM_EVENT": 2}, rejected={"UAV_COMMAND": {"stale": 7, "future": 1}})
    return RunEnd(**{**fields, **changes})


def test_the_record_survives_its_flat_form_on_the_bus():
    for record in (_record(), _record(wave_map_update_ms_median=0.4, wave_map_update_ms_max=9.5, realtime=True),
                   _record(link=LinkEnd(sent=3, dropped=3), rejected={}, sent={})):
        values = record.values()
        assert all(isinstance(v, float) for v in values.values())
        assert RunEnd.from_values(list(values), list(values.values())) == record
    values = _record().values()
    assert values["uav.late"] == 3.0 and values["rejected.UAV_COMMAND.stale"] == 7.0 and values["sent.UAV_STATE"] == 1624
    assert "link.delay_min" not in _record(link=LinkEnd()).values()  # None is left out


def test_a_name_it_does_not_define_is_an_error_naming_it():
    values = _record().values()
    for extra in ("uav.overtime", "colour"):
        with pytest.raises(ValueError, match=extra.split(".")[-1]):
            RunEnd.from_values([*values, extra], [*values.values(), 1.0])
    del values["sim_time"]
    with pytest.raises(ValueError, match="sim_time"):
        RunEnd.from_values(list(values), list(values.values()))

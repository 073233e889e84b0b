"""LCM messages as plain JSON, with a JSON Schema per type: what Foxglove's Plot and Raw Messages
panels read (a field is addressed as `/UAV_STATE.position[2]`).

Foxglove's reader of JSON Schemas takes an array of numbers, strings or objects, not an array of
arrays: a row of a 2-D array (controller_status_t.predicted_states, wave_map_t.support, ...) is
an object whose `values` are the row (`/UAV_STATUS.predicted_states[1].values[2]`).
"""
from __future__ import annotations

import math

_JSON_TYPES = {"boolean": "boolean", "string": "string", "float": "number", "double": "number"}  # the rest: integers
ROW = "values"


def _plain(value):
    if isinstance(value, (list, tuple)):
        return [{ROW: _plain(v)} if isinstance(v, (list, tuple)) else _plain(v) for v in value]
    if isinstance(value, bytes):
        return list(value)
    if isinstance(value, float) and not math.isfinite(value):
        return None  # JSON has no NaN or infinity: a gap
    return value


def message(msg) -> dict:
    """Every field of an lcm-gen message, arrays as lists (rows of 2-D ones as objects), a
    non-finite number as null."""
    return {name: _plain(getattr(msg, name)) for name in msg.__slots__}


def schema(msg_type) -> dict:
    """The JSON Schema of message(msg) for an lcm-gen type: its fields, their types and array depth."""
    properties = {}
    for name, typename, dims in zip(msg_type.__slots__, msg_type.__typenames__, msg_type.__dimensions__):
        prop: dict = {"type": _JSON_TYPES.get(typename, "integer")}  # one type: a null is a gap
        for depth in range(len(dims or ())):
            inner = {"type": "object", "properties": {ROW: prop}} if depth else prop
            prop = {"type": "array", "items": inner}
        properties[name] = prop
    return {"title": msg_type.__name__, "type": "object", "properties": properties}

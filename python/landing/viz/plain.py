"""LCM messages as plain JSON, with a JSON Schema per type: what Foxglove's Plot and Raw Messages
panels read (a field is addressed as `/UAV_STATE.position[2]`)."""
from __future__ import annotations

import math

_JSON_TYPES = {"boolean": "boolean", "string": "string", "float": "number", "double": "number"}  # the rest: integers


def _plain(value):
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, bytes):
        return list(value)
    if isinstance(value, float) and not math.isfinite(value):
        return None  # JSON has no NaN or infinity
    return value


def message(msg) -> dict:
    """Every field of an lcm-gen message, arrays as (nested) lists, a non-finite number as null."""
    return {name: _plain(getattr(msg, name)) for name in msg.__slots__}


def schema(msg_type) -> dict:
    """The JSON Schema of message(msg) for an lcm-gen type: its fields, their types and array depth."""
    properties = {}
    for name, typename, dims in zip(msg_type.__slots__, msg_type.__typenames__, msg_type.__dimensions__):
        # one type a field: Foxglove's reader of JSON Schemas takes no list of types (a null is a gap)
        prop: dict = {"type": _JSON_TYPES.get(typename, "integer")}
        for _ in dims or ():
            prop = {"type": "array", "items": prop}
        properties[name] = prop
    return {"title": msg_type.__name__, "type": "object", "properties": properties}

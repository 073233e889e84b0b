"""Optimal control problems of both vehicles and their code generation."""
from __future__ import annotations

import importlib

from landing.ocp.definition import OcpDefinition

VEHICLES = ("uav", "usv")


def get_definition(vehicle: str) -> OcpDefinition:
    """The OCP definition of 'uav' or 'usv'."""
    if vehicle not in VEHICLES:
        raise ValueError(f"unknown vehicle '{vehicle}', expected one of {VEHICLES}")
    definition = importlib.import_module(f"landing.ocp.{vehicle}").definition()
    definition.check()
    return definition

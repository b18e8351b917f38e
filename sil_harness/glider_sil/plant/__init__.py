"""The SIL plant: vertical-plane rigid-body glider, actuators and currents (the truth)."""
from .currents import CurrentField
from .dynamics import Plant, PlantState

__all__ = ["CurrentField", "Plant", "PlantState"]

"""Time-history simulation of the structure–cladding model."""

from .discretize import DiscreteModel, discretize
from .loads import Excitation
from .run import response_dataset, simulate, simulate_states

__all__ = ["DiscreteModel", "Excitation", "discretize", "response_dataset", "simulate", "simulate_states"]

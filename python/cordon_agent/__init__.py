"""cordon_agent: join a cordon run as one vehicle from Python (docs/protocol.md)."""

from . import scenario, wire
from .loop import UgvStep, run_ugv

__all__ = ["scenario", "wire", "UgvStep", "run_ugv"]

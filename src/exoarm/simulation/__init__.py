"""Integrators and the simulation entry points (single run and parallel batch)."""

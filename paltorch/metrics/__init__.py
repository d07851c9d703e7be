"""Metrics of PAL runs: the energy derivative (DESIGN §3.7)."""

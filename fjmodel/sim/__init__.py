"""Simulation (paper Section VI): desired paths, the closed-loop integration with its
divergence checks, the performance figures Section VI quotes, and the plots."""

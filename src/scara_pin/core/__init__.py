"""Layer 1, core: typed errors, resource limits, array checks, JSON output, process guards, joint friction.

No other layer below it; it needs NumPy only.
"""

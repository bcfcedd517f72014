"""Layer 4, fuzzy: membership functions, the vectorised TSK engine, FIS export and import.

Independent of the arm: it needs only the core layer.
"""

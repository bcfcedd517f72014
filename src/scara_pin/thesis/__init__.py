"""Layer 3, thesis: the thesis SCARA arm on top of the generic model.

Its parameters and URDF, the :class:`~scara_pin.thesis.robot.Robot`, the closed form D(q), h(q, q̇),
the printed equations, errata, cross-checks and the symbolic audit.
"""

"""Layer 2, model: any fixed-base URDF as a Pinocchio model, the generic :class:`~scara_pin.model.arm.Arm`.

URDF reading and hardening, model checks, batched dynamics, example-robot-data arms by name.
"""

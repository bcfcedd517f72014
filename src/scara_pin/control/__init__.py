"""Layer 5, control: control laws (fuzzy computed torque, fuzzy PD, PID, CT-PD, integral, adaptive).

:func:`~scara_pin.control.factory.make_controller` builds them by name.
"""

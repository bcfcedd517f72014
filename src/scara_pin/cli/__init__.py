"""Layer 10, cli: the ``scara-pin`` command line (``scara_pin.cli.main:main``)."""

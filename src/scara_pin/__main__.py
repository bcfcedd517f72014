"""Run the ``scara-pin`` command: ``python -m scara_pin``."""

from .cli import main

raise SystemExit(main())

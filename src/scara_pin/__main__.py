"""Run the ``scara-pin`` command: ``python -m scara_pin``."""

from .cli.main import main

raise SystemExit(main())

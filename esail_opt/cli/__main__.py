"""``python -m esail_opt.cli``: the same as the ``esail-opt`` command."""

import sys

from esail_opt.cli import main

sys.exit(main())

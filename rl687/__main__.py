"""``python -m rl687``: the same program as the ``rl687`` command."""

import sys

from rl687.cli.commands import main

sys.exit(main())

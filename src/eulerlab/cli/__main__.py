"""``python -m eulerlab.cli``: the same as the ``eulerlab`` command."""

import sys

from . import main

sys.exit(main())

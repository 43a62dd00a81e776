"""``python -m grainflow``: the same as the ``grainflow`` command."""

import sys

from grainflow.cli import main

sys.exit(main())

"""``python -m vislight.cli``."""

import sys

from vislight.cli import main

sys.exit(main())

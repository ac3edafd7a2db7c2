"""``python3 -m gyrocomp ...``: see gyrocomp.cli."""

import sys

from gyrocomp.cli import main

sys.exit(main())

"""`python -m derive ROBOT.yaml --out DIR`."""

import sys

from derive.cli import main

sys.exit(main())

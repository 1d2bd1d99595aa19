"""`python -m derive ROBOT.yaml --out DIR`."""

import sys

from derive.cli.main import main

sys.exit(main())

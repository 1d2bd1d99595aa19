"""`python -m hmi ROBOT --host --port`: serve the HMI page for one robot."""

import sys

from hmi.cli import main

sys.exit(main())

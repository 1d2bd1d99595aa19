"""`python -m derive ROBOT.yaml --out DIR`."""

from derive.cli.main import run_and_exit

run_and_exit()

"""``python -m robocrane``: the command line."""

from robocrane.cli import main

main()

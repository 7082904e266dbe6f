"""``python -m vfcc`` runs the command line."""

from vfcc.cli import main

main()

"""``python -m bendmap`` runs the command line."""

import sys

from bendmap.cli import main

sys.exit(main())

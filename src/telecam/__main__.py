"""``python -m telecam`` runs the CLI (also under ``torchrun -m telecam``)."""

import sys

from telecam.cli import main

sys.exit(main())

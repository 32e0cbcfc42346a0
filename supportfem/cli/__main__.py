"""``python -m supportfem.cli``: the ``supportfem`` command."""

import sys

from . import main

sys.exit(main())

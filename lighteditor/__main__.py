"""`python -m lighteditor`: the `lighteditor` command."""

import sys

from lighteditor.cli.entry import main

sys.exit(main())

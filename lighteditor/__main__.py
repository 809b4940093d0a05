"""`python -m lighteditor`: the `lighteditor` command."""

import sys

from lighteditor.entry import main

sys.exit(main())

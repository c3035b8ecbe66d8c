"""``python -m validation.cli``: the same as the ``rigid`` console script."""

import sys

from . import console_main

if __name__ == "__main__":  # not on import (the API reference imports every module)
    sys.exit(console_main())

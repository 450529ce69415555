"""`python -m sim --vehicle FILE... [--port P] [--speedup X] [--duration S]`."""

import sys

from sim.runner import main

sys.exit(main())

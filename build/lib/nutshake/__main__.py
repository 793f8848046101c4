import sys
from nutshake.cli import main

sys.exit(main())

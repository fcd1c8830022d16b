import sys

from mcdpr.cli import main

sys.exit(main())

import sys

from segdmp.cli import main

sys.exit(main())

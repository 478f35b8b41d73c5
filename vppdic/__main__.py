import sys

from vppdic.cli import main

sys.exit(main())

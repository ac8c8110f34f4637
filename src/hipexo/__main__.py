import sys

from hipexo.cli import main

sys.exit(main())

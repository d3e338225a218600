import sys

from splineskin.core.cli.main import main

sys.exit(main())

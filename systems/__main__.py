import sys

from systems.commands.run import main

sys.exit(main())

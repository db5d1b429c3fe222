"""``python -m course_kin`` runs the ``course-kin`` command."""

import sys

from course_kin.cli.main import main

sys.exit(main())

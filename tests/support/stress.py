"""`make stress` sets STRESS=1: the same tests at length, with many more random draws."""

import os

STRESS = bool(os.environ.get("STRESS"))

"""What ``sweep`` adds to the ``contactlab`` command: ``contactlab sweep``."""

from __future__ import annotations

from contactlab.commands import Registration
from sweep.commands import COMMANDS

REGISTRATION = Registration(package="sweep", commands=COMMANDS)

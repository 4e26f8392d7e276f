"""No test or script edits the import path: scripts import the installed package (the README's
set-up installs it editable), tests import it and tests.support.  A path edit hides a missing
install step and lets a test import another test's module."""
from __future__ import annotations

import re
from tests.support.paths import REPO

EDIT = re.compile(r"\bsys\s*\.\s*path\s*\.\s*(insert|append|extend)\b|\bsys\s*\.\s*path\s*(\+=|=)")


def test_no_test_or_script_edits_sys_path():
    found = [f"{p.relative_to(REPO)}:{i}" for folder in ("tests", "scripts") for p in sorted((REPO / folder).rglob("*.py"))
             for i, line in enumerate(p.read_text().splitlines(), 1) if EDIT.search(line)]
    assert not found, "sys.path edited in " + ", ".join(found)

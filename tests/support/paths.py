"""Where things are, for tests in any folder of tests/: the checkout, and tests/ itself (its
reference/, foreign/, c_host/ and portable/ folders)."""
from pathlib import Path

TESTS = Path(__file__).resolve().parents[1]
REPO = TESTS.parent

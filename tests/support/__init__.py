"""What several tests share (references written from first principles, the C host's plans):
imported as a package, `from tests.support.drop import ...`; no test imports another test."""

"""What other tools read and write: SSP archives, a system as one Container FMU."""

"""What runs a system: the FMU host, our fmpy master, the monolithic scipy reference, libcosim."""

"""Cases, simulation driver, outputs and the command line (`python -m runs`)."""

"""Hostile tests of the packaged FMUs: a raw ctypes driver (harness.py), deterministic case
generators and checks (cases.py), and a parent that runs the cases in child processes so a
crash or a hang is a reported failure with the exact case index (harness.run_category)."""

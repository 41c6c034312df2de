"""Co-simulation of the project's FMUs through fmpy: a name-based FMU wrapper and the
master of the paper's Scenarios I and II."""

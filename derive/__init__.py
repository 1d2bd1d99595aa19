"""dhgen: symbolic kinematics and dynamics of serial DH robots, emitted as C, CasADi and numpy."""

__version__ = "0.1.0"

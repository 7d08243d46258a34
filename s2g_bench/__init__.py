"""s2g-bench: a MuJoCo benchmark for speech-conditioned robot grasping."""

__version__ = "0.1.0"

"""The digital twin of the paper's tendon-driven discrete continuum robot."""

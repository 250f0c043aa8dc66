"""Evaluation: jitted matches between populations (payoffs), Nash averaging and agent selection."""

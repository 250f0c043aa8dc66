"""Training: the compiled loop (loop.py), checkpoints and run-directory I/O."""

"""Learners: networks, TD3 and replay buffers (flax/optax; the env never imports these)."""

"""mjx_soccer: multi-agent boxhead soccer in MJX, trained end to end on one GPU."""

__version__ = "0.1.0"

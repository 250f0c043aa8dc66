"""The MJX boxhead soccer arena: `make(home, away, **options)` builds a pure-functional env."""

from mjx_soccer.env.config import EnvConfig
from mjx_soccer.env.soccer import METRIC_NAMES, EnvState, SoccerEnv, make

__all__ = ["EnvConfig", "EnvState", "METRIC_NAMES", "SoccerEnv", "make"]

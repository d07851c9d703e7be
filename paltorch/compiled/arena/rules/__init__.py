"""One function per Robocode rule, scalar and compiled (mirrors ``paltorch.arena.rules``)."""

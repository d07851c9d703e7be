"""The three agents of a PAL robot, compiled (mirrors ``paltorch.robots.roles``)."""

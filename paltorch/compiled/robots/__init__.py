"""The compiled robot programs of one battle (mirrors ``paltorch.robots``)."""

"""The compiled Robocode turn of one battle (mirrors ``paltorch.arena``, rule by rule)."""

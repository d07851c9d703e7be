"""paltorch: heterogeneous Robocode teams with personality-adjusted learning, in PyTorch / TorchRL."""

__version__ = "0.1.0"

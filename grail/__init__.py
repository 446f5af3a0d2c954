"""GRAIL: Grounded Robotic Action-Rule Induction through Language Models."""

__version__ = "0.1.0"

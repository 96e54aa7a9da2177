"""btnav: a behaviour-tree mission engine for small indoor robots."""

__version__ = "0.1.0"

"""gliderguide host tools: vehicle files, the seed's optimisation problems, code generation."""

__version__ = "0.1.0"

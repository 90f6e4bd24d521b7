"""The assignments, each a plugin registered under the `engine.plugins` entry points."""

"""Perception on arrays only (never the simulator): frames from a real RGB-D camera work the same."""

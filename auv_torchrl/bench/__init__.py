"""auv-bench: every speed figure of the project, one module per layer (docs/PERFORMANCE.md)."""

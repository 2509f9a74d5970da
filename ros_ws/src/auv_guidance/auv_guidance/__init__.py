"""Way-point planner with line-of-sight guidance and leading-track monitoring."""

"""Bringup of the AUV graph: start, record, replay, report and compare runs (the only package that knows every node)."""

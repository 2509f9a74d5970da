"""Headless 6-DOF AUV simulator: Fossen dynamics, sensors, /clock, vehicle description, bag recorder."""

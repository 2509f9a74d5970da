"""Thruster allocation, motor transfer functions and swappable control laws."""

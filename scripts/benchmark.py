#!/usr/bin/env python3
"""The project's speed figures: the same program as `auv bench` (auv_bringup/bench.py, installed with the package)."""

from auv_bringup.bench import main

if __name__ == "__main__":
    raise SystemExit(main())

"""ament_python package auv_dynamics: installable with pip and buildable with colcon."""

from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = "auv_dynamics"


def config_files() -> list[tuple[str, list[str]]]:
    """Every YAML under config/ (vehicles, missions, ...) and params/ (the nodes' commented parameter files,
    scripts/export_params.py), installed under share/<pkg>/."""
    groups: dict[str, list[str]] = {}
    for path in sorted([*Path("config").rglob("*.yaml"), *Path("params").glob("*.yaml")]):
        groups.setdefault(str(Path("share") / PACKAGE / path.parent), []).append(str(path))
    return sorted(groups.items())


setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
        *config_files(),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="AUV autopilot maintainers",
    maintainer_email="maintainers@auv-autopilot.invalid",
    description="Headless 6-DOF AUV simulator: Fossen dynamics, sensors, /clock, vehicle description, bag recorder.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "simulator_node = auv_dynamics.simulator_node:main",
        ],
    },
)

"""ament_python package auv_control: installable with pip and buildable with colcon."""

from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = "auv_control"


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
    description="Thruster allocation, motor transfer functions and swappable control laws.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "thruster_node = auv_control.thruster_node:main",
            "controller_node = auv_control.controller_node:main",
        ],
        # found by name from guidance's leading-track rule (auv_common.plugins), which imports no control code
        "auv.steering_predictors": [
            "cross_track = auv_control.laws.steering_predictor:CrossTrackPredictor",
        ],
    },
)

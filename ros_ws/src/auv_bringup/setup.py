"""ament_python package auv_bringup: installable with pip and buildable with colcon."""

from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = "auv_bringup"


def config_files() -> list[tuple[str, list[str]]]:
    """Every YAML under config/ (vehicles, missions, params), installed under share/<pkg>/."""
    groups: dict[str, list[str]] = {}
    for path in sorted(Path("config").rglob("*.yaml")):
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
    description="Bringup, recording, replay, reports and campaigns of the AUV graph.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "auv = auv_bringup.cli:main",
        ],
    },
)

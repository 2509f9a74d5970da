"""ament_python package auv_estimation: installable with pip and buildable with colcon."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "auv_estimation"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
        ("share/" + PACKAGE + "/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="AUV autopilot maintainers",
    maintainer_email="maintainers@auv-autopilot.invalid",
    description="EKF sensor fusion of IMU, DVL, depth, acoustic and GPS fixes.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "estimator_node = auv_estimation.estimator_node:main",
        ],
    },
)

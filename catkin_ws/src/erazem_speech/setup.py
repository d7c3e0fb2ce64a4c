"""Python package setup for erazem_speech (used by catkin_python_setup)."""

from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["erazem_speech"], package_dir={"": "src"}))

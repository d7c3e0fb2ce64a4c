"""Python package setup for erazem_voice (used by catkin_python_setup)."""

from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["erazem_voice"], package_dir={"": "src"}))

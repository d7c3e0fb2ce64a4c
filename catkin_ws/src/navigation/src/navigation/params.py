"""The typed parameter loader under the name navigation's users (brain, bench) import it by.

It lives in erazem_ros.params (one loader for every node); import it from there.
"""

from erazem_ros.params import load_config as config_from_params
from erazem_ros.params import unknown_keys

__all__ = ["config_from_params", "unknown_keys"]

"""Every command-line script (make run, the benches, the tools) at least starts.

`make run` once imported a test helper that the rostest move had deleted, and
nothing ran it. Each script is loaded as a module (its imports run, its main
does not), and one with an argument parser answers --help.
"""

import subprocess
import sys

import pytest

from support import REPO_ROOT

SCRIPTS = sorted(
    p
    for p in [*REPO_ROOT.glob("tools/*.py"), *REPO_ROOT.glob("bench/bench_*.py")]
    if "if __name__ ==" in p.read_text()
)
LOAD = (
    "import importlib.util, sys; sys.path.insert(0, sys.argv[1]); "
    "spec = importlib.util.spec_from_file_location('script_under_test', sys.argv[2]); "
    "module = sys.modules['script_under_test'] = importlib.util.module_from_spec(spec); "
    "spec.loader.exec_module(module)"
)


def run(argv: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(argv, cwd=REPO_ROOT, capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_script_loads_and_answers_help(script):
    loaded = run([sys.executable, "-c", LOAD, str(script.parent), str(script)])
    assert loaded.returncode == 0, f"{script.name} does not load:\n{loaded.stderr[-2000:]}"
    if "argparse" in script.read_text():
        helped = run([sys.executable, str(script), "--help"])
        assert helped.returncode == 0 and "usage" in helped.stdout.lower(), helped.stderr[-2000:]

"""wearsim's build: the package, with the numba kernels of a default run compiled into it.

Everything else is in pyproject.toml. After copying the package, the build runs one wear
step of ``cases/r500.yaml`` per pipeline on the built copy
(:mod:`wearsim.study.precompile`), so that numba's cache files are installed with the
sources and the first ``wearsim run`` does not compile. Skipped for editable installs and
when ``WEARSIM_NO_PRECOMPILE`` is set; if it fails, the build goes on and the first run
compiles, as it would without it.
"""

import os
import subprocess
import sys
import tempfile
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent


class BuildPyWithKernels(build_py):
    """``build_py``, then the kernels compiled in the built package."""

    def run(self):
        super().run()
        case = HERE / "cases" / "r500.yaml"
        if getattr(self, "editable_mode", False) or os.environ.get("WEARSIM_NO_PRECOMPILE"):
            return
        if not case.exists():
            return
        # the built package first, then this build's own import path: pip's isolated build
        # environment may be on sys.path only (older pip runs the target's interpreter)
        path = [str(Path(self.build_lib).resolve()), *(p for p in sys.path if p)]
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(path))
        env.pop("NUMBA_CACHE_DIR", None)  # the cache must sit beside the built sources
        env.pop("NUMBA_DISABLE_JIT", None)
        try:
            # not from the source folder: ``-m`` would import the sources there, not the build
            with tempfile.TemporaryDirectory() as folder:
                subprocess.run([sys.executable, "-m", "wearsim.study.precompile", str(case)],
                               env=env, cwd=folder, check=True, timeout=1800,
                               stdout=subprocess.DEVNULL)
        except (OSError, subprocess.SubprocessError) as exc:
            print(f"wearsim: kernels not compiled ahead ({exc}); the first run compiles them",
                  file=sys.stderr)


setup(cmdclass={"build_py": BuildPyWithKernels})

"""Start-up of the command line: `wearsim --version`, the imports of `wearsim run`, the first
run after `pip install .` in a fresh environment, and a first run without compiled kernels.

    python benchmarks/startup.py            # all four (a few minutes: it installs wearsim)
    python benchmarks/startup.py --quick    # only checks that it runs: once each, no install

The installed first run: a new virtual environment, ``pip install`` of this folder (which
compiles the kernels of a default run into the package, ``setup.py``), then `wearsim run
cases/r500.yaml` twice; it prints the install's wall time and each run's wall and CPU time.

The run without compiled kernels is `wearsim run cases/r500.yaml` (one 280 m wear step) with
numba's cache in an empty folder (``NUMBA_CACHE_DIR``): what an installation whose build
could not compile them (an editable install, another numba) pays once.
Besides its wall time it prints the CPU time of the run's own process before and after
it waited for the kernels compiled in the background, and that of the compiling process:
on a machine shared with other work the wall time is inflated, while
``max(own before the wait, compiling process) + own after`` is what an idle two-core
machine takes. Aims: `wearsim --version` at most 0.3 s; at most 15 s of start-up.

``--quick`` times `wearsim --version` and the imports once each, leaves out the install, and
makes the run "without compiled kernels" one run with numba's cache as it is (its figures
then only show that the script runs).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _quick import LINE, parser_with_quick

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "cases" / "r500.yaml"

# runs `wearsim run` in this process, noting the CPU times around the wait for the kernels
_FIRST_RUN = r"""
import json, os, resource, sys, tempfile, time
start = time.perf_counter()
import wearsim.study.warmup as warmup
marks = {"children": {}}
folder = tempfile.mkdtemp()
def timed_child(target, case, done):
    try:
        target(case)
    except Exception:
        pass
    with open(os.path.join(folder, target.__name__), "w") as f:
        f.write(str(time.process_time()))
    done.set()
    os._exit(0)
warmup._child = timed_child
wait = warmup.wait_for_kernels
def timed_wait():
    if "before" not in marks:
        marks["before"] = time.process_time()
        marks["background"] = bool(warmup._pending)
        wait()
        marks["child"] = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime + \
            resource.getrusage(resource.RUSAGE_CHILDREN).ru_stime
        marks["wait_end"] = time.process_time()
    else:
        wait()
warmup.wait_for_kernels = timed_wait
import wearsim.study.runner as runner
steps = []
run_case = runner.run_case
def recording_run_case(*args, **kwargs):
    def report(step, seconds):
        steps.append(seconds)
    kwargs["report"] = report
    return run_case(*args, **kwargs)
runner.run_case = recording_run_case
from wearsim.cli import main
try:
    main(sys.argv[1:])
except SystemExit:
    pass
marks["total_cpu"] = time.process_time()
for name in os.listdir(folder):
    with open(os.path.join(folder, name)) as f:
        marks["children"][name] = float(f.read())
marks["wall"] = time.perf_counter() - start
marks["step_wall"] = steps[0] if steps else None
print("MARKS" + json.dumps(marks))
"""


def best_wall(command: list[str], repeats: int = 5) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True)
        best = min(best, time.perf_counter() - start)
    return best


def first_run(folder: Path, env: dict[str, str]) -> dict:
    out = folder / "r500.h5"
    # --force: the second run replaces the first one's file (without it the run refused)
    proc = subprocess.run([sys.executable, "-c", _FIRST_RUN, "run", str(CASE), "-o", str(out),
                           "--force", "--quiet"], env=env, capture_output=True, text=True,
                          check=True)
    line = [x for x in proc.stdout.splitlines() if x.startswith("MARKS")][-1]
    return json.loads(line[5:])


def installed_first_run(folder: Path) -> dict[str, float]:
    """Install this folder into a new virtual environment and time two runs of the case."""
    import resource

    venv = folder / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    start = time.perf_counter()
    subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install", "--quiet", str(ROOT)],
                   check=True, capture_output=True)
    out = {"install": time.perf_counter() - start}
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR")}
    for name in ("first", "second"):
        cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run([str(venv / "bin" / "wearsim"), "run", str(CASE), "-o",
                        str(folder / "r500.h5"), "--force", "--quiet"], env=env, check=True,
                       capture_output=True, cwd=folder)
        cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        out[name] = time.perf_counter() - start
        out[name + "_cpu"] = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
    return out


def main() -> None:
    parser = parser_with_quick(__doc__, "once each, no install, the kernels as cached")
    quick = parser.parse_args().quick
    if quick:
        print(f"{LINE} (no install into a new "
              "environment; the run 'without compiled kernels' uses numba's cache as it is)")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    version = best_wall([sys.executable, "-m", "wearsim.cli", "--version"], 1 if quick else 5)
    imports = best_wall([sys.executable, "-c", "import wearsim.cli.run, wearsim.case.schema, "
                         "wearsim.study.runner"], repeats=1 if quick else 3)
    print(f"wearsim --version: {version:.2f} s (aim 0.3 s)")
    print(f"imports of wearsim run: {imports:.2f} s")
    if not quick:
        with tempfile.TemporaryDirectory() as folder:
            inst = installed_first_run(Path(folder))
        print(f"pip install . into a new environment: {inst['install']:.1f} s (compiles the "
              "kernels)")
        print(f"first run after it: wall {inst['first']:.1f} s, CPU {inst['first_cpu']:.1f} s "
              f"(aim: at most 15 s before the first step starts); second run: wall "
              f"{inst['second']:.1f} s, CPU {inst['second_cpu']:.1f} s")
    with tempfile.TemporaryDirectory() as folder:
        cache = {} if quick else {"NUMBA_CACHE_DIR": str(Path(folder) / "nb")}
        cold = first_run(Path(folder), {**env, **cache})
        warm = cold if quick else first_run(Path(folder), {**env, **cache})
    own_before = cold["before"]
    own_after = cold["total_cpu"] - cold["wait_end"]
    children = cold["children"]
    jobs = [own_before, *children.values()]
    # the shortest a two-core machine can do the jobs before the wait in: the longest job,
    # or half their sum; then the run's own work after the wait
    idle = max(max(jobs), sum(jobs) / 2) + own_after
    compiled = ", ".join(f"{k} {v:.1f} s" for k, v in sorted(children.items()))
    print(f"first run, no compiled kernels: wall {cold['wall']:.1f} s; CPU: run {own_before:.1f} s "
          f"before the wait, background compilation {compiled}, run {own_after:.1f} s after; "
          f"on an idle 2-core machine about {idle:.1f} s")
    print(f"second run (kernels cached): wall {warm['wall']:.1f} s, CPU {warm['total_cpu']:.1f} s")
    startup = idle - warm["total_cpu"]
    print(f"start-up of the first run (idle estimate minus the second run): {startup:.1f} s "
          f"(aim 15 s)")


if __name__ == "__main__":
    main()

"""``python -m benchmark ARGV`` as a real process, without paying the interpreter's start and
the heavy imports (torch, pandas, SciPy, matplotlib: about 1.8 s) each time.

A zygote process imports the third-party libraries once and nothing of ours. Each command is a
fork of it that sets the environment, folder, ``sys.path`` (``PYTHONPATH``, the current folder
first, as ``python -m`` has it) and ``sys.argv`` the command would have had, then runs the
``benchmark`` package's ``__main__`` afresh, so ``benchmark.core.paths`` reads that command's
``SSL_BENCH_ROOT``. Its exit status, stdout and stderr come back as a
``subprocess.CompletedProcess``. The zygote never runs a torch operation, so it has no thread
pool for a fork to break. Run as a script, this file is the zygote.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

HEAVY = (
    "numpy",
    "pandas",
    "scipy.stats",
    "torch",
    "gymnasium",
    "pymunk",
    "cma",
    "threadpoolctl",
    "matplotlib.pyplot",
    "PIL.Image",
)
OURS = ("benchmark", "baselines", "examples")


def _serve() -> None:
    import importlib

    os.environ.setdefault("MPLBACKEND", "Agg")
    for name in HEAVY:
        importlib.import_module(name)
    base_path = [p for p in sys.path if p and Path(p).resolve() != Path(__file__).parent]
    reply = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)  # nothing the zygote prints may reach its reply stream
    for line in sys.stdin:
        request = json.loads(line)
        with tempfile.TemporaryDirectory() as folder:
            out, err = Path(folder, "out"), Path(folder, "err")
            pid = os.fork()
            if pid == 0:
                _child(request, out, err, base_path)
            _, status = os.waitpid(pid, 0)
            code = os.waitstatus_to_exitcode(status)
            answer = {"returncode": code, "stdout": out.read_text(), "stderr": err.read_text()}
        reply.write(json.dumps(answer) + "\n")
        reply.flush()


def _child(request: dict, out: Path, err: Path, base_path: list[str]) -> None:
    code = 1
    try:
        import runpy

        for name in [m for m in sys.modules if m.split(".")[0] in OURS]:
            del sys.modules[name]
        os.environ.clear()
        os.environ.update(request["env"])
        os.chdir(request["cwd"])
        extra = [p for p in request["env"].get("PYTHONPATH", "").split(os.pathsep) if p]
        sys.path[:] = [request["cwd"], *extra, *base_path]
        os.dup2(os.open(os.devnull, os.O_RDONLY), 0)  # as CI runs: no standard input
        for fd, path in ((1, out), (2, err)):
            os.dup2(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC), fd)
        sys.argv = ["benchmark", *request["argv"]]
        try:
            runpy.run_module("benchmark", run_name="__main__", alter_sys=True)
            code = 0
        except SystemExit as stop:
            code = stop.code if isinstance(stop.code, int) else (0 if stop.code is None else 1)
            if not isinstance(stop.code, int | None):
                print(stop.code, file=sys.stderr)
    except BaseException:
        import traceback

        traceback.print_exc()
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


class Zygote:
    """One per test process, started on first use."""

    def __init__(self) -> None:
        self.proc: subprocess.Popen | None = None

    def run(self, argv: list[str], env: dict[str, str], cwd: Path) -> subprocess.CompletedProcess:
        if self.proc is None or self.proc.poll() is not None:
            self.proc = subprocess.Popen(
                [sys.executable, __file__],
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                text=True,
                env={**os.environ, "PYTHONPATH": ""},
            )
        request = {"argv": [str(a) for a in argv], "env": dict(env), "cwd": str(cwd)}
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        answer = json.loads(self.proc.stdout.readline())
        args = [sys.executable, "-m", "benchmark", *argv]
        return subprocess.CompletedProcess(
            args, answer["returncode"], answer["stdout"], answer["stderr"]
        )

    def close(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.stdin.close()
            self.proc.wait(timeout=30)


if __name__ == "__main__":
    _serve()

"""A fork server for rows of CLI runs: one process imports pcrc's CLI and the modules its
commands import, once; then each request forks a child that runs ``main(argv)`` as the
``pcrc`` script does, with the request's environment, stdin from /dev/null and stdout and
stderr to files. The child is a process of its own (its own exit status, descriptors and
environment, rclpy not yet initialised), without the interpreter start and the imports that
cost each ``pcrc`` process about 0.5 s of CPU.

The server is single-threaded (a fork from a threaded process can inherit a held lock): it
reads one JSON request per line from stdin, answers ``{"id", "pid"}`` at the fork and
``{"id", "code"}`` when the child has exited, on stdout.
"""

from __future__ import annotations

import atexit
import contextlib
import importlib
import json
import os
import select
import subprocess
import sys
import tempfile
import threading
import traceback
from collections.abc import Mapping, Sequence
from concurrent.futures import Future
from pathlib import Path
from typing import IO, Any

__all__ = ["ForkServer"]


def _child(req: dict[str, Any], proto: int) -> None:
    """In the forked child: become the ``pcrc`` process; never returns."""
    code: object = 1
    argv, env, out, err = req["argv"], req["env"], req["out"], req["err"]
    try:
        os.close(proto)
        os.chdir(req["cwd"])
        os.environ.clear()
        os.environ.update(env)
        for fd, path, flags in (
            (0, os.devnull, os.O_RDONLY),
            (1, out, os.O_WRONLY | os.O_CREAT | os.O_TRUNC),
            (2, err, os.O_WRONLY | os.O_CREAT | os.O_TRUNC),
        ):
            f = os.open(path, flags, 0o600)
            os.dup2(f, fd)
            os.close(f)
        sys.argv = ["pcrc", *argv]
        from pcrc_nodes.cli.main import main

        try:
            raise SystemExit(main(argv))
        except SystemExit as e:  # what the interpreter does with sys.exit(main())
            if e.code is None or isinstance(e.code, int):
                code = e.code or 0
            else:
                print(e.code, file=sys.stderr)
                code = 1
        except BaseException:
            traceback.print_exc()
            code = 1
        atexit._run_exitfuncs()
    finally:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()
        os._exit(code if isinstance(code, int) else 1)


def serve(preload: Sequence[str]) -> None:
    """The server's loop (``python -m tests.helpers.forkserver MODULE...``)."""
    for name in ("pcrc_nodes.cli.main", *preload):
        importlib.import_module(name)
    proto = os.dup(1)  # answers go here; fd 1 stays the children's to replace
    os.dup2(os.open(os.devnull, os.O_WRONLY), 1)
    answers = os.fdopen(proto, "w", buffering=1)
    children: dict[int, int] = {}  # pid -> request id
    stdin = sys.stdin.buffer
    pending = b""
    open_ = True
    answers.write(json.dumps({"ready": True}) + "\n")
    while open_ or children:
        ready, _, _ = select.select([stdin] if open_ else [], [], [], 0.01)
        if ready:
            chunk = os.read(stdin.fileno(), 65536)
            open_ = bool(chunk)
            pending += chunk
            while b"\n" in pending:
                line, pending = pending.split(b"\n", 1)
                req = json.loads(line)
                sys.stdout.flush()
                sys.stderr.flush()
                pid = os.fork()
                if pid == 0:
                    _child(req, proto)
                children[pid] = req["id"]
                answers.write(json.dumps({"id": req["id"], "pid": pid}) + "\n")
        while children:
            pid, status = os.waitpid(-1, os.WNOHANG)
            if pid == 0:
                break
            rid = children.pop(pid)
            answers.write(json.dumps({"id": rid, "code": os.waitstatus_to_exitcode(status)}) + "\n")


class ForkServer:
    """The test's side: :meth:`run` may be called from several threads at once."""

    def __init__(self, preload: Sequence[str] = (), env: Mapping[str, str] | None = None) -> None:
        self._dir = tempfile.TemporaryDirectory(prefix="pcrc-fork-")
        self._proc = subprocess.Popen(
            [sys.executable, "-m", "tests.helpers.forkserver", *preload],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            env=dict(env if env is not None else os.environ),
            cwd=Path(__file__).resolve().parents[2],
        )
        assert self._proc.stdout is not None and self._proc.stdin is not None
        self._in: IO[str] = self._proc.stdin
        self._out: IO[str] = self._proc.stdout
        first = self._out.readline()
        if not first:
            raise RuntimeError(f"the fork server did not start (exit {self._proc.wait()})")
        self._lock = threading.Lock()
        self._next = 0
        self._waiting: dict[int, tuple[Future[int], Future[int]]] = {}
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self._out:
            msg = json.loads(line)
            pid_f, code_f = self._waiting[msg["id"]]
            if "pid" in msg:
                pid_f.set_result(msg["pid"])
            else:
                code_f.set_result(msg["code"])
        for pid_f, code_f in list(self._waiting.values()):
            for f in (pid_f, code_f):
                if not f.done():
                    f.set_exception(RuntimeError("the fork server ended"))

    def run(
        self, args: Sequence[str], *, env: Mapping[str, str], timeout: float
    ) -> subprocess.CompletedProcess[str]:
        """Run ``pcrc ARGS`` in a forked child; killed (and the timeout raised) after
        ``timeout`` s, as ``subprocess.run`` does."""
        pid_f: Future[int] = Future()
        code_f: Future[int] = Future()
        with self._lock:
            rid = self._next
            self._next += 1
            self._waiting[rid] = (pid_f, code_f)
            out, err = (str(Path(self._dir.name) / f"{rid}.{s}") for s in ("out", "err"))
            req = {"id": rid, "argv": list(args), "env": dict(env), "out": out, "err": err}
            req["cwd"] = str(Path.cwd())
            self._in.write(json.dumps(req) + "\n")
            self._in.flush()
        pid = pid_f.result(timeout=30.0)
        try:
            code = code_f.result(timeout=timeout)
        except TimeoutError:
            os.kill(pid, 9)
            raise subprocess.TimeoutExpired(["pcrc", *args], timeout) from None
        text = [Path(p).read_text(encoding="utf-8", errors="replace") for p in (out, err)]
        return subprocess.CompletedProcess(["pcrc", *args], code, text[0], text[1])

    def close(self) -> None:
        """End the server once its children have exited."""
        self._in.close()
        try:
            self._proc.wait(timeout=60.0)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()
        self._reader.join(timeout=5.0)
        self._dir.cleanup()

    def __enter__(self) -> ForkServer:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


if __name__ == "__main__":
    serve(sys.argv[1:])

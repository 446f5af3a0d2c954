"""The sandbox worker: run by path as ``python -I -S grail/sandbox/worker.py`` by :mod:`grail.sandbox.runner`.

It never runs program code itself, so what it sends to GRAIL can be trusted. For each call it
forks a child that closes every descriptor it inherited, drops to ``nobody`` (when the worker
runs as root), sets its resource limits, installs the audit hook and only then runs the program's
top-level code and the call. The child reports on pipes made for that call alone; the worker
fixes the call's deadline when it forks the child, kills the child when it passes it, checks and
bounds what came back, and sends GRAIL one line per call. A program can therefore only say
something about its own call, and even that is checked (types, sizes, verdict names).

Standard library only, and it must not import grail (it runs in ``-I -S`` mode, in an empty
environment, in the sandbox's own folder). Protocol: the request as JSON on stdin; on stdout (a socket,
which no other process can reopen through /proc) one JSON line per event: ``{"kind": "call", ...}`` per
call, ``{"kind": "load", ...}`` instead when the program does not compile, or when two calls in a row
failed in its top-level code (then no further calls run), ``{"kind": "fatal", ...}`` when the sandbox
itself cannot be set up (never caused by program code: the child reports its set-up on a pipe,
"ready" or why not, before the program runs; whatever is appended later is ignored).
"""

import builtins
import io
import json
import linecache
import os
import resource
import selectors
import signal
import sys
import time
import traceback

VERDICTS = ("ok", "syntax_error", "exception", "timeout", "memory", "output_limit", "bad_output", "blocked", "crashed")
KEPT = 4000  # characters of printed text and traceback kept per call
# Descriptors of a child: 0 /dev/null, 1 and 2 its printed output, then the call's own pipes.
RESULT_FD, VIOLATION_FD, READY_FD = 3, 4, 5


def main():
    request = json.loads(sys.stdin.buffer.read().decode("utf-8"))
    null = os.open(os.devnull, os.O_RDONLY)
    os.dup2(null, 0)
    os.close(null)
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # GRAIL went away: stop at once
    for name in request["allowed"]:
        __import__(name)
    parent = os.getppid()
    code = request["code"]
    linecache.cache["program.py"] = (len(code), None, code.splitlines(True), "program.py")
    try:
        compiled = compile(code, "program.py", "exec")
    except (SyntaxError, ValueError) as exc:
        send({"kind": "load", "verdict": "syntax_error", "error": describe(exc),
              "traceback": "".join(traceback.format_exception_only(type(exc), exc))})
        return
    calls = request.pop("calls")
    failed_to_load = None  # the verdict of the last call whose child says the program's top level failed
    for index, args in enumerate(calls):
        calls[index] = None  # free each input once it is used
        if os.getppid() != parent:
            return  # GRAIL was killed: nobody reads the results
        record = run_call(request, compiled, args)
        loaded = record.pop("phase", "call") != "load" or record["verdict"] == "ok"
        if not loaded and failed_to_load == record["verdict"]:
            # two calls in a row: the program does not load (a child's word alone fails only its own call,
            # so one that forges a load failure cannot fail the others)
            send({"kind": "load", **record})
            return
        failed_to_load = None if loaded else record["verdict"]
        send({"kind": "call", **record})


def send(record):
    os.write(1, (json.dumps(record) + "\n").encode("utf-8"))


# ------------------------------------------------------------------------------------------
# The worker's side of one call


def run_call(request, compiled, args):
    """Fork a child for one call, watch it until it ends or its deadline passes, judge what it sent."""
    pipes = {name: os.pipe() for name in ("out", "result", "violation", "ready")}
    os.set_blocking(pipes["violation"][1], False)  # a guard flood is dropped, never blocks the child
    limit = float(request["time_limit_s"])
    started = time.monotonic()
    deadline = started + limit + float(request["kill_grace_s"])  # fixed here; nothing the child does moves it
    pid = os.fork()
    if pid == 0:
        child(request, compiled, args, pipes)  # never returns
    for _, write_end in pipes.values():
        os.close(write_end)
    cap = int(request["max_output_bytes"])
    seen = watch(pid, {name: read_end for name, (read_end, _) in pipes.items()}, deadline, cap)
    record = judge(seen, request, time.monotonic() - started)
    record["printed"] = seen["out"][:KEPT * 4].decode("utf-8", "replace")[:KEPT]
    return record


def watch(pid, readers, deadline, cap):
    """Read the child's pipes until all are closed or the deadline passes; then kill and reap it."""
    caps = {"out": cap, "result": cap + 64 * 1024, "violation": 64 * 1024, "ready": 64 * 1024}
    seen = {name: b"" for name in readers}
    seen.update(totals={name: 0 for name in readers}, stopped=None, status=None)
    selector = selectors.DefaultSelector()
    for name, fd in readers.items():
        selector.register(fd, selectors.EVENT_READ, name)
    while selector.get_map():
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            seen["stopped"] = "timeout"
            break
        for key, _ in selector.select(timeout=remaining):
            chunk = os.read(key.fd, 1 << 16)
            if not chunk:
                selector.unregister(key.fd)
                continue
            name = key.data
            seen["totals"][name] += len(chunk)
            if len(seen[name]) < caps[name]:
                seen[name] += chunk[:caps[name] - len(seen[name])]
            if seen["totals"][name] > caps[name] and name in ("out", "result"):
                seen["stopped"] = name + "_limit"
        if seen["stopped"]:
            break
    selector.close()
    for fd in readers.values():
        os.close(fd)
    ended, status = os.waitpid(pid, os.WNOHANG)
    if not ended and not seen["stopped"]:  # every pipe closed: a process that exits closes them just before
        for _ in range(20):
            time.sleep(0.01)
            ended, status = os.waitpid(pid, os.WNOHANG)
            if ended:
                break
    if not ended:
        seen["killed_here"] = not seen["stopped"]  # it closed every pipe and went on: stopped by the worker
        try:
            os.kill(pid, signal.SIGKILL)  # whatever it still does (e.g. a thread the program started)
        except ProcessLookupError:
            pass
        status = os.waitpid(pid, 0)[1]
    seen["status"] = status
    return seen


def judge(seen, request, elapsed):
    """The call's record from what the child sent, checked; the verdicts only the worker can give first."""
    limit, cap = float(request["time_limit_s"]), int(request["max_output_bytes"])
    if seen["ready"] and not seen["ready"].startswith(b"ready"):  # written before any program code ran
        send({"kind": "fatal", "error": seen["ready"].decode("utf-8", "replace")[:2000]})
        os._exit(3)
    violations = [json_line(line) for line in seen["violation"].splitlines()[:50]]
    violations = [v for v in violations if isinstance(v, dict) and isinstance(v.get("what"), str)]
    record = {"time_s": elapsed}
    if seen["stopped"] == "timeout":
        record.update(verdict="timeout", error=f"the call did not finish within {limit:g} s (the process was stopped)")
    elif seen["stopped"] == "out_limit":
        record.update(verdict="output_limit", error=f"the program printed more than {cap} bytes")
    elif seen["stopped"] == "result_limit":
        record.update(verdict="output_limit", error=f"the returned value is more than {cap} bytes of JSON")
    elif not seen["result"]:
        record.update(death(seen["status"], seen["out"], request, seen.get("killed_here", False)))
    else:
        record.update(checked(seen["result"], request))
    if violations:
        record.update(verdict="blocked", error="; ".join(v["what"][:300] for v in violations[:3]))
        record.pop("value", None)
    return record


def checked(raw, request):
    """The child's result, if it is exactly one well-formed record; what the program wrote is never trusted."""
    lines = raw.rstrip(b"\n").split(b"\n")
    result = json_line(lines[0]) if len(lines) == 1 else None
    if not (isinstance(result, dict) and result.get("verdict") in VERDICTS and result.get("phase") in ("load", "call")):
        return {"verdict": "bad_output", "error": "the call's result channel held something other than one result "
                                                  "(the program wrote to it)"}
    record = {"verdict": result["verdict"], "phase": result["phase"]}
    for name, size in (("error", 2000), ("traceback", KEPT)):
        if isinstance(result.get(name), str):
            record[name] = result[name][:size]
    if record["verdict"] != "ok":
        return record
    problem = shape_problem(result.get("value"), request["returns"], request["function"], request["max_item_chars"])
    if problem:
        return {"verdict": "bad_output", "error": problem, "phase": "call"}
    record["value"] = result.get("value")
    return record


def shape_problem(value, returns, function, max_item_chars):
    """Why value is not what the call must return, or None."""
    if returns != "list_of_str":
        return None
    if type(value) is not list:
        return f"{function} returned a {type(value).__name__}, not a list of strings"
    for i, item in enumerate(value):
        if type(item) is not str:
            return (f"item {i} of the list {function} returned is {repr(item)[:60]} "
                    f"(of type {type(item).__name__}), not a string")
        if len(item) > max_item_chars:
            return f"item {i} of the list {function} returned is {len(item)} characters long; at most {max_item_chars}"
    return None


def death(status, printed, request, killed_here=False):
    """Why the child ended without a result: a signal, a limit or a crash."""
    tail = " ".join(printed[-2000:].decode("utf-8", "replace").split())[-300:]
    if killed_here:
        return {"verdict": "crashed", "error": "the program closed its output and result channels and went on "
                                               "without a result (the sandbox stopped it)"}
    if os.WIFSIGNALED(status):
        number = os.WTERMSIG(status)
        name = signal.Signals(number).name if number in signal.valid_signals() else str(number)
        if number == signal.SIGXCPU:
            return {"verdict": "timeout", "error": "the process used up its CPU-time limit (SIGXCPU)"}
        if number == signal.SIGKILL:
            return {"verdict": "memory", "error": f"the process was killed (SIGKILL), most likely out of memory "
                                                  f"(limit {request['memory_mb']} MB)"}
        return {"verdict": "crashed", "error": f"the process was killed by {name}" + (f": {tail}" if tail else "")}
    if b"MemoryError" in printed[-2000:]:
        return {"verdict": "memory", "error": f"the process ran out of memory (limit {request['memory_mb']} MB)"}
    return {"verdict": "crashed", "error": f"the process exited with code {os.WEXITSTATUS(status)} without a result"
                                           + (f": {tail}" if tail else "")}


def json_line(line):
    try:
        return json.loads(line)
    except (ValueError, UnicodeDecodeError, RecursionError):
        return None


# ------------------------------------------------------------------------------------------
# The child: set itself up (trusted), close the set-up pipe, then run the program


def child(request, compiled, args, pipes):
    try:
        null = os.open(os.devnull, os.O_RDONLY)
        wanted = [null, pipes["out"][1], pipes["out"][1], pipes["result"][1], pipes["violation"][1],
                  pipes["ready"][1]]
        # Every descriptor below the ones just made is in use, so these copies land above 5 and no
        # dup2 below overwrites one that is still to be moved.
        moved = [os.dup(fd) for fd in wanted]
        for target, fd in enumerate(moved):
            os.dup2(fd, target)
        os.closerange(READY_FD + 1, resource.getrlimit(resource.RLIMIT_NOFILE)[0])  # GRAIL's pipe included
        if request["drop_to"] is not None:
            os.setgroups([])
            os.setgid(request["drop_to"])
            os.setuid(request["drop_to"])
        cpu = int(request["cpu_s"])
        for what, value in ((resource.RLIMIT_CPU, (cpu, cpu + 1)),
                            (resource.RLIMIT_AS, (request["memory_mb"] << 20,) * 2),
                            (resource.RLIMIT_FSIZE, (request["file_size_bytes"],) * 2),
                            (resource.RLIMIT_NPROC, (0, 0)),
                            (resource.RLIMIT_NOFILE, (request["max_open_files"],) * 2),
                            (resource.RLIMIT_CORE, (0, 0))):
            resource.setrlimit(what, value)
        if request["guard"]:
            sys.addaudithook(make_guard(os.getcwd(), frozenset(request["allowed"])))
        stream = io.TextIOWrapper(io.FileIO(1, "w", closefd=False), encoding="utf-8", errors="replace",
                                  line_buffering=True, write_through=True)
        sys.stdout = sys.stderr = sys.__stdout__ = sys.__stderr__ = stream
        sys.stdin = sys.__stdin__ = io.TextIOWrapper(io.FileIO(0, "r", closefd=False))
    except BaseException as exc:
        os.write(READY_FD, f"the sandbox could not set up a call: {type(exc).__name__}: {exc}".encode())
        os._exit(3)
    os.write(READY_FD, b"ready")
    os.close(READY_FD)  # from here on, program code runs
    encode = json.dumps  # taken before the program could replace it (the worker checks the result anyway)
    record = run_program(request, compiled, args)
    try:
        os.write(RESULT_FD, (encode(record) + "\n").encode("utf-8"))
    except BaseException as exc:  # e.g. a value JSON cannot encode slipped through, or no memory left
        os.write(RESULT_FD, (encode({"phase": "call", "verdict": "bad_output", "error": describe(exc)}) + "\n")
                 .encode("utf-8"))
    os._exit(0)


class Stop(BaseException):
    """Raised in the program when its time is up (BaseException: 'except Exception' does not stop it)."""


def run_program(request, compiled, args):
    """Load the program and make the call, under the call's time limit; the record the child sends."""
    function, returns = request["function"], request["returns"]
    phase = ["load"]

    def on_alarm(signum, frame):
        raise Stop()
    signal.signal(signal.SIGALRM, on_alarm)
    namespace = {"__name__": "program", "__builtins__": builtins}
    try:
        try:
            signal.setitimer(signal.ITIMER_REAL, float(request["time_limit_s"]), 0.05)
            exec(compiled, namespace)
            if not callable(namespace.get(function)):
                return {"phase": "load", "verdict": "exception", "error": f"the program defines no function {function}()"}
            phase[0] = "call"
            value = namespace[function](*args)
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
    except Stop as exc:
        return {"phase": phase[0], "verdict": "timeout", "traceback": program_traceback(exc.__traceback__),
                "error": f"did not return within {request['time_limit_s']:g} s"}
    except MemoryError as exc:
        return {"phase": phase[0], "verdict": "memory", "traceback": program_traceback(exc.__traceback__),
                "error": f"MemoryError (the memory limit is {request['memory_mb']} MB)"}
    except BaseException as exc:
        return {"phase": phase[0], "verdict": "exception", "error": describe(exc),
                "traceback": program_traceback(exc.__traceback__)}
    try:
        return {"phase": "call", "verdict": "ok", "value": strict_json(value) if returns == "json" else value}
    except (ValueError, RecursionError) as exc:
        return {"phase": "call", "verdict": "bad_output", "error": str(exc)}


def strict_json(value, depth=0):
    """A copy of value made of exact JSON types only (no program code runs while it is encoded)."""
    if depth > 100:
        raise ValueError("nested more than 100 levels deep")
    kind = type(value)
    if value is None or kind in (bool, int, str):
        return value
    if kind is float:
        if value != value or value in (float("inf"), float("-inf")):
            raise ValueError("contains a NaN or infinite number")
        return value
    if kind in (list, tuple):
        return [strict_json(v, depth + 1) for v in value]
    if kind is dict:
        if any(type(k) is not str for k in value):
            raise ValueError("has a dict key that is not a string")
        return {k: strict_json(v, depth + 1) for k, v in value.items()}
    raise ValueError(f"contains a {kind.__name__}, which is not JSON data")


def make_guard(workdir, allowed):
    """The audit hook: refuses what a planner never needs, and reports each refusal to the worker at once."""
    root = os.path.realpath(workdir)
    readable = ("/dev/null", "/dev/urandom")
    deny = {"os.system", "os.exec", "os.posix_spawn", "os.spawn", "os.fork", "os.forkpty", "os.kill", "os.killpg",
            "subprocess.Popen", "pty.spawn", "os.startfile", "webbrowser.open", "resource.setrlimit",
            "resource.prlimit", "os.setuid", "os.setgid", "os.setreuid", "os.setregid", "os.setresuid",
            "sys.remote_exec", "cpython.remote_debugger_script"}
    deny_prefix = ("socket.", "ctypes.", "_ctypes.", "mmap.", "winreg.", "msvcrt.", "_winapi.")
    path_events = {"os.remove", "os.rename", "os.rmdir", "os.mkdir", "os.chmod", "os.chown", "os.link", "os.symlink",
                   "os.truncate", "os.utime", "os.chdir", "os.listdir", "os.scandir", "os.chflags", "os.lchflags",
                   "os.mkfifo", "os.mknod", "os.setxattr", "os.removexattr", "os.listxattr", "os.getxattr",
                   "os.walk", "os.fwalk", "glob.glob", "glob.glob/2", "shutil.copyfile", "shutil.copymode",
                   "shutil.copystat", "shutil.copytree", "shutil.rmtree", "shutil.move", "shutil.chown",
                   "shutil.make_archive", "shutil.unpack_archive", "tempfile.mkstemp", "tempfile.mkdtemp"}
    report = os.write  # taken now: the program may replace os.write later
    encode = json.dumps

    def inside(path):
        if path is None or isinstance(path, int):
            return True  # the current folder, or an already open descriptor
        try:
            text = os.fsdecode(path)
        except TypeError:
            return True  # not a path (e.g. a flag)
        full = os.path.realpath(os.path.join(os.getcwd(), text))
        return full == root or full.startswith(root + os.sep)

    def refuse(what, path=None):
        try:
            report(VIOLATION_FD, (encode({"what": what, "path": path}) + "\n").encode("utf-8"))
        except OSError:
            pass  # the pipe is full: the worker has seen enough refusals already
        raise PermissionError(f"sandbox: {what} is not allowed")

    def guard(event, args):
        if event == "open":
            path = args[0]
            if isinstance(path, (str, bytes)) and os.fsdecode(path) in readable:
                return
            if not inside(path):
                full = os.path.realpath(os.path.join(os.getcwd(), os.fsdecode(path)))
                refuse(f"opening {os.fsdecode(path)!r} (outside the working folder)", full)
        elif event == "import":
            name = str(args[0])
            if name.split(".")[0] not in allowed and name not in sys.modules:
                refuse(f"importing {name} (available modules: {', '.join(sorted(allowed))})")
        elif event in deny or event.startswith(deny_prefix):
            refuse(f"{event}")
        elif event in path_events:
            for arg in args:
                if isinstance(arg, (str, bytes, os.PathLike)) and not inside(arg):
                    refuse(f"{event} on {os.fsdecode(arg)!r} (outside the working folder)")
    return guard


def program_traceback(tb):
    frames = [f for f in traceback.StackSummary.extract(traceback.walk_tb(tb), lookup_lines=False)
              if f.filename == "program.py"]
    return "".join(traceback.StackSummary.from_list(frames).format()[-20:])


def describe(exc):
    """The exception in one line."""
    if isinstance(exc, SyntaxError):
        return f"{type(exc).__name__}: {exc.msg} (program.py, line {exc.lineno})"
    lines = traceback.format_exception_only(type(exc), exc)
    return " ".join(lines[-1].split()) if lines else type(exc).__name__


if __name__ == "__main__":
    main()

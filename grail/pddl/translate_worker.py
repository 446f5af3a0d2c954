"""A long-lived Fast Downward translator process: one Python start-up for many translations.

Run by path (``python -I translate_worker.py <fast-downward bin folder> <memory MB>``), never
imported by GRAIL. It reads one JSON request per line on stdin (``{"cwd": folder, "domain": name,
"problem": name, "sas": name, "time_limit_s": CPU seconds, "grounder": "grail" or "fast_downward",
"grounder_bound": bindings}``),
runs Fast Downward's own translator on it in this process (with GRAIL's grounder,
:mod:`grail.pddl.strips_grounder`, in place of the translator's instantiation for the tasks it
covers within its bound, unless ``"grounder"`` is ``"fast_downward"``), and answers one JSON
line (``{"code": exit code, "output": what the translator printed}``) with the exit codes of
Fast Downward's driver (30 critical error, 31 input error, 20 out of memory). The translator's
start-up (Python, its modules) is most of a small task's cost, which is why it is paid once here.
A request without ``"domain"`` only searches its ``"sas"`` file (a task translated before, or
reduced by GRAIL). A request with ``"search"`` (the fields of :class:`fd_components.SearchCall`) also runs the search
binary on the translated task, from this small process, with
:func:`grail.pddl.fd_components.search` (imported from this folder), and answers a second line
(``{"code", "stdout", "stderr"}``, or ``{"killed": true}`` at its wall-clock backstop): one
round trip per problem, and no fork of GRAIL's large process per search.
Each request gets its own CPU-time limit (a SIGXCPU ends it with code 21, as the driver's
limit would); the parent's wall-clock backstop kills the whole process.
"""

import contextlib
import gc
import io
import json
import os
import math
import resource
import signal
import sys
import traceback
from pathlib import Path


GAVE_UP = "GRAIL's grounder gave up"  # grail.pddl.fast_downward logs the translator's line that starts so


class OutOfTime(BaseException):
    """Raised by SIGXCPU: this request used up its CPU time (the driver's translate time limit)."""


def _out_of_time(signum, frame):
    raise OutOfTime()


def _cpu_used() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def main() -> None:
    bin_folder, memory_mb = sys.argv[1], int(sys.argv[2])
    sys.path.insert(0, bin_folder)
    limit = memory_mb * 1024 * 1024
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    gc.disable()  # the translator's modules live as long as this process: frozen below, never scanned again
    from fast_downward.translate import normalize, options, pddl_parser, timers  # noqa: F401 (imported once)
    from fast_downward.translate import main as translator

    gc.freeze()  # (as grail.infra.startup does; this file imports nothing of GRAIL's): ~7% less CPU a translation
    gc.enable()

    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # for fd_components (stdlib only), see _search

    signal.signal(signal.SIGXCPU, _out_of_time)
    arguments = options.get_arg_parser()  # the translator's own parser of its arguments, built once
    reply = sys.stdout
    for line in sys.stdin:
        request = json.loads(line)
        os.chdir(request["cwd"])  # the translator's messages name the files as given: relative, not /tmp/...
        if "domain" not in request:  # a task translated before (or reduced): search it only
            _search(request, reply)
            continue
        printed = io.StringIO()
        code = 0
        soft = math.ceil(_cpu_used() + float(request["time_limit_s"]))
        resource.setrlimit(resource.RLIMIT_CPU, (soft, resource.RLIM_INFINITY))
        with contextlib.redirect_stdout(printed), contextlib.redirect_stderr(printed):
            try:
                # (what options.set_options does, without building its argparse parser per request)
                options.options = arguments.parse_args([request["domain"], request["problem"], "--sas-file",
                                                        request["sas"]])
                if request.get("grounder", "grail") == "grail":
                    _translate(request["domain"], request["problem"], request["sas"], int(request["grounder_bound"]))
                else:
                    translator.main()
            except pddl_parser.ParseError as error:
                print(error)
                code = 31
            except SystemExit as stop:  # the translator exits for an unsolvable task (10) and its own errors
                code = stop.code if isinstance(stop.code, int) else 30
            except OutOfTime:
                print("Translator hit the time limit")
                code = 21
            except MemoryError:
                print("Translator ran out of memory")
                code = 20
            except Exception:  # noqa: BLE001 - the translator's own crash is a result, reported as the driver does
                traceback.print_exc(file=printed)
                code = 30
        resource.setrlimit(resource.RLIMIT_CPU, (resource.RLIM_INFINITY, resource.RLIM_INFINITY))
        reply.write(json.dumps({"code": code, "output": printed.getvalue()}) + "\n")
        reply.flush()
        if code == 0 and "search" in request:
            _search(request, reply)


def _translate(domain: str, problem: str, sas: str, bound: int) -> None:
    """Fast Downward's translator (the steps of its ``main``), with GRAIL's grounder after the
    normalization for the tasks it covers within ``bound`` bindings; the translator's own
    instantiation for the others."""
    from fast_downward.translate import main as translator
    from fast_downward.translate import normalize, pddl_parser, timers

    import strips_grounder

    timer = timers.Timer()
    with timers.timing("Parsing", True):
        task = pddl_parser.open(domain_filename=domain, problem_filename=problem)
    with timers.timing("Normalizing task"):
        normalize.normalize(task)
    with timers.timing("Grounding with GRAIL's STRIPS grounder", block=True):
        try:
            grounded = strips_grounder.sas_text(task, bound)
        except strips_grounder.OverBound as error:
            print(f"{GAVE_UP}: {error}; Fast Downward's translator grounds it")
            grounded = None
        except Exception as error:  # noqa: BLE001 - a gap in GRAIL's grounder must not cost the user the task
            print(f"GRAIL's grounder failed ({type(error).__name__}: {error}); Fast Downward's translator grounds it")
            grounded = None
    if grounded is None:
        sas_task = translator.pddl_to_sas(task)
        translator.dump_statistics(sas_task)
        with timers.timing("Writing output"):
            with open(sas, "w") as output:
                sas_task.output(output)
    else:
        print(f"Translator variables: {grounded.variables}")
        print(f"Translator operators: {grounded.operators}")
        with timers.timing("Writing output"):
            Path(sas).write_text(grounded.text)
    print("Done! %s" % timer)


def _search(request: dict, reply) -> None:
    """Run the search binary on the request's SAS file and answer one line (its search() is the one GRAIL wrote)."""
    import fd_components

    call = request["search"]
    outcome = fd_components.search(Path(call["binary"]), call["search_string"], Path(request["sas"]).absolute(),
                                   call["time_limit_s"], call["memory_mb"], call["backstop_s"])
    answer = {"killed": True} if outcome is None else {"code": outcome.code, "stdout": outcome.stdout,
                                                       "stderr": outcome.stderr}
    reply.write(json.dumps(answer) + "\n")
    reply.flush()


if __name__ == "__main__":
    main()

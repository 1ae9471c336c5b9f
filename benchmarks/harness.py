"""What every benchmark script shares: timing, the common arguments, the JSON.

A script times its algorithm and the floor or peer it is compared with *in
the same run*, repetitions interleaved so that all see the same machine
load, and prints one JSON object (``benchmarks/run.py`` collects them)::

    from harness import interleaved, medians, parser, report, timed

    args = parser(__doc__, repeat=5).parse_args()
    seconds, faces = timed(lambda: cocone.cocone(points))        # one call
    times = interleaved({"ours": ours, "floor": floor}, args.repeat)
    med = medians(times)                                         # name -> s
    report({"benchmark": "cocone", "ratio": med["ours"] / med["floor"],
            **med}, save=args.save and SAVED)

:func:`report` adds the machine the numbers were measured on (CPU, cores,
memory, load, Python) under ``"machine"``, turns NumPy scalars and arrays
into plain JSON, prints the object and, given a path, also writes it there.
Scripts are run as ``python benchmarks/bench_x.py`` (their folder is then on
``sys.path``, so ``import harness`` works); ``run.py`` does the same.
"""

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

__all__ = ["timed", "interleaved", "medians", "parser", "machine", "report", "to_json"]


def timed(func, *args, **kwargs):
    """Call ``func(*args, **kwargs)`` once; ``(wall seconds, its result)``.

    The CPU seconds of the same call (all threads of the process) are left
    in ``timed.cpu``, for scripts that report how parallel a step is.
    """
    start, cpu = time.perf_counter(), time.process_time()
    result = func(*args, **kwargs)
    seconds = time.perf_counter() - start
    timed.cpu = time.process_time() - cpu
    return seconds, result


timed.cpu = None


def interleaved(calls, repeat):
    """Time each of ``calls`` (name -> function of no arguments) ``repeat`` times.

    Round by round, every call once per round in the order given, so a
    change of machine load affects all of them alike. Returns name -> list
    of ``repeat`` wall-clock seconds (take :func:`medians`).
    """
    if repeat < 1:
        raise ValueError(f"repeat must be at least 1, got {repeat}")
    times = {name: [] for name in calls}
    for _ in range(repeat):
        for name, func in calls.items():
            times[name].append(timed(func)[0])
    return times


def medians(times):
    """name -> median of its list of seconds (names with no times left out)."""
    return {name: statistics.median(values) for name, values in times.items() if values}


def _repeat_count(text):
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"--repeat must be at least 1, got {value}")
    return value


def parser(doc, *, repeat=None, quick=False, save=None):
    """An ``argparse`` parser with the arguments the scripts share.

    Parameters
    ----------
    doc : str
        The script's docstring; its first line describes the script.
    repeat : int, optional
        Add ``--repeat N`` (timed repetitions, at least 1) with this default.
    quick : bool, optional
        Add ``--quick`` (small inputs: a smoke test whose timings mean nothing).
    save : pathlib.Path, optional
        Add ``--save`` (also write the JSON to this file).

    Returns
    -------
    argparse.ArgumentParser
        Add the script's own arguments, then ``parse_args()``.
    """
    description = doc.strip().splitlines()[0] if doc and doc.strip() else None
    result = argparse.ArgumentParser(description=description)
    if repeat is not None:
        result.add_argument("--repeat", type=_repeat_count, default=repeat,
                            help=f"timed repetitions of each (default {repeat})")
    if quick:
        result.add_argument("--quick", action="store_true",
                            help="small inputs: a smoke test, the timings mean nothing")
    if save is not None:
        result.add_argument("--save", action="store_true", help=f"also write {save}")
    return result


def machine():
    """What the numbers were measured on: platform, Python, CPU, cores, memory, load."""
    info = {"platform": platform.platform(), "python": platform.python_version(),
            "cores": os.cpu_count(), "cpu": platform.processor() or None}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                info["cpu"] = line.split(":", 1)[1].strip()
                break
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                info["memory_gib"] = round(int(line.split()[1]) / 2**20, 1)
                break
        info["load_average"] = list(os.getloadavg())
    except OSError:
        pass
    return info


def to_json(value):
    """``json.dumps`` ``default=``: NumPy scalars and arrays as plain Python."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def report(result, *, save=None, indent=2):
    """Print ``result`` as one JSON object, with ``"machine"`` added; return the text.

    Parameters
    ----------
    result : dict
        The script's numbers. A ``"machine"`` key already there is kept.
    save : pathlib.Path or str, optional
        Also write the JSON (and a final newline) to this file, creating its
        folder. Falsy (None, False): print only.
    indent : int or None, optional
    """
    result = {**result, "machine": result.get("machine") or machine()}
    text = json.dumps(result, indent=indent, default=to_json)
    if save:
        save = Path(save)
        save.parent.mkdir(parents=True, exist_ok=True)
        save.write_text(text + "\n")
    print(text)
    return text

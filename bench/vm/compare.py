#!/usr/bin/env python3
"""Interleaved timing of krcell binaries and Lua 5.4 on the interpreter benchmark.

    bench/vm/compare.py [-n RUNS] KRCELL [KRCELL ...]

Starts every given krcell (`run --fast --no-persist bench/vm/vmbench.src`) and then
`lua5.4 bench/vm/vmbench.lua` in turn, RUNS times (default 21), so that all of them see the
same machine load. Prints the median and the fastest user CPU time of each and its ratio to
Lua's. The user time is read from getrusage (microseconds), not from /usr/bin/time (10 ms).
"""
import argparse
import resource
import shutil
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def user_time(cmd):
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - before


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", "--runs", type=int, default=21)
    ap.add_argument("krcell", nargs="+")
    args = ap.parse_args()
    lua = shutil.which("lua5.4")
    if lua is None:
        sys.exit("compare.py: lua5.4 not installed")
    cmds = {k: [k, "run", "--fast", "--no-persist", str(HERE / "vmbench.src")] for k in args.krcell}
    cmds["lua5.4"] = [lua, str(HERE / "vmbench.lua")]
    times = {k: [] for k in cmds}
    for _ in range(args.runs):
        for name, cmd in cmds.items():
            times[name].append(user_time(cmd))
    lua_med = statistics.median(times["lua5.4"])
    lua_min = min(times["lua5.4"])
    print(f"vmbench, {args.runs} interleaved runs, user CPU time:")
    for name, t in times.items():
        med, low = statistics.median(t), min(t)
        print(f"  {name:40s} median {med:.3f} s  fastest {low:.3f} s  "
              f"ratio to Lua {med / lua_med:.2f} ({low / lua_min:.2f})")


if __name__ == "__main__":
    main()

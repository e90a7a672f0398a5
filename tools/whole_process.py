#!/usr/bin/env python3
"""Whole-process timing of several commands, interleaved.

Each round runs every command once, in the order given, so that the
noise of a shared machine falls on all of them alike. For each command
it prints the median and the minimum wall time and the median CPU time
(user + system, from wait4) over the rounds. This is how the README's
"Measurements" table is made.

    tools/whole_process.py --rounds 31 \\
        orig='/tmp/ray-orig/rayoracle /tmp/ray1.txt /tmp/o.tga' \\
        fast='target/release/vesaray render --tga /tmp/v.tga'

Commands are split like a shell would (shlex) but not run through one;
their output is discarded. A command that fails stops the run.
"""

import argparse
import os
import shlex
import statistics
import subprocess
import sys
import time


def run(argv):
    start = time.perf_counter()
    child = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - start
    err = child.stderr.read().decode(errors="replace")
    child.stderr.close()
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"{shlex.join(argv)} failed:\n{err}")
    return wall, usage.ru_utime + usage.ru_stime


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=15, help="rounds (default 15)")
    parser.add_argument("commands", nargs="+", metavar="NAME=COMMAND")
    args = parser.parse_args()
    commands = []
    for item in args.commands:
        name, sep, command = item.partition("=")
        if not sep or not name or not command.strip():
            parser.error(f"expected NAME=COMMAND, got {item!r}")
        commands.append((name, shlex.split(command)))
    times = {name: ([], []) for name, _ in commands}
    for _ in range(args.rounds):
        for name, argv in commands:
            wall, cpu = run(argv)
            times[name][0].append(wall)
            times[name][1].append(cpu)
    width = max(len(name) for name, _ in commands)
    print(f"{'command':<{width}}  wall median   wall min   cpu median  ({args.rounds} rounds)")
    for name, _ in commands:
        wall, cpu = times[name]
        print(
            f"{name:<{width}}  {1000 * statistics.median(wall):8.2f} ms"
            f"  {1000 * min(wall):6.2f} ms  {1000 * statistics.median(cpu):8.2f} ms"
        )


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""check_digin.py DUMP.json LATCH.log: every V[i] the KRL program read from $DIGIN2 is a value
the encoder simulator latched, never older than the previous read; exit 1 otherwise."""
import json
import sys

dump = json.load(open(sys.argv[1]))
latched = {int(x) for x in open(sys.argv[2]).read().split()}
values = dump["vars"]["V"]
ok = dump["status"] == "ended" and len(latched) > 3 and all(v is not None for v in values)
for i, v in enumerate(values):
    if v is None or v not in latched:
        print(f"krl digin: V[{i + 1}] = {v} was never latched")
        ok = False
    if i > 0 and v is not None and values[i - 1] is not None and v < values[i - 1]:
        print(f"krl digin: V[{i + 1}] = {v} is older than V[{i}] = {values[i - 1]}")
        ok = False
print(f"krl digin: {len(values)} reads {values}, {len(latched)} latches: {'ok' if ok else 'FAILED'}")
sys.exit(0 if ok else 1)

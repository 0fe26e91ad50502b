#!/usr/bin/python3
"""same_records.py RECORDED SIMULATED: the recorder's JSON lines equal the simulator's.

Compared as parsed values (the two print doubles in different but round-trip forms), record
by record; the simulator's closing records, after its last frame (CANCELLED (SHUTDOWN)
events, and the ends of eye contact the world's end brings), are not part of a recording.
"""
import json
import sys


def records(path):
    with open(path) as f:
        return [json.loads(line) for line in f]


recorded, simulated = records(sys.argv[1]), records(sys.argv[2])
while simulated and (simulated[-1].get("reason") == "SHUTDOWN" or
                     (simulated[-1].get("type") == "contact" and not simulated[-1]["started"])):
    simulated.pop()
for n, (a, b) in enumerate(zip(recorded, simulated), 1):
    if a != b:
        sys.exit(f"record {n} differs:\n  recorded:  {json.dumps(a)}\n  simulated: {json.dumps(b)}")
if len(recorded) != len(simulated):
    sys.exit(f"{len(recorded)} records recorded, {len(simulated)} simulated")
print(f"same {len(recorded)} records")

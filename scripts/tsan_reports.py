"""Counts a ThreadSanitizer log's reports: ours (both accesses made by our code, at the top
of their stacks) and the others (an access inside gRPC or its headers). Prints "ours others"."""
import re
import sys

ROOT = re.compile(r"/(server|bench|client_examples)/")
ACCESS = re.compile(r"of size \d+ at 0x[0-9a-f]+ by [^\n]*:\n\s+#0 ([^\n]*)")

text = open(sys.argv[1], errors="replace").read()
ours = others = 0
for report in text.split("WARNING: ThreadSanitizer")[1:]:
    tops = ACCESS.findall(report.split("SUMMARY:")[0])
    if len(tops) >= 2 and all(ROOT.search(t) and "/usr/include/" not in t for t in tops[:2]):
        ours += 1
        sys.stderr.write("ours:" + report.split("SUMMARY:")[0][:3000] + "\n")
    else:
        others += 1
print(ours, others)

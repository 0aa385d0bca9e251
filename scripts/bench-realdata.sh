#!/usr/bin/env bash
# Times a full diagnosis (lumped mode, forecasts on, as `pendulum diagnose FILE --lumped`) of every
# measured record in data/realdata, RUNS times each (default 5), and prints a markdown table:
# rows, cycles fitted, verdict, RMS before → after, noise, median and maximum wall time.
#
#   bash scripts/bench-realdata.sh            print the table
#   bash scripts/bench-realdata.sh --write    also replace the block between the bench-realdata
#                                             markers in docs/benchmarks.md
#   RUNS=9 bash scripts/bench-realdata.sh
#
# Medians of wall time on whatever machine runs it; the machine's load is printed beside them
# (two cores here: another build running doubles the figures).
set -euo pipefail
cd "$(dirname "$0")/.."
WRITE=0
[ "${1:-}" = "--write" ] && WRITE=1
RUNS="${RUNS:-5}"
cargo build --release --quiet
BIN=target/release/pendulum
OUT="$(mktemp -d)"
for f in data/realdata/*.csv; do
  name="$(basename "$f")"
  for i in $(seq "$RUNS"); do
    TIMEFORMAT="$name %R"
    { time "$BIN" diagnose "$f" --lumped --json > "$OUT/$name.json"; } 2>> "$OUT/times"
  done
done
TABLE="$(python3 - "$OUT" "$RUNS" <<'EOF'
import json, os, sys, statistics
out, runs = sys.argv[1], int(sys.argv[2])
times = {}
for line in open(os.path.join(out, "times")):
    n, t = line.split()
    times.setdefault(n, []).append(float(t))
load = os.getloadavg()[0]
print(f"| record | rows | model starts | verdict | RMS before → after | noise | median | max |")
print("|---|---|---|---|---|---|---|---|")
for n in sorted(times):
    d = json.load(open(os.path.join(out, n + ".json")))
    v = d["verdict"]
    eff = v["effect"] + (" + " + v["combined_with"] if v.get("combined_with") else "")
    after = v["rms_deg"] if v["rms_deg"] is not None else float("nan")
    ts = times[n]
    print(f"| `{n}` | {d['n']} fitted | {d['t_start_s']:.3f} s | {eff} ({v['confidence']}) | {v['baseline_rms_deg']:.3f}° → {after:.3f}° | {d['noise_deg']:.3f}° | {statistics.median(ts):.2f} s | {max(ts):.2f} s |")
print()
print(f"({runs} runs each, `bash scripts/bench-realdata.sh`, load average {load:.1f} on {os.cpu_count()} cores when it finished.)")
EOF
)"
echo "$TABLE"
if [ "$WRITE" = 1 ]; then
  python3 - "$TABLE" <<'EOF'
import re, sys
p = "docs/benchmarks.md"
s = open(p).read()
block = "<!-- bench-realdata:start -->\n" + sys.argv[1] + "\n<!-- bench-realdata:end -->"
if "<!-- bench-realdata:start -->" in s:
    s = re.sub(r"<!-- bench-realdata:start -->.*?<!-- bench-realdata:end -->", lambda m: block, s, flags=re.S)
else:
    s += "\n## Diagnosis of the measured records\n\n" + block + "\n"
open(p, "w").write(s)
EOF
fi
rm -rf "$OUT"

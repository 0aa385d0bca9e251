#!/usr/bin/env bash
# Runs every benchmark and rewrites the generated part of docs/benchmarks.md (machine, date,
# versions, medians and ratios, all from this one run). Not part of scripts/test.sh: it takes
# about 8–10 minutes on 2 cores (more on a cold machine: wasm-bindgen-cli, the page build, SciPy).
#
#   bash scripts/bench-report.sh            everything, then docs/benchmarks.md
#   bash scripts/bench-report.sh --no-page  skip the page's frame-time run (headless Chromium)
#
# Stages (each one's raw output is kept in $CARGO_TARGET_DIR/bench-report/):
#   1. set-up: scripts/setup.sh --web (wasm32 target, wasm-bindgen CLI, Chromium, npm packages) and
#      a Python venv with numpy + scipy (benches/requirements.txt) under
#      ${PENDULUM_TOOLS:-$HOME/.cache/pendulum-tools}/venv, each skipped when already present;
#   2. native: cargo bench --bench simulate, then --bench fit (which also writes the synthetic
#      record and this build's answers for the SciPy reference);
#   3. wasm: benches/wasm-harness built for wasm32-unknown-unknown, bound with
#      wasm-bindgen --target nodejs, timed in node (benches/wasm-harness/time.mjs);
#   4. SciPy: benches/scipy_reference.py on the same workloads and the same record;
#   5. the page: scripts/build-web.sh, then the page's own timing script tests/e2e/perf*.mjs when it
#      exists (headless Chromium); otherwise a placeholder row;
#   6. docs/benchmarks.md: the text between the bench-report markers is replaced, the rest kept.
# A stage that fails leaves a "not measured" row with the reason; the script then exits 1.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT="$PWD"

PAGE=1
for arg in "$@"; do
  case "$arg" in
    --no-page) PAGE=0 ;;
    -h|--help) sed -n '2,23p' "$0"; exit 0 ;;
    *) echo "bench-report.sh: unknown argument '$arg'" >&2; exit 2 ;;
  esac
done

export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
TOOLS="${PENDULUM_TOOLS:-$HOME/.cache/pendulum-tools}"
VENV="$TOOLS/venv"
OUT="$CARGO_TARGET_DIR/bench-report"
rm -rf "$OUT"
mkdir -p "$OUT"
: >"$OUT/failures.txt"

say() { echo "[bench-report] $*"; }
fail() { say "FAILED: $*"; echo "$*" >>"$OUT/failures.txt"; }
t_all=$SECONDS
date -u '+%Y-%m-%d %H:%M UTC' >"$OUT/date.txt"
cut -d' ' -f1-3 /proc/loadavg >"$OUT/load_before.txt"

# --- 1. set-up ------------------------------------------------------------------------------
say "set-up (scripts/setup.sh --web)"
if bash scripts/setup.sh --web >"$OUT/setup.log" 2>&1; then
  eval "$(bash scripts/setup.sh --web --print-env)"
else
  fail "set-up: scripts/setup.sh --web failed (see $OUT/setup.log)"
fi

want_versions="$(grep -E '^[a-z]+==' benches/requirements.txt | tr '\n' ' ')"
have_versions="$("$VENV/bin/python" -c 'import numpy, scipy; print(f"numpy=={numpy.__version__} scipy=={scipy.__version__} ")' 2>/dev/null || true)"
if [ "$have_versions" != "$want_versions" ]; then
  say "installing $want_versions into $VENV (from PyPI)"
  { [ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"; } &&
    "$VENV/bin/pip" install -q -r benches/requirements.txt >"$OUT/venv.log" 2>&1 ||
    fail "set-up: pip install -r benches/requirements.txt into $VENV failed (see $OUT/venv.log)"
fi

# --- 2. native ------------------------------------------------------------------------------
say "cargo bench --bench simulate"
cargo bench --bench simulate >"$OUT/simulate.txt" 2>"$OUT/simulate.err" || fail "native: cargo bench --bench simulate failed (see $OUT/simulate.err)"
say "cargo bench --bench fit"
PENDULUM_BENCH_OUT="$OUT" cargo bench --bench fit >"$OUT/fit.txt" 2>"$OUT/fit.err" || fail "native: cargo bench --bench fit failed (see $OUT/fit.err)"

# --- 3. wasm --------------------------------------------------------------------------------
say "wasm harness: build, wasm-bindgen --target nodejs, time in node"
WASM="$CARGO_TARGET_DIR/wasm32-unknown-unknown/release/pendulum_wasm_harness.wasm"
if cargo build --release --target wasm32-unknown-unknown --manifest-path benches/wasm-harness/Cargo.toml >"$OUT/wasm-build.log" 2>&1 &&
  wasm-bindgen --target nodejs --out-dir "$OUT/wasm-pkg" "$WASM" >>"$OUT/wasm-build.log" 2>&1; then
  node benches/wasm-harness/time.mjs "$OUT/wasm-pkg" 4 >"$OUT/wasm.json" 2>"$OUT/wasm.err" || fail "wasm: timing in node failed (see $OUT/wasm.err)"
else
  fail "wasm: build or wasm-bindgen failed (see $OUT/wasm-build.log)"
fi

# --- 4. SciPy -------------------------------------------------------------------------------
say "SciPy reference"
if [ -f "$OUT/record.csv" ]; then
  "$VENV/bin/python" benches/scipy_reference.py --record "$OUT/record.csv" --rust "$OUT/rust_reference.json" --budget 3 --out "$OUT/scipy.json" >/dev/null 2>"$OUT/scipy.err" ||
    fail "SciPy: benches/scipy_reference.py failed (see $OUT/scipy.err)"
else
  fail "SciPy: no record.csv (the fit bench did not run)"
fi

# --- 5. the page ----------------------------------------------------------------------------
PERF="$(ls tests/e2e/perf*.mjs 2>/dev/null | head -n 1 || true)"
if [ "$PAGE" = 0 ]; then
  echo "skipped (--no-page)" >"$OUT/page.skip"
elif [ -z "$PERF" ]; then
  echo "no page timing script yet (tests/e2e/perf*.mjs)" >"$OUT/page.skip"
else
  say "page: scripts/build-web.sh, then node $PERF"
  if bash scripts/build-web.sh >"$OUT/build-web.log" 2>&1; then
    node "$PERF" 10 7 7 >"$OUT/page.md" 2>"$OUT/page.err" || fail "page: node $PERF failed (see $OUT/page.err)"
    [ -f out/perf.json ] && cp out/perf.json "$OUT/page.json"
    echo "$PERF" >"$OUT/page.script"
  else
    fail "page: scripts/build-web.sh failed (see $OUT/build-web.log)"
  fi
fi

# --- 6. docs/benchmarks.md ------------------------------------------------------------------
cut -d' ' -f1-3 /proc/loadavg >"$OUT/load_after.txt"
echo "$((SECONDS - t_all))" >"$OUT/elapsed_s.txt"
{
  grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'
  nproc
  awk '/MemTotal/ { printf "%.1f GiB\n", $2 / 1048576 }' /proc/meminfo
  rustc -V
  node -v
  "$VENV/bin/python" -c 'import platform, numpy, scipy; print(f"Python {platform.python_version()}, numpy {numpy.__version__}, scipy {scipy.__version__}")' 2>/dev/null || echo "no SciPy venv"
  git rev-parse --short HEAD 2>/dev/null || echo unknown
  if [ -n "$(git status --porcelain --untracked-files=no -- src bindings benches Cargo.toml 2>/dev/null)" ]; then echo "with local changes"; else echo "clean"; fi
  if [ -n "${OPENBLAS_CORETYPE:-}" ]; then echo "OPENBLAS_CORETYPE=$OPENBLAS_CORETYPE"; else echo "OPENBLAS_CORETYPE unset"; fi
} >"$OUT/machine.txt"

say "writing docs/benchmarks.md"
python3 - "$OUT" "$CARGO_TARGET_DIR/criterion" docs/benchmarks.md <<'PY' || fail "report: generating docs/benchmarks.md failed"
import json, os, re, sys

out, crit, doc = sys.argv[1:4]
BEGIN, END = "<!-- bench-report:begin -->", "<!-- bench-report:end -->"

def read(name, default=None):
    try:
        with open(os.path.join(out, name)) as f:
            return f.read()
    except OSError:
        return default

def js(name):
    t = read(name)
    try:
        return json.loads(t) if t else None
    except ValueError:
        return None

def median_ms(bench_id):
    try:
        with open(os.path.join(crit, bench_id, "new", "estimates.json")) as f:
            return json.load(f)["median"]["point_estimate"] / 1e6
    except (OSError, KeyError, ValueError):
        return None

def ms(x):
    if x is None:
        return "not measured"
    if x >= 1000:
        return f"{x / 1000:.2f} s"
    if x >= 10:
        return f"{x:.1f} ms"
    if x >= 1:
        return f"{x:.2f} ms"
    return f"{x * 1000:.0f} µs"

def ratio(a, b, digits=2):
    return f"{a / b:.{digits}f}" if a is not None and b is not None and b > 0 else "–"

machine = (read("machine.txt") or "").splitlines() + [""] * 10
cpu, cores, mem, rustc, node, py, commit, dirty, openblas = machine[:9]
date = (read("date.txt") or "").strip()
load_b, load_a = (read("load_before.txt") or "?").strip(), (read("load_after.txt") or "?").strip()
elapsed = int((read("elapsed_s.txt") or "0").strip() or 0)
failures = [l for l in (read("failures.txt") or "").splitlines() if l.strip()]
wasm = js("wasm.json") or {}
wasm_ms = {r["name"]: r["median_ms"] for r in wasm.get("results", [])}
wasm_n = {r["name"]: r["n"] for r in wasm.get("results", [])}
sp = js("scipy.json") or {}
rust = js("rust_reference.json") or {}
page_json = js("page.json")

native = {
    "still": median_ms("simulate/still_air_10s"),
    "flow": median_ms("simulate/flow_generator_60s"),
    "compare": median_ms("fit/compare_10cycles_60hz"),
    "diagnose": median_ms("fit/diagnose_10cycles_60hz"),
}
wasmv = {
    "still": wasm_ms.get("simulate_still_air_10s"),
    "flow": wasm_ms.get("simulate_flow_generator_60s"),
    "compare": wasm_ms.get("compare_10cycles_60hz"),
    "diagnose": wasm_ms.get("diagnose_10cycles_60hz"),
}
def spt(k):
    return (sp.get(k) or {}).get("time", {}).get("median_ms")
scipy = {"still": spt("still_air"), "flow": spt("flow_generator"), "compare": spt("compare"), "diagnose": None}

L = []
w = L.append
w(BEGIN)
w("")
w("## Report (generated by `bash scripts/bench-report.sh`: every figure below is from one run)")
w("")
w(f"- **Run**: {date}, {elapsed // 60} min {elapsed % 60} s for the whole report; load average (1, 5, 15 min) {load_b} before, {load_a} after.")
w(f"- **Machine**: CPU \"{cpu}\" ({cores} cores as `nproc` counts them), {mem} memory; a shared virtual machine, so expect a few per cent between runs.")
w(f"- **Versions**: {rustc}; node {node}; {py}; code at commit {commit} ({dirty}). Native: `[profile.bench]` (opt-level 3, thin LTO, 1 codegen unit); wasm: the same profile for `wasm32-unknown-unknown`, bound with wasm-bindgen `--target nodejs`, no wasm-opt, run in node.")
try:
    busy = max(float(load_b.split()[0]), float(load_a.split()[0])) > float(cores)
except (ValueError, IndexError):
    busy = False
if busy:
    w(f"- **The machine was busy**: the 1-minute load average exceeded the {cores} cores (other builds ran alongside), so absolute medians are inflated by an unknown amount; ratios between figures of this run are more robust than the figures themselves.")
if failures:
    w("- **Stages that failed in this run** (their rows say \"not measured\"): " + "; ".join(failures))
w("")
w("### Native, WebAssembly and SciPy, same workloads")
w("")
w("| workload | native (criterion median) | wasm in node (median) | wasm ÷ native | SciPy (median) | ours ÷ SciPy, native | ours ÷ SciPy, wasm |")
w("|---|---|---|---|---|---|---|")
rows = [
    ("still", "still air, 10 s, rtol 1e-8, output every 1 ms (10 001 rows)"),
    ("flow", "Fig. 8 flow + spring c = 0.5 + generator b = 0.05, 60 s, output every 10 ms"),
    ("compare", "`fit::compare` on the 10-cycle 60 Hz record (C = 0.25, 0.5, best fit)"),
    ("diagnose", "`diagnose::diagnose` on the same record (all effects, forecasts)"),
]
for k, what in rows:
    w(f"| {what} | {ms(native[k])} | {ms(wasmv[k])} | {ratio(wasmv[k], native[k])} | {ms(scipy[k]) if k != 'diagnose' else 'no SciPy equivalent'} | {ratio(native[k], scipy[k], 4) if k != 'diagnose' else '–'} | {ratio(wasmv[k], scipy[k], 4) if k != 'diagnose' else '–'} |")
free = (sp.get("fit_free_only") or {}).get("time", {}).get("median_ms")
if free is not None:
    w(f"| SciPy's single 3-parameter fit (φ0, ω0, C) from C = 0.5, for scale | | | | {ms(free)} | | |")
w("")
w("Targets: still air < 1 ms and flow + generator < 5 ms (issue 2), diagnose < 0.3 s (issue 5), all native medians: "
  + ", ".join(f"{name} {ms(v)} ({'met' if v is not None and v < t else 'NOT met' if v is not None else 'not measured'})" for name, v, t in [("still air", native["still"], 1.0), ("flow + generator", native["flow"], 5.0), ("diagnose", native["diagnose"], 300.0)]) + ".")
w("")
w("What each side does: ours integrates five components (φ, φ̇ and the three energies of the balance) with DOPRI5, "
  "locates every turning point exactly and fills the output grid from the dense output; SciPy's `solve_ivp` (DOP853, "
  "atol 1e-10) integrates two (still air) or three (φ, φ̇, harvested energy) with a Python right-hand side, locates the "
  "turning points as events (still air) and evaluates `t_eval` from its dense output. SciPy's compare is "
  "`least_squares` (trf, finite-difference Jacobian, one `solve_ivp` at rtol 1e-9 per residual) run three times as "
  "`fit::compare` does: (φ0, ω0) at C = 0.25 and C = 0.5, then (φ0, ω0, C) from the better one. "
  f"Wasm samples per workload: {', '.join(f'{k} {v}' for k, v in wasm_n.items()) or '–'}; SciPy samples: "
  + ", ".join(f"{k} {(sp.get(k) or {}).get('time', {}).get('n', '–')}" for k in ("still_air", "flow_generator", "compare", "fit_free_only")) + ".")
w("")
w("### Do the answers agree?")
w("")
ag = sp.get("agreement") or {}
w("| quantity | ours (native) | ours (wasm) | SciPy | SciPy − ours |")
w("|---|---|---|---|---|")
def agrow(label, key, fmt, wasm_val=None, extra=""):
    a = ag.get(key)
    if not a:
        w(f"| {label} | not measured | | | |")
        return
    wv = fmt(wasm_val) if wasm_val is not None else ""
    w(f"| {label} | {fmt(a['rust'])} | {wv} | {fmt(a['scipy'])} | {a['diff']:.2e}{extra} |")
f6 = lambda x: f"{x:.6f}"
f9 = lambda x: f"{x:.9f}"
agrow("first period of the still-air run, s (paper: 1.0774)", "first_period_s", f9, wasm.get("first_period_s"))
agrow("φ at 10 s, still air, rad", "still_air_phi_end_rad", f9)
agrow("φ at 60 s, flow + generator, rad", "flow_phi_end_rad", f9)
agrow("harvested energy at 60 s, J", "flow_energy_end_j", f9)
bc = ag.get("best_c")
if bc:
    wc = next((r["answer"] for r in wasm.get("results", []) if r["name"] == "compare_10cycles_60hz"), None)
    sig = bc.get("rust_sigma") or float("nan")
    w(f"| best-fit C of the record (truth 0.4) | {bc['rust']:.4f} ± {sig:.4f} | {'' if wc is None else f'{wc:.4f}'} | {bc['scipy']:.4f} | {bc['diff']:.1e} ({abs(bc['diff']) / sig:.2f} σ) |")
    rr, srms = (rust.get("compare") or {}).get("rms_deg"), (sp.get("compare") or {}).get("rms_deg")
    if rr and srms:
        w(f"| RMS of the three curves (C = 0.25, 0.5, best), ° | {', '.join(f'{x:.4f}' for x in rr)} | | {', '.join(f'{x:.4f}' for x in srms)} | |")
w("")
w("SciPy's fit stops where its finite-difference Jacobian meets the solver's noise, so its C can differ from ours by a "
  "fraction of the standard uncertainty; the residuals agree to the fourth digit.")
w("")
w("### `cargo bench --bench simulate`: steps, evaluations and the arithmetic floor")
w("")
sim_txt = read("simulate.txt") or ""
m = re.search(r"^## Summary.*?$(.*)", sim_txt, re.S | re.M)
table = [l for l in (m.group(1).splitlines() if m else []) if l.startswith("|")]
if table:
    w("The bench's own summary, printed after criterion's report from the medians of this run (see *What the floor ratio means* below):")
    w("")
    L.extend(table)
else:
    w("not measured (the simulate bench did not run or printed no summary)")
w("")
w("### The page: frame times in headless Chromium")
w("")
skip = (read("page.skip") or "").strip()
page_md = (read("page.md") or "").strip()
if page_md:
    script = (read("page.script") or "tests/e2e/perf.mjs").strip()
    w(f"From the page's own timing script `{script}` (after `scripts/build-web.sh`), this run:")
    w("")
    L.extend(page_md.splitlines())
    if page_json and page_json.get("compare", {}).get("worker_ms") and native["compare"]:
        cw = page_json["compare"]["worker_ms"]["median"]
        w("")
        w(f"- The page's compare in its worker (its own 10-cycle 60 Hz fixture with a hold before release) took {cw:.0f} ms median, against {ms(native['compare'])} native and {ms(wasmv['compare'])} wasm-in-node for the record above.")
else:
    w("| measurement | median ms | p95 ms | max ms | n | target |")
    w("|---|---|---|---|---|---|")
    w(f"| frame interval with all plots live (PLACEHOLDER: {skip or 'the page timing script failed'}; `scripts/bench-report.sh` fills this from `tests/e2e/perf*.mjs` when it exists) | – | – | – | – | p95 < 16.7 |")
w("")
w("Raw outputs of every stage: `$CARGO_TARGET_DIR/bench-report/` (criterion's own reports: `$CARGO_TARGET_DIR/criterion/`).")
w("")
w(END)

with open(doc) as f:
    text = f.read()
block = "\n".join(L)
if BEGIN in text and END in text:
    text = text[: text.index(BEGIN)] + block + text[text.index(END) + len(END):]
else:
    text = text.rstrip("\n") + "\n\n" + block + "\n"
with open(doc, "w") as f:
    f.write(text)
print(f"wrote {doc}")
PY

say "done in $((SECONDS - t_all)) s; raw outputs in $OUT"
if [ -s "$OUT/failures.txt" ]; then
  say "some stages failed:"; sed 's/^/  /' "$OUT/failures.txt"
  exit 1
fi

#!/usr/bin/env bash
# All checks: set-up, native tests, wasm browser tests, web build, e2e tests in Chromium.
# Runs every phase it can (e2e needs the web build), prints a summary, exits non-zero on any failure.
set -uo pipefail
cd "$(dirname "$0")/.."

names=() results=() times=()
failed=0
run_phase() {  # run_phase "name" command...
  local name="$1"; shift
  local t=$SECONDS rc
  echo; echo "==== $name: $* ===="
  "$@"; rc=$?
  names+=("$name"); times+=($((SECONDS - t)))
  if [ "$rc" = 0 ]; then results+=(ok); else results+=("FAILED (exit $rc)"); failed=$((failed + 1)); fi
  return "$rc"
}
skip_phase() { names+=("$1"); times+=(0); results+=("SKIPPED ($2)"); failed=$((failed + 1)); }

summary() {
  echo; echo "==== summary ===="
  for i in "${!names[@]}"; do printf '  %-22s %-22s %5ss\n' "${names[$i]}" "${results[$i]}" "${times[$i]}"; done
  printf '  %-22s %-22s %5ss\n' total "" "$SECONDS"
  local n=${#names[@]}
  echo "phases: $((n - failed)) passed, $failed failed"
}

if ! run_phase "setup" bash scripts/setup.sh --web; then summary; exit 1; fi
eval "$(bash scripts/setup.sh --web --print-env)"
export CHROMEDRIVER WASM_BINDGEN_TEST_WEBDRIVER_JSON="$PWD/bindings/webdriver.json"
export WASM_BINDGEN_TEST_TIMEOUT="${WASM_BINDGEN_TEST_TIMEOUT:-60}"

run_phase "cargo fmt --check" cargo fmt --all -- --check
run_phase "clippy -D warnings" cargo clippy --workspace --all-targets -- -D warnings
run_phase "cargo test (native)" cargo test --workspace --no-fail-fast
run_phase "wasm browser tests" cargo test -p pendulum-web --target wasm32-unknown-unknown --tests
if run_phase "build web" bash scripts/build-web.sh; then
  run_phase "e2e (playwright)" node --test tests/e2e/
else
  skip_phase "e2e (playwright)" "no web build"
fi

summary
[ "$failed" = 0 ]

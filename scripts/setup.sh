#!/usr/bin/env bash
# Idempotent set-up of everything the build and the tests need; skips what is already present.
#
#   bash scripts/setup.sh          native only: checks the Rust toolchain (nothing else needed)
#   bash scripts/setup.sh --web    also: Debian chromium + chromium-driver + fonts, the wasm32 target,
#                                  wasm-bindgen-cli (same version as bindings/Cargo.toml pins), and
#                                  the npm devDependencies (binaryen's wasm-opt, playwright-core)
#
# wasm-bindgen-cli goes into ${PENDULUM_TOOLS:-$HOME/.cache/pendulum-tools}/wasm-bindgen-<version>/bin,
# outside the work tree, so clones and CI runs on the same machine share it. Other scripts put it on
# PATH themselves; for a shell of your own: eval "$(bash scripts/setup.sh --web --print-env)".
set -euo pipefail
cd "$(dirname "$0")/.."

WEB=0 PRINT_ENV=0
for arg in "$@"; do
  case "$arg" in
    --web) WEB=1 ;;
    --print-env) PRINT_ENV=1 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "setup.sh: unknown argument '$arg'" >&2; exit 2 ;;
  esac
done

TOOLS="${PENDULUM_TOOLS:-$HOME/.cache/pendulum-tools}"
# The exact wasm-bindgen version pinned by the bindings crate ("=X.Y.Z").
WBG_VERSION="$(sed -n 's/^wasm-bindgen *= *"=\([0-9.]*\)".*/\1/p' bindings/Cargo.toml)"
[ -n "$WBG_VERSION" ] || { echo "setup.sh: no exact wasm-bindgen = \"=X.Y.Z\" pin in bindings/Cargo.toml" >&2; exit 1; }
WBG_ROOT="$TOOLS/wasm-bindgen-$WBG_VERSION"

if [ "$PRINT_ENV" = 1 ]; then
  echo "export PATH=\"$WBG_ROOT/bin:$PWD/node_modules/.bin:\$PATH\" CHROMEDRIVER=/usr/bin/chromedriver"
  exit 0
fi

say() { echo "[setup] $*"; }
t0=$SECONDS
step_start() { STEP_T=$SECONDS; }
step_done() { say "$1 ($((SECONDS - STEP_T)) s)"; }

# --- Rust (always) ---------------------------------------------------------------------------
command -v cargo >/dev/null || { echo "setup.sh: cargo not found (install Rust with rustup)" >&2; exit 1; }
# test.sh checks formatting and lints: rustfmt and clippy must be there.
if ! cargo fmt --version >/dev/null 2>&1 || ! cargo clippy --version >/dev/null 2>&1; then
  command -v rustup >/dev/null || { echo "setup.sh: cargo fmt / cargo clippy missing and no rustup to add them" >&2; exit 1; }
  say "adding rustup components rustfmt, clippy"
  rustup component add rustfmt clippy
fi

if [ "$WEB" = 1 ]; then
  # --- Debian packages -----------------------------------------------------------------------
  APT_PKGS=(chromium chromium-driver fonts-dejavu-core)
  missing=()
  for p in "${APT_PKGS[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ "${#missing[@]}" -gt 0 ]; then
    step_start
    SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
    say "installing Debian packages: ${missing[*]}"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
    step_done "installed ${missing[*]}"
  fi

  # --- wasm32 target -------------------------------------------------------------------------
  if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
    step_start
    say "adding rustup target wasm32-unknown-unknown"
    rustup target add wasm32-unknown-unknown
    step_done "added wasm32-unknown-unknown"
  fi

  # --- wasm-bindgen-cli at exactly the crate's version ---------------------------------------
  have=""
  [ -x "$WBG_ROOT/bin/wasm-bindgen" ] && [ -x "$WBG_ROOT/bin/wasm-bindgen-test-runner" ] &&
    have="$("$WBG_ROOT/bin/wasm-bindgen" --version 2>/dev/null | awk '{print $2}')"
  if [ "$have" != "$WBG_VERSION" ]; then
    step_start
    say "installing wasm-bindgen-cli $WBG_VERSION into $WBG_ROOT (a few minutes, once per machine)"
    work="$(mktemp -d)"
    trap 'rm -rf "$work"' EXIT
    # 1. Fetch the .crate through cargo via a throwaway manifest that depends on it.
    mkdir -p "$work/fetch/src"
    printf '[package]\nname = "fetch-wasm-bindgen-cli"\nversion = "0.0.0"\nedition = "2021"\n\n[dependencies]\nwasm-bindgen-cli = "=%s"\n' \
      "$WBG_VERSION" >"$work/fetch/Cargo.toml"
    : >"$work/fetch/src/lib.rs"
    cargo fetch --quiet --manifest-path "$work/fetch/Cargo.toml" 2>&1 | grep -v "no lib target" || true
    crate="$(ls "${CARGO_HOME:-$HOME/.cargo}"/registry/cache/*/"wasm-bindgen-cli-$WBG_VERSION.crate" 2>/dev/null | head -n1)"
    [ -n "$crate" ] || { echo "setup.sh: wasm-bindgen-cli-$WBG_VERSION.crate not in the cargo cache" >&2; exit 1; }
    # 2. Unpack it; its Cargo.lock pins webpki-roots 1.0.11, which crates.io no longer serves.
    tar -xzf "$crate" -C "$work"
    src="$work/wasm-bindgen-cli-$WBG_VERSION"
    if grep -A1 '^name = "webpki-roots"' "$src/Cargo.lock" | grep -q '^version = "1.0.11"'; then
      say "lock file pins webpki-roots 1.0.11 (yanked): cargo update -p webpki-roots --precise 1.0.10"
      (cd "$src" && cargo update --quiet -p webpki-roots --precise 1.0.10)
    fi
    # 3. Build with the (patched) lock file, into the cache root.
    (cd "$src" && CARGO_TARGET_DIR="$work/target" cargo install --quiet --path . --locked --root "$WBG_ROOT" --force)
    rm -rf "$work"; trap - EXIT
    step_done "installed $("$WBG_ROOT/bin/wasm-bindgen" --version)"
  fi

  # --- npm devDependencies (binaryen's wasm-opt, playwright-core, esbuild, mediabunny) ------
  # `npm ci` wipes node_modules, so run it only when the lock file changed since the last install.
  stamp=node_modules/.pendulum-setup-stamp
  if [ -f package-lock.json ]; then
    want="$(sha256sum package-lock.json package.json | sha256sum | cut -c1-64)"
    if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ] || [ ! -x node_modules/.bin/wasm-opt ]; then
      step_start
      say "npm ci (binaryen, playwright-core, esbuild, mediabunny)"
      npm ci --no-audit --no-fund --loglevel=error
      echo "$want" >"$stamp"
      step_done "npm ci done"
    fi
  else
    step_start
    say "npm install (no package-lock.json yet: writing one)"
    npm install --no-audit --no-fund --loglevel=error
    sha256sum package-lock.json package.json | sha256sum | cut -c1-64 >node_modules/.pendulum-setup-stamp
    step_done "npm install done"
  fi
  [ -x node_modules/.bin/wasm-opt ] && [ -x node_modules/.bin/esbuild ] || { echo "setup.sh: node_modules/.bin/wasm-opt or esbuild missing after npm install" >&2; exit 1; }
fi

say "ready in $((SECONDS - t0)) s: $(cargo --version | cut -d' ' -f1-2)$([ "$WEB" = 1 ] && echo ", wasm-bindgen $WBG_VERSION, $(node_modules/.bin/wasm-opt --version | cut -d' ' -f1-3), playwright-core $(node -p 'require("./node_modules/playwright-core/package.json").version'), $(/usr/bin/chromium --version 2>/dev/null | cut -d' ' -f1-2)")"

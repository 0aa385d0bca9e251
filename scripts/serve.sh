#!/usr/bin/env bash
# Set up, build the web page, and serve the top-level directory on http://127.0.0.1:8080/
# (or the next free port; PORT=NNNN to start elsewhere) with Python's http.server.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --web
bash scripts/build-web.sh

port="${PORT:-8080}"
free() { python3 -c 'import socket,sys; s=socket.socket(); s.bind(("127.0.0.1", int(sys.argv[1])))' "$1" 2>/dev/null; }
for _ in $(seq 100); do free "$port" && break; port=$((port + 1)); done
free "$port" || { echo "serve.sh: no free port found" >&2; exit 1; }

echo
echo "  Serving $PWD"
echo "  Page:        http://127.0.0.1:$port/"
echo "  Single file: $PWD/dist/pendulum.html  (opens from file://, no server needed)"
echo "  Ctrl-C to stop."
echo
exec python3 -m http.server "$port" --bind 127.0.0.1 --directory "$PWD"

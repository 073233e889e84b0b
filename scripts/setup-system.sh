#!/usr/bin/env bash
# System prerequisites: Debian packages and a multicast route for LCM, then an
# LCM publish/subscribe check. Idempotent and quick when all is in place;
# installing or adding the route needs root (as in CI).
set -euo pipefail

cd "$(dirname "$0")/.."
PYTHON=${LANDING_PYTHON:-.venv/bin/python}
# A private port, so the check never meets a running simulation.
CHECK_URL='udpm://239.255.76.67:7990?ttl=0'

as_root() {
  if [[ $EUID -eq 0 ]]; then "$@"; else return 1; fi
}

# --- Debian packages ---------------------------------------------------------
missing=()
# need PACKAGE [TEST...]: PACKAGE is missing unless TEST succeeds or dpkg has it
# installed (TEST accepts e.g. a JDK installed under another package name).
need() {
  local package=$1
  shift
  if (($#)) && "$@" >/dev/null 2>&1; then return 0; fi
  dpkg -s "$package" 2>/dev/null | grep -q '^Status: install ok installed' || missing+=("$package")
}
need libglib2.0-0 sh -c 'ldconfig -p | grep -q libglib-2.0.so.0'  # liblcm links GLib
need default-jdk-headless command -v javac                          # the types' jar; lcm-spy
need xvfb command -v Xvfb                                           # lcm-spy without a screen
need python3-venv python3 -c 'import ensurepip'                     # make venv
need cmake command -v cmake
need g++ command -v g++
need make command -v make
need libblas3 sh -c 'ldconfig -p | grep -q libblas.so.3'              # the controllers' BLAS (cpp/blas)
need liblapack3 sh -c 'ldconfig -p | grep -q liblapack.so.3'

if ((${#missing[@]})); then
  echo "setup-system: missing Debian packages: ${missing[*]}"
  if ! as_root true; then
    echo "setup-system: run as root, or: sudo apt-get install ${missing[*]}" >&2
    exit 1
  fi
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# --- Multicast route ---------------------------------------------------------
# LCM cannot even be created without a route for its multicast group. With no
# default route, send multicast over loopback (ttl=0 keeps it on the host anyway).
if ! ip route get 239.255.76.67 >/dev/null 2>&1; then
  echo "setup-system: no multicast route; adding 224.0.0.0/4 on lo"
  if ! as_root sh -c 'ip link set dev lo up multicast on && ip route add 224.0.0.0/4 dev lo'; then
    echo "setup-system: cannot add the route. As root, run:" >&2
    echo "    ip link set dev lo up multicast on && ip route add 224.0.0.0/4 dev lo" >&2
    exit 1
  fi
fi

# --- UDP receive buffers -----------------------------------------------------
# Runs ask for 4 MiB per process (landing.run.launch.LCM_RECEIVE_BUFFER); the kernel
# grants at most rmem_max. Below that, a fast lockstep run may lose messages.
want=4194304
if [[ $(cat /proc/sys/net/core/rmem_max) -lt $want ]]; then
  if ! as_root sh -c "echo $want > /proc/sys/net/core/rmem_max" 2>/dev/null; then
    echo "setup-system: warning: net.core.rmem_max is $(cat /proc/sys/net/core/rmem_max) B; as root, run:" >&2
    echo "    sysctl -w net.core.rmem_max=$want" >&2
  fi
fi

# --- LCM end to end ----------------------------------------------------------
if ! "$PYTHON" -c 'import lcm' 2>/dev/null; then
  echo "setup-system: LCM check skipped: $PYTHON cannot import lcm yet (make venv, then rerun)"
  exit 0
fi
"$PYTHON" - "$CHECK_URL" <<'EOF'
import sys, time
import lcm

url = sys.argv[1]
try:
    lc = lcm.LCM(url)
except Exception as error:
    sys.exit(f"setup-system: LCM FAILED: cannot create {url}: {error}")
received = []
lc.subscribe("SETUP_SYSTEM_CHECK", lambda channel, data: received.append(data))
lc.publish("SETUP_SYSTEM_CHECK", b"ping")
deadline = time.monotonic() + 2.0
while not received and time.monotonic() < deadline:
    lc.handle_timeout(100)
if received != [b"ping"]:
    sys.exit(f"setup-system: LCM FAILED: a message published on {url} did not come back")
print(f"setup-system: ok (LCM round trip on {url})")
EOF

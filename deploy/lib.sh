# Shared steps of deploy/demo.sh and deploy/test.sh. Source it; do not run it.
# Each step says what it does and is a no-op when there is nothing to do.

CARTO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CARTO_BUILD="${CARTO_BUILD:-$CARTO_ROOT/build}"
# Reference data (floor plans, SLAM logs) lives beside the project, never in it.
export CARTOMATIC_DATA="${CARTOMATIC_DATA:-$CARTO_ROOT/../shared/data}"

say() { printf '\033[1m==> %s\033[0m\n' "$*" >&2; }

# Installs the Debian packages of deploy/apt-packages.txt that are missing.
carto_install_packages() {
  local wanted missing=()
  mapfile -t wanted < <(grep -vE '^\s*(#|$)' "$CARTO_ROOT/deploy/apt-packages.txt")
  for p in "${wanted[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    say "Debian packages: all ${#wanted[@]} present"
    return 0
  fi
  say "Installing missing Debian packages: ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# Configures (once) and builds into $CARTO_BUILD: everything, or only the
# targets named as arguments (deploy/demo.sh builds just the programs it runs).
carto_build() {
  if [ ! -f "$CARTO_BUILD/build.ninja" ]; then
    say "Configuring (Release, Ninja) in $CARTO_BUILD"
    cmake -S "$CARTO_ROOT" -B "$CARTO_BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCARTOMATIC_DATA="$CARTOMATIC_DATA"
  fi
  say "Building ${*:-everything} (ninja, $(nproc) jobs)"
  if [ $# -gt 0 ]; then
    cmake --build "$CARTO_BUILD" --target "$@" -- -j"$(nproc)"
  else
    cmake --build "$CARTO_BUILD" -- -j"$(nproc)"
  fi
}

# Builds the dashboard (web/ -> web/dist) with the locked npm packages. npm ci
# runs only when node_modules is missing or older than the lock file.
carto_build_web() {
  local web="$CARTO_ROOT/web"
  if ! command -v npm >/dev/null 2>&1; then
    say "npm not found: installing Debian's npm"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends npm
  fi
  if [ ! -f "$web/node_modules/.package-lock.json" ] ||
     [ "$web/package-lock.json" -nt "$web/node_modules/.package-lock.json" ]; then
    say "Installing the dashboard's npm packages (npm ci)"
    (cd "$web" && npm ci --no-audit --no-fund --loglevel=error)
  fi
  say "Building the dashboard (web/dist)"
  (cd "$web" && npm run --silent build >/dev/null)
}

#!/usr/bin/env bash
# Replay flipflow's recordings with the layouts of assets/foxglove/ in a real Foxglove
# viewer, headless, and take screenshots: what a user sees on opening them.
#
#   scripts/foxglove_snapshots.sh [--docs] [OUT_DIR]      (default OUT_DIR: target/foxglove-snapshots)
#
# Records worlds/frames.ron (2 s), worlds/loaded_screening.ron (1 s), the lumped
# model of worlds/baseline.ron, worlds/machine_3d.ron (2 s), worlds/machine_3d_loaded.ron
# (0.5 s) and `flipflow screen worlds/screen_deck.ron` (1.5 s), opens each with its layout (the loaded one also paused
# at 0.50 s and 0.54 s, a seek to the middle with x2 near its largest and its smallest)
# and writes NAME.png, NAME-panelN.png, NAME-problems.png and NAME.log per shot. Exits 1
# when the viewer's Problems tab does not say "No problems found" or the page reports an
# error, for any shot; 2 when something it needs is missing. --docs also copies the
# shots shown in README.md, docs/testbed.md, docs/machine.md and docs/machine_3d.md to docs/figures/foxglove/.
#
# Needs target/release/flipflow (cargo build --release), Node.js >= 18 with npm and
# Chromium (/usr/bin/chromium; both installed with apt-get when missing and run as
# root), and the npm registry. The viewer is Foxglove Studio 1.48.0, the last open-source (MPL-2.0)
# line: the prebuilt web app inside the npm package @foxglove/studio-base, hosted by
# scripts/foxglove/index.html and host.js, with React 17 from npm; puppeteer-core drives
# the browser. They are fetched into $VIEWER_CACHE (default target/foxglove-viewer) once.
# Env: FLIPFLOW, VIEWER_CACHE, CHROMIUM, SETTLE_S (seconds a shot waits after the data
# has loaded, default 12).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT="$PWD"

DOCS=0
if [ "${1:-}" = "--docs" ]; then DOCS=1; shift; fi
OUT="$(mkdir -p "${1:-target/foxglove-snapshots}" && cd "${1:-target/foxglove-snapshots}" && pwd)"
FLIPFLOW="${FLIPFLOW:-$ROOT/target/release/flipflow}"
CACHE="$(mkdir -p "${VIEWER_CACHE:-target/foxglove-viewer}" && cd "${VIEWER_CACHE:-target/foxglove-viewer}" && pwd)"
export CHROMIUM="${CHROMIUM:-/usr/bin/chromium}"
VIEWER=@foxglove/studio-base@1.48.0
REACT=17.0.2
PUPPETEER=puppeteer-core@22.15.0

need() { echo "foxglove_snapshots: $1" >&2; exit 2; }
[ -x "$FLIPFLOW" ] || need "no $FLIPFLOW: run cargo build --release first (or set FLIPFLOW)"
apt_install() { # Debian packages, when missing and allowed (root with apt-get)
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "== installing $* (apt-get)"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq -o DPkg::Lock::Timeout=600 "$@" >/dev/null
  fi
}
command -v node >/dev/null && command -v npm >/dev/null || apt_install nodejs npm
command -v node >/dev/null && command -v npm >/dev/null || need "Node.js and npm are needed (apt-get install nodejs npm)"
[ "$(node -p 'process.versions.node.split(".")[0]')" -ge 18 ] || need "Node.js 18 or newer is needed"
[ -x "$CHROMIUM" ] || apt_install chromium
[ -x "$CHROMIUM" ] || need "no Chromium at $CHROMIUM: apt-get install chromium, or set CHROMIUM"

echo "== viewer ($VIEWER, React $REACT, $PUPPETEER) in $CACHE"
unpack() { # npm package spec, folder
  [ -d "$CACHE/$2/package" ] && return
  local tgz
  tgz="$(cd "$CACHE" && npm pack --silent "$1" | tail -1)"
  mkdir -p "$CACHE/$2.tmp" && tar xzf "$CACHE/$tgz" -C "$CACHE/$2.tmp" && rm "$CACHE/$tgz"
  mv "$CACHE/$2.tmp" "$CACHE/$2"
}
unpack "$VIEWER" studio-base
unpack "react@$REACT" react
unpack "react-dom@$REACT" react-dom
if [ ! -d "$CACHE/driver/node_modules/puppeteer-core" ]; then
  mkdir -p "$CACHE/driver"
  (cd "$CACHE/driver" && echo '{"private":true}' >package.json &&
    npm install --silent --no-audit --no-fund --no-save "$PUPPETEER")
fi

echo "== recordings"
WWW="$OUT/www"
rm -rf "$WWW" && mkdir -p "$WWW/vendor" "$WWW/layouts"
"$FLIPFLOW" run worlds/frames.ron --duration 2 --out "$WWW/frames.mcap" | tail -1
"$FLIPFLOW" run worlds/loaded_screening.ron --duration 1 --out "$WWW/loaded.mcap" | tail -1
"$FLIPFLOW" run worlds/machine_3d.ron --duration 2 --out "$WWW/machine3d.mcap" | tail -1
"$FLIPFLOW" run worlds/machine_3d_loaded.ron --out "$WWW/machine3d_loaded.mcap" | tail -1
"$FLIPFLOW" screen worlds/screen_deck.ron --duration 1.5 --out "$WWW/screen" | grep 'screen_deck.mcap'
mv "$WWW/screen/screen_deck.mcap" "$WWW/screen.mcap" && rm -rf "$WWW/screen"
"$FLIPFLOW" lumped worlds/baseline.ron --out "$WWW/lumped" | grep 'lumped.mcap'
mv "$WWW/lumped/lumped.mcap" "$WWW/lumped.mcap" && rm -rf "$WWW/lumped"
cp scripts/foxglove/index.html scripts/foxglove/host.js "$WWW/"
cp "$CACHE/react/package/umd/react.production.min.js" \
   "$CACHE/react-dom/package/umd/react-dom.production.min.js" "$WWW/vendor/"
ln -s "$CACHE/studio-base/package/assets" "$WWW/assets"
cp assets/foxglove/*.json "$WWW/layouts/"

echo "== shots (about half a minute each)"
set +e
# the driver imports puppeteer-core from beside it
cp scripts/foxglove/snapshot.mjs "$CACHE/driver/"
node "$CACHE/driver/snapshot.mjs" "$WWW" "$OUT" \
  testbed=frames.mcap,flipflow_testbed \
  loaded=loaded.mcap,flipflow_loaded \
  loaded-taut=loaded.mcap,flipflow_loaded,seek=0.50 \
  loaded-slack=loaded.mcap,flipflow_loaded,seek=0.54 \
  lumped=lumped.mcap,flipflow_lumped \
  machine3d=machine3d.mcap,flipflow_3d \
  machine3d-loaded=machine3d_loaded.mcap,flipflow_3d_loaded,seek=0.45 \
  screen=screen.mcap,flipflow_screen,seek=1.4
status=$?
set -e
if [ "$DOCS" = 1 ] && [ "$status" = 0 ]; then
  mkdir -p docs/figures/foxglove
  for s in testbed loaded-taut lumped machine3d machine3d-loaded screen; do cp "$OUT/$s.png" docs/figures/foxglove/; done
  # the loaded layout's 3D panel (the first panel) at the two seeks
  cp "$OUT/loaded-taut-panel0.png" docs/figures/foxglove/loaded-taut-3d.png
  cp "$OUT/loaded-slack-panel0.png" docs/figures/foxglove/loaded-slack-3d.png
  echo "copied the shots to docs/figures/foxglove/"
fi
exit "$status"

#!/usr/bin/env bash
# Refreshes the three.js bundle that `csfa view` embeds into its HTML (apps/csfa/viewer/vendor/).
# The normal build never needs npm or a network: it embeds the committed three.min.js. This script is
# run by hand to move to another three.js release:
#   bash scripts/update_three.sh [VERSION]     # default: the newest release on npm
# It installs `three` and the `esbuild` bundler from the npm registry into a temporary folder, bundles
# three's core and OrbitControls into one minified IIFE that defines the global `THREE`, and writes
# three.min.js, LICENSE (three's MIT licence) and VERSION. Needs Debian's npm (apt-get install -y npm).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
vendor=apps/csfa/viewer/vendor
version="${1:-latest}"
command -v npm >/dev/null || { echo "update_three: npm not found (apt-get install -y npm)" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
(
  cd "$tmp"
  npm init -y >/dev/null
  npm install --no-audit --no-fund --silent "three@$version" esbuild >&2
  printf "export * from 'three';\nexport { OrbitControls } from 'three/addons/controls/OrbitControls.js';\n" > entry.js
  npx --no-install esbuild entry.js --bundle --minify --format=iife --global-name=THREE \
    --legal-comments=eof --outfile=three.min.js >&2
)
if grep -qi '</script' "$tmp/three.min.js"; then
  echo "update_three: the bundle contains '</script' and cannot be inlined" >&2
  exit 1
fi
installed="$(node -p "require('$tmp/node_modules/three/package.json').version")"
licence="$(node -p "require('$tmp/node_modules/three/package.json').license")"
cp "$tmp/three.min.js" "$vendor/three.min.js"
cp "$tmp/node_modules/three/LICENSE" "$vendor/LICENSE"
esbuild_version="$(node -p "require('$tmp/node_modules/esbuild/package.json').version")"
cat > "$vendor/VERSION" <<TXT
three $installed (npm, licence $licence; see LICENSE)
bundled with esbuild $esbuild_version: three core + addons/controls/OrbitControls.js, IIFE, global THREE
sha256 $(sha256sum "$vendor/three.min.js" | cut -d' ' -f1)
refresh with: bash scripts/update_three.sh [VERSION]
TXT
echo "update_three: $vendor/three.min.js is three $installed ($(wc -c < "$vendor/three.min.js") bytes)" >&2

# Sourced by scripts that need Debian packages beyond scripts/setup.sh's: `ensure_packages PKG...`
# installs those not yet installed (apt-get, as root or through sudo) and is silent otherwise.
ensure_packages() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  ((${#missing[@]})) || return 0
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  echo "installing ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
}

# Runs a command with an X display: the current one, or a virtual one from xvfb-run (VTK renders
# off-screen only through X on Debian).
with_display() {
  if [ -n "${DISPLAY:-}" ]; then "$@"; else xvfb-run -a "$@"; fi
}
